"""Replay shards over real gRPC and real Redis: the learner's sampler draws every position in
proportion to its priority over all shards (as one replay would), with importance weights over
all of them; priority updates go back to the shard a row came from; a shard that is away is left
out; actors are spread over shards by a stable hash."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from service_helpers import NO_SECURITY, add_request, make_game, replay_server

from muzero_core.config import ConfigError
from muzero_core.replay_buffer import importance_weights
from services.runtime.grpc_runtime import connect
from services.runtime.ports import free_port
from services.runtime.settings import add_serve_arguments, settings_from_args
from services.shards.replay_shards import ShardedSampler
from services.shards.shard_assignment import replay_addresses, shard_for
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_array

ALPHA = 0.5
OVERRIDES = ["min_replay_positions=1", f"priority_alpha={ALPHA}", "priority_beta=1.0",
             "batch_size=512", "unroll_steps=2"]


def _shards(stack: contextlib.ExitStack, redis_url: str, count: int) -> list:
    return [stack.enter_context(replay_server(redis_url, OVERRIDES)) for _ in range(count)]


def _shards_with_a_game(stack: contextlib.ExitStack, redis_url: str, count: int, length: int,
                        rng: np.random.Generator) -> list:
    """`count` shards, each holding one game of `length` steps (tagged with its shard's index)."""
    shards = _shards(stack, redis_url, count)
    for i, shard in enumerate(shards):
        game = make_game(length, i, rng)
        shard.stub.AddGames(add_request(shard.fingerprint, [(f"g{i}", game)]), timeout=10)
    return shards


def _set_priorities(shard, raw: np.ndarray) -> np.ndarray:
    """The shard's one game gets these |error| priorities; returns its position ids."""
    ids = np.arange(shard.servicer.buffer.head_id, shard.servicer.buffer.head_id + len(raw))
    shard.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
        fingerprint=shard.fingerprint, position_ids=encode_array(ids),
        priorities=encode_array(raw.astype(np.float32))), timeout=10)
    return ids


def test_sampling_across_shards_follows_the_priorities_of_all_of_them(redis_server) -> None:
    rng = np.random.default_rng(0)
    raws = [np.array([1.0, 4.0, 9.0, 16.0]), np.array([0.25, 36.0, 1.0]), np.array([100.0, 2.25])]
    with contextlib.ExitStack() as stack:
        shards = _shards(stack, redis_server.url, 3)
        for i, (shard, raw) in enumerate(zip(shards, raws)):
            shard.stub.AddGames(add_request(shard.fingerprint, [(f"g{i}", make_game(len(raw), i, rng))]),
                                timeout=10)
            _set_priorities(shard, raw)
        sampler = ShardedSampler([s.stub for s in shards], shards[0].fingerprint, 512, 1.0, seed=0)
        # position ids are per shard (every shard's first game starts at 0): rows are told apart
        # by the shard they came from
        counts = [np.zeros(len(raw)) for raw in raws]
        draws = 0
        priority = [(raw + 1e-6) ** ALPHA for raw in raws]
        total = sum(p.sum() for p in priority)
        positions = sum(len(raw) for raw in raws)
        for _ in range(120):
            drawn = sampler.sample(0.0)
            batch = drawn.batch
            assert len(batch.position_ids) == 512
            for s in range(3):
                rows = drawn.shards == s
                np.add.at(counts[s], batch.position_ids[rows], 1)
            # the weights: (N p_j)^-beta over all shards, the largest 1
            p = np.concatenate([priority[s][batch.position_ids[drawn.shards == s]] for s in range(3)])
            np.testing.assert_allclose(batch.weights, importance_weights(p, total, positions, 1.0), rtol=1e-5)
            draws += 512
        expected = np.concatenate(priority) / total
        observed = np.concatenate(counts)
        chi2 = float(((observed - draws * expected) ** 2 / (draws * expected)).sum())
        # the 1 - 1e-6 quantile at 8 degrees of freedom (the shards' seeds differ per run)
        assert chi2 < 42.7, (chi2, observed / draws, expected)
        # and each shard's rate limiter counted its share of the batches it served
        served = sum(s.servicer.schedule.limiter.sampled for s in shards)
        assert served == pytest.approx(120, abs=1e-6)


def test_priority_updates_go_back_to_the_shard_of_each_row(redis_server) -> None:
    rng = np.random.default_rng(1)
    with contextlib.ExitStack() as stack:
        shards = _shards_with_a_game(stack, redis_server.url, 2, 6, rng)
        sampler = ShardedSampler([s.stub for s in shards], shards[0].fingerprint, 64, 1.0, seed=1)
        drawn = sampler.sample(0.0)
        assert set(drawn.shards) == {0, 1}
        # shard s's rows get priority 10 + s: each shard must see only its own value
        new = 10.0 + drawn.shards.astype(np.float32)
        for s, ids, values in drawn.priorities_by_shard(new):
            shards[s].stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
                fingerprint=shards[s].fingerprint, position_ids=encode_array(ids),
                priorities=encode_array(values)), timeout=10)
        for s, shard in enumerate(shards):
            ids = np.unique(drawn.batch.position_ids[drawn.shards == s])
            got = shard.servicer.buffer.priorities_of(ids)
            np.testing.assert_allclose(got, (10.0 + s + 1e-6) ** ALPHA, rtol=1e-6)


def test_a_shard_that_is_away_is_left_out_and_the_batch_comes_from_the_others(redis_server) -> None:
    rng = np.random.default_rng(2)
    with contextlib.ExitStack() as stack:
        shards = _shards_with_a_game(stack, redis_server.url, 2, 5, rng)
        away = pb_grpc.ReplayStub(connect(f"127.0.0.1:{free_port()}", NO_SECURITY, 1 << 20))  # nobody listens
        sampler = ShardedSampler([shards[0].stub, away, shards[1].stub], shards[0].fingerprint, 32, 1.0,
                                 seed=2)
        for _ in range(3):
            drawn = sampler.sample(0.0)
            assert len(drawn.batch.position_ids) == 32
            assert set(drawn.shards) <= {0, 2}
        assert sampler.away_until[1] > 0 and sampler.away_until[0] == 0


def test_a_shard_below_its_minimum_gives_its_rows_to_the_others(redis_server) -> None:
    rng = np.random.default_rng(3)
    with contextlib.ExitStack() as stack:
        shards = _shards(stack, redis_server.url, 2)
        held = [*OVERRIDES[1:], "min_replay_positions=50"]
        empty = stack.enter_context(replay_server(redis_server.url, held))
        shards[0].stub.AddGames(add_request(shards[0].fingerprint, [("g", make_game(5, 0, rng))]), timeout=10)
        shards[1].stub.AddGames(add_request(shards[1].fingerprint, [("h", make_game(5, 1, rng))]), timeout=10)
        empty.stub.AddGames(add_request(empty.fingerprint, [("e", make_game(5, 2, rng))]), timeout=10)
        sampler = ShardedSampler([shards[0].stub, empty.stub, shards[1].stub], shards[0].fingerprint, 64,
                                 1.0, seed=3)
        sampler.totals_known = True  # equal shares: the held-back shard is asked for rows
        drawn = sampler.sample(0.0)
        assert len(drawn.batch.position_ids) == 64 and set(drawn.shards) == {0, 2}


def test_actors_are_spread_over_shards_by_a_stable_hash() -> None:
    names = [f"actor-{i}" for i in range(64)]
    spread = np.bincount([shard_for(n, 4) for n in names], minlength=4)
    assert spread.min() >= 8, spread  # none starved
    assert [shard_for(n, 4) for n in names] == [shard_for(n, 4) for n in names]
    assert shard_for("actor-0", 1) == 0


@pytest.mark.parametrize("value, problem", [("a:1,,b:2", "empty entry"), ("a:1,a:1", "twice")])
def test_a_bad_shard_list_is_refused_naming_the_problem(value: str, problem: str) -> None:
    with pytest.raises(ValueError, match=problem):
        replay_addresses(value)
    import argparse
    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    with pytest.raises(ConfigError, match=f"--replay-address: .*{problem}"):
        settings_from_args(parser.parse_args(["learner", "--replay-address", value]))
