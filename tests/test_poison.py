"""Poison games: values that decode but that the learner cannot train on (huge magnitudes,
policies that are not distributions, games far longer than the time limit, huge keys) are refused
before anything is written; a bad game already in Redis is left out of the index instead of
stopping the replay; a learner handed a bad batch skips it; reanalysis gives up on a game whose
results cannot be stored. Real gRPC on loopback, real Redis."""

from __future__ import annotations

import time

import grpc
import numpy as np
import pytest
from service_helpers import add_request, make_game, metric, replay_server, start_service, wait_for

from muzero_core.config import load_config
from muzero_core.game import GameRecord
from muzero_core.learner import Learner
from muzero_core.networks import NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from services.replay import replay_service as replay_module
from services.replay.game_validation import MAX_ABS_OBSERVATION, MAX_ABS_VALUE, GameLimits, check_game
from services.runtime.grpc_runtime import Security, ServiceRuntime
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_array, encode_batch, encode_game

START_S = 180  # a learner process starting on a busy machine (torch's import alone takes a while)


def refused(call, message: str) -> None:
    with pytest.raises(grpc.RpcError) as err:
        call()
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT, err.value.details()
    assert message in err.value.details(), err.value.details()


@pytest.fixture
def replay(redis_server):
    overrides = ["min_replay_positions=1", "max_episode_steps=100", "reanalyze_fraction=0.9"]
    with replay_server(redis_server.url, overrides) as r:
        yield r


def add(r, game: GameRecord, key: str = "k", actor_id: str = "test"):
    request = pb.AddGamesRequest(fingerprint=r.fingerprint, games=[encode_game(game, key, actor_id)])
    return lambda: r.stub.AddGames(request, timeout=10)


def nothing_written(r) -> None:
    assert r.store.game_ids() == [] and r.servicer.buffer.num_games == 0
    assert list(r.store.client.scan_iter(match=f"{r.store.prefix}:game:*")) == []
    assert r.stub.GetStats(pb.StatsRequest(), timeout=5).games == 0  # still answering


def test_huge_finite_values_are_refused_before_anything_is_written(replay) -> None:
    rng = np.random.default_rng(0)
    poisons = {
        "bootstrap_value": lambda g: setattr(g, "bootstrap_value", 1e300),
        "rewards": lambda g: g.rewards.__setitem__(slice(None), np.float32(3e38)),
        "root_values": lambda g: g.root_values.__setitem__(2, np.float32(-3e38)),
        "observations": lambda g: g.observations.__setitem__((3, 1), np.float32(3e38)),
    }
    for field, poison in poisons.items():
        game = make_game(6, 0.0, rng)
        game.terminated = False  # the bootstrap value counts
        poison(game)
        refused(add(replay, game), f"games[0]: {field}: |value| up to")
    nothing_written(replay)
    replay.servicer.rebuild()  # and a restart has nothing bad to read
    assert replay.stub.AddGames(add_request(replay.fingerprint, [("ok", make_game(6, 1.0, rng))]),
                                timeout=10).stored == 1


def test_policies_lengths_and_keys_that_no_actor_sends_are_refused(replay) -> None:
    rng = np.random.default_rng(1)
    negative = make_game(6, 0.0, rng)
    negative.policies[1] = [1.5, -0.5]
    refused(add(replay, negative), "policies: negative probabilities")
    unnormalised = make_game(6, 0.0, rng)
    unnormalised.policies[4] = [0.5, 0.1]
    refused(add(replay, unnormalised), "policies: row 4 sums to 0.6, not 1")
    # max_episode_steps=100: 111 steps are allowed, a million are not
    assert replay.servicer.limits.max_steps == 111
    refused(add(replay, make_game(1000, 0.0, rng)), "observations: 1000 steps, more than the 111")
    refused(add(replay, make_game(6, 0.0, rng), key="k" * 10_000), "game_key: 10000 bytes, the limit is 128")
    refused(add(replay, make_game(6, 0.0, rng), actor_id="a" * 1000), "actor_id: 1000 bytes")
    nothing_written(replay)
    assert replay.stub.AddGames(add_request(replay.fingerprint, [("ok", make_game(111, 0.0, rng))]),
                                timeout=10).stored == 1


def test_a_bad_game_already_in_redis_is_left_out_of_the_index(replay, caplog) -> None:
    rng = np.random.default_rng(2)
    good = [(f"g{i}", make_game(8, float(i), rng), "test", 0) for i in range(2)]
    poison = make_game(8, 9.0, rng)
    poison.terminated, poison.bootstrap_value = False, 1e300  # its priorities overflow to inf
    poison.priorities = np.full(8, np.inf, np.float32)
    # written as a replay without these checks did: straight to the store
    replay.store.add_games([good[0], ("poison", poison, "test", 0), good[1]])
    with caplog.at_level("ERROR", logger="muzero.replay"):
        replay.servicer.rebuild()
        replay.servicer.rebuild()  # at every start, but logged and counted once
    assert replay.servicer.buffer.num_games == 2
    assert caplog.text.count("left out of the index") == 1
    samples = replay.servicer.metrics.skipped_stored._value.get()
    assert samples == 1
    batch = replay.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=replay.fingerprint, batch_size=64),
                                    timeout=10)
    assert batch.ready


def test_reanalysis_gives_up_on_a_game_whose_results_cannot_be_stored(replay, monkeypatch) -> None:
    monkeypatch.setattr(replay_module, "CLAIM_S", 0.0)  # claims lapse at once: only refusal holds
    rng = np.random.default_rng(3)
    replay.stub.AddGames(add_request(replay.fingerprint, [("g", make_game(6, 0.0, rng))]), timeout=10)
    ask = pb.ReanalysisRequest(fingerprint=replay.fingerprint, training_step=10)
    picked = replay.stub.GetGameForReanalysis(ask, timeout=5)
    assert picked.found
    bad = pb.UpdateTargetsRequest(fingerprint=replay.fingerprint, game_id=picked.game_id,
                                  policies=encode_array(np.full((6, 2), np.nan, np.float32)),
                                  root_values=encode_array(np.zeros(6, np.float32)), training_step=10)
    refused(lambda: replay.stub.UpdateTargets(bad, timeout=5), "policies: contains NaN")
    # no sleep: a claim of 0 s has lapsed at any later clock reading (held while ends > now)
    again = replay.stub.GetGameForReanalysis(ask, timeout=5)
    assert not again.found, "the same game was handed out again"
    assert replay.servicer.metrics.refused_targets._value.get() == 1


def test_a_learner_trains_on_games_at_the_limits() -> None:
    config = load_config("cartpole", ["batch_size=32", "reconstruction_weight=1", "consistency_weight=1",
                                      "device=cpu"])
    rng = np.random.default_rng(4)
    t = 60
    game = GameRecord(rng.uniform(-1, 1, (t + 1, 4)).astype(np.float32) * MAX_ABS_OBSERVATION,
                      rng.integers(0, 2, t), np.full(t, MAX_ABS_VALUE, np.float32),
                      rng.dirichlet([1, 1], t).astype(np.float32), np.full(t, -MAX_ABS_VALUE, np.float32),
                      terminated=False, bootstrap_value=MAX_ABS_VALUE)
    check_game(game, GameLimits(max_steps=t))  # accepted: so it must be trainable
    buffer = ReplayBuffer.from_config(config, 4, 2)
    buffer.add_game(game)
    learner = Learner(config, NetworkShape.from_config(config, 4, 2), 0)
    for _ in range(20):
        terms, priorities = learner.train_step(buffer.sample_batch(32, rng))
        assert np.isfinite(terms["total"]) and np.isfinite(priorities).all()


class ScriptedReplay(pb_grpc.ReplayServicer):
    """A replay that answers every SampleBatch with the batch it is given, and counts the calls
    (and when each SampleBatch came)."""

    def __init__(self, batch: pb.Batch) -> None:
        self.batch = batch
        self.calls = 0
        self.times: list[float] = []

    def SampleBatch(self, request, context):
        self.times.append(time.monotonic())
        self.calls += 1
        return pb.SampleBatchResponse(ready=True, batch=self.batch)

    def UpdatePriorities(self, request, context):
        return pb.UpdatePrioritiesResponse(updated=0)


def tiny_batches() -> tuple[pb.Batch, pb.Batch]:
    """A batch the TINY learner trains on, and the same with observations of 3e38."""
    config = load_config("cartpole", ["unroll_steps=5", "td_steps=10"])
    buffer = ReplayBuffer.from_config(config, 4, 2)
    rng = np.random.default_rng(5)
    buffer.add_game(make_game(50, 0.0, rng))
    batch = buffer.sample_batch(32, rng)
    poisoned = batch._replace(observations=np.full_like(batch.observations, 3e38))
    return encode_batch(batch), encode_batch(poisoned)


def assert_backs_off(times: list[float], initial: float, maximum: float) -> None:
    """Calls that came at `times` were retried with Backoff(initial, maximum)
    (services/runtime/grpc_runtime.py): after each answer a pause of at least half the delay,
    which doubles from `initial` up to `maximum`. So each gap is at least that long, however slow
    the machine, and the gaps grow: the last of four or more (at least 4 x initial) is over twice
    the first (at most initial)."""
    gaps = np.diff(times)
    assert len(gaps) >= 4
    least = [0.45 * min(initial * 2 ** k, maximum) for k in range(len(gaps))]
    assert all(gap >= low for gap, low in zip(gaps, least, strict=True)), (gaps, least)
    assert gaps[-1] > 2 * gaps[0], gaps


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_learner_given_a_poison_batch_skips_it_and_backs_off(tmp_path) -> None:
    good, poisoned = tiny_batches()
    scripted = ScriptedReplay(poisoned)
    runtime = ServiceRuntime("replay", "127.0.0.1", 0, None, Security(), 64 << 20)
    pb_grpc.add_ReplayServicer_to_server(scripted, runtime.server)
    runtime.start(["muzero.v1.Replay"])
    learner = start_service("learner", tmp_path, replay_port=runtime.port)
    try:
        learner.wait_serving(START_S)
        wait_for(lambda: "skipped 1 batch" in learner.log(), 60, "the learner to skip the poison batch",
                 problem=lambda: learner.log()[-2000:])
        # each batch refused, the next asked for later and later: Backoff(0.1, 2.0) in batch_source
        wait_for(lambda: len(scripted.times) >= 6, 60, "6 SampleBatch calls", interval=0.05,
                 problem=lambda: learner.log()[-2000:])
        assert_backs_off(scripted.times[:6], initial=0.1, maximum=2.0)
        assert learner.process.poll() is None, learner.log()[-2000:]
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_skipped_batches_total",
                                reason="malformed") >= 5, 30, "the 5 batches counted as skipped")
        assert learner.log().count("skipped") == 1  # logged once
        scripted.batch = good
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") >= 5, 30,
                 "the learner to train once good batches come")
    finally:
        learner.terminate()
        runtime.stop(0)
