"""`muzero bench services`' load generator: its pre-encoded requests are the messages they stand
for, and the games it pushes through a real replay (real gRPC, real Redis) arrive whole, once each."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from service_helpers import replay_server, wait_for

from muzero_bench.bench_services import new_gate, record_games
from muzero_bench.load_generator import (
    ActorLoad,
    SamplerLoad,
    add_games_request,
    request_parts,
    run_actors,
    run_sampler,
)
from services.wire import muzero_pb2 as pb
from services.wire.codec import encode_game


def test_a_spliced_request_is_the_message_it_stands_for() -> None:
    game = record_games(1, steps=30)[0]
    message = encode_game(game, game_key="", actor_id="bench", weights_version=7)
    fingerprint = pb.ConfigFingerprint(env_id="CartPole-v1", observation_shape=[4], action_count=2)
    head, rest = request_parts(fingerprint, message)
    parsed = pb.AddGamesRequest.FromString(add_games_request(head, [rest, rest], [b"k" * 32, b"j" * 32]))
    assert parsed.fingerprint == fingerprint and len(parsed.games) == 2
    for key, got in zip(("k" * 32, "j" * 32), parsed.games):
        expected = pb.Game()
        expected.CopyFrom(message)
        expected.game_key = key
        assert got == expected


def run_gated(target, load, arrivals: int):
    out = {}
    worker = threading.Thread(target=lambda: out.update(target(load)))
    worker.start()
    wait_for(lambda: load.gate.ready.value == arrivals, 30, "the load's connections")
    load.gate.go.set()
    worker.join(60)
    return out


@pytest.mark.parametrize("games_per_call", [1, 4])
def test_generated_games_arrive_whole_and_once_each(redis_server, games_per_call: int) -> None:
    recorded = record_games(3, steps=40)
    templates = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in recorded]
    with replay_server(redis_server.url, ["replay_buffer_size=100000", "min_replay_positions=100",
                                          "batch_size=16", "unroll_steps=5"]) as replay:
        address = f"127.0.0.1:{replay.runtime.port}"
        fingerprint = replay.fingerprint.SerializeToString()
        load = ActorLoad(address, fingerprint, templates, 3, 0.0, new_gate(), 1.0,
                         games_per_call=games_per_call)
        pushed = run_gated(run_actors, load, 3)
        assert pushed["errors"] == 0 and pushed["duplicates"] == 0 and pushed["acked_games"] > 10
        assert pushed["acked_games"] % games_per_call == 0  # whole requests
        assert pushed["acked_positions"] > 0

        stored = list(replay.store.load())
        # acknowledged in the window or just after it: every acknowledgement is one stored game
        assert len(stored) >= pushed["acked_games"]
        keys = replay.store.client.hkeys(f"{replay.store.prefix}:keys")
        assert len(keys) == len(set(keys)) == len(stored)
        assert all(len(k) == 32 for k in keys)
        by_start = {g.observations[0].tobytes(): g for g in recorded}
        assert len(by_start) == len(recorded)
        for _, game in stored:
            original = by_start[game.observations[0].tobytes()]  # whole: every array as recorded
            np.testing.assert_array_equal(game.observations, original.observations)
            np.testing.assert_array_equal(game.actions, original.actions)
            np.testing.assert_array_equal(game.policies, original.policies)

        sampled = run_gated(run_sampler, SamplerLoad(address, fingerprint, 16, new_gate(), 0.5), 1)
        assert sampled["batches"] > 0 and len(sampled["update_s"]) == sampled["batches"]


def test_the_load_over_two_shards_reaches_both_and_samples_across_them(redis_server) -> None:
    recorded = record_games(2, steps=40)
    templates = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in recorded]
    settings = ["replay_buffer_size=100000", "min_replay_positions=40", "batch_size=16", "unroll_steps=5"]
    with replay_server(redis_server.url, settings) as a, replay_server(redis_server.url, settings) as b:
        address = f"127.0.0.1:{a.runtime.port},127.0.0.1:{b.runtime.port}"
        fingerprint = a.fingerprint.SerializeToString()
        # this process's 3 actors are actors 1-3 of the bench: shards b, a, b
        load = ActorLoad(address, fingerprint, templates, 3, 0.0, new_gate(), 1.0, first_actor=1)
        pushed = run_gated(run_actors, load, 3)
        assert pushed["errors"] == 0 and pushed["duplicates"] == 0
        counts = [len(r.store.game_ids()) for r in (a, b)]
        assert min(counts) > 0 and sum(counts) >= pushed["acked_games"], counts
        sampled = run_gated(run_sampler, SamplerLoad(address, fingerprint, 16, new_gate(), 0.5), 1)
        assert sampled["batches"] > 0 and len(sampled["update_s"]) == sampled["batches"]
        assert min(sampled["rows_per_shard"]) > 0, sampled["rows_per_shard"]


@pytest.mark.slow  # a `muzero serve replay` process and four load processes
def test_an_ingest_row_runs_and_counts_every_sampler(redis_server, tmp_path) -> None:
    """`--samplers 2`: two sampler processes beside the actors against a real `muzero serve
    replay`; the row pools their batches and says what each got."""
    import uuid

    from muzero_bench.bench_services import OVERRIDES, Service, fill, ingest
    from muzero_core.config import load_config
    from services.wire.fingerprint import make_fingerprint

    fingerprint = make_fingerprint(load_config("cartpole", OVERRIDES), 4, 2).SerializeToString()
    games = [encode_game(g, game_key="", actor_id="bench").SerializeToString()
             for g in record_games(4, steps=50)]
    replay = Service("replay", OVERRIDES, ["--redis-url", redis_server.url, "--redis-prefix",
                                           f"bench-{uuid.uuid4().hex[:8]}"], tmp_path)
    try:
        replay.wait_serving()
        fill(replay.address, fingerprint, games, 40)  # 2,000 positions: above min_replay_positions
        redis_pid = int(redis_server.client().info("server")["process_id"])
        row = ingest([replay], redis_pid, fingerprint, games, 50.0, 2, 1.5, 32, samplers=2)
    finally:
        replay.stop()
    assert row["samplers"] == 2 and len(row["batches_per_sampler"]) == 2
    assert all(n > 0 for n in row["batches_per_sampler"]), row["batches_per_sampler"]
    assert row["sample_batches_per_s"] == round(sum(row["batches_per_sampler"]) / 1.5, 1)
    assert row["errors"] == 0 and row["duplicates"] == 0 and row["games_per_s"] > 0
