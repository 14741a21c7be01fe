"""Health that tells the truth and retries that end: no orphan priority keys when updates race
evictions, a full Redis reported (UNAVAILABLE, NOT_SERVING, a metric) while the learner keeps
training, retries that back off and give up on a refusal with a clear exit, and an essential
thread whose death takes the service down instead of leaving it silently broken. Real gRPC on
loopback, real Redis, services as real processes where the behaviour is the process's."""

from __future__ import annotations

import argparse
import os
import threading
import time
import uuid

import grpc
import numpy as np
import pytest
from grpc_health.v1 import health_pb2
from service_helpers import (
    SERVING,
    TINY,
    RedisServer,
    add_request,
    health_status,
    make_game,
    metric,
    replay_server,
    start_service,
    wait_for,
)
from test_poison import START_S, ScriptedReplay, assert_backs_off, tiny_batches

from muzero_core.config import load_config
from muzero_core.networks import MuZeroNetwork, NetworkShape
from services.actor import ActorService
from services.learner import LearnerService, ParametersServicer
from services.replay.replay_store import RedisReplayStore
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Security, ServiceRuntime, connect
from services.runtime.health_board import essential_thread
from services.runtime.settings import add_serve_arguments, settings_from_args
from services.runtime.weights_follower import WeightsFollower
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_array, encode_state_dict
from services.wire.fingerprint import make_fingerprint

NOT_SERVING = health_pb2.HealthCheckResponse.NOT_SERVING
SHAPE = NetworkShape.from_config(load_config("cartpole"), 4, 2)


def serve(servicer, add) -> ServiceRuntime:
    runtime = ServiceRuntime("test", "127.0.0.1", 0, None, Security(), 64 << 20)
    add(servicer, runtime.server)
    runtime.start([])
    return runtime


# finding 4 ---------------------------------------------------------------------------------------

def prio_orphans(store: RedisReplayStore) -> set[int]:
    stored = set(store.game_ids())
    prio = {int(k.rsplit(b":", 1)[1]) for k in store.client.scan_iter(match=f"{store.prefix}:prio:*")}
    return prio - stored


def test_priorities_of_an_evicted_game_create_no_key(redis_server) -> None:
    store = RedisReplayStore(redis_server.url, f"orphan-{uuid.uuid4().hex[:8]}", 2, 4, 2)
    try:
        rng = np.random.default_rng(0)
        results = store.add_games([(f"g{i}", make_game(5, float(i), rng), "t", 0) for i in range(3)])
        evicted = results[-1].evicted[0]  # a window of 2: the first game is gone
        written = store.update_priorities(np.array([evicted, results[-1].game_id]), np.array([1, 1]),
                                          np.array([3.0, 4.0], np.float32))
        assert written == 1
        assert prio_orphans(store) == set()
        assert store.client.exists(f"{store.prefix}:prio:{evicted}") == 0
    finally:
        store.clear()


def test_a_flood_of_updates_racing_evictions_leaves_no_orphans(redis_server) -> None:
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1", "replay_buffer_size=5"]) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("seed", make_game(20, 0.0, rng))]), timeout=10)
        stop = threading.Event()
        errors: list[BaseException] = []

        def push() -> None:
            i = 0
            while not stop.is_set():
                r.stub.AddGames(add_request(r.fingerprint, [(f"p{i}", make_game(20, 1.0, rng))]), timeout=10)
                i += 1

        updates = [0]

        def prioritise() -> None:
            while not stop.is_set():
                ids = np.arange(r.servicer.buffer.head_id, r.servicer.buffer.tail_id, dtype=np.int64)
                r.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
                    fingerprint=r.fingerprint, position_ids=encode_array(ids),
                    priorities=encode_array(np.ones(len(ids), np.float32))), timeout=10)
                updates[0] += 1

        def guarded(fn):
            def run() -> None:
                try:
                    fn()
                except BaseException as exc:
                    errors.append(exc)
            return run
        threads = [threading.Thread(target=guarded(f)) for f in (push, push, prioritise, prioritise)]
        for t in threads:
            t.start()
        try:  # until pushes have evicted games (a window of 5) that updates were naming
            wait_for(lambda: errors or (r.servicer.games_added_total > 20 and updates[0] >= 20), 120,
                     "20 games pushed and 20 priority updates racing their evictions", interval=0.05,
                     problem=lambda: f"{r.servicer.games_added_total} games, {updates[0]} updates")
        finally:
            stop.set()
        for t in threads:
            t.join(20)
        assert not errors, errors
        assert r.servicer.games_added_total > 20 and updates[0] >= 20
        assert prio_orphans(r.store) == set()


# finding 5 ---------------------------------------------------------------------------------------

@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_full_redis_is_unavailable_not_serving_and_the_learner_trains_on(tmp_path) -> None:
    redis = RedisServer(tmp_path / "redis").start()
    replay = start_service("replay", tmp_path, redis_url=redis.url, redis_prefix="full")
    learner = None
    try:
        replay.wait_serving(START_S)
        channel = connect(f"127.0.0.1:{replay.grpc_port}", Security(), 64 << 20)
        stub = pb_grpc.ReplayStub(channel)
        fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
        rng = np.random.default_rng(2)
        for i in range(6):  # enough for the learner to sample (min_replay_positions=200)
            stub.AddGames(add_request(fingerprint, [(f"g{i}", make_game(50, 0.0, rng))]), timeout=10)
        client = redis.client()
        client.config_set("maxmemory-policy", "noeviction")
        client.config_set("maxmemory", int(client.info("memory")["used_memory"]) + 64 * 1024)
        with pytest.raises(grpc.RpcError) as err:
            for i in range(100):
                stub.AddGames(add_request(fingerprint, [(f"f{i}", make_game(100, 0.0, rng))]), timeout=10)
        assert err.value.code() == grpc.StatusCode.UNAVAILABLE, err.value.details()
        assert "out of memory" in err.value.details() and "maxmemory" in err.value.details()
        assert health_status(replay.grpc_port) == NOT_SERVING
        samples = replay.metrics()
        assert metric(samples, "muzero_replay_redis_full") == 1
        assert metric(samples, "muzero_health_problem", reason="redis_full") == 1
        # the learner samples (reads work) but its priorities are refused: it says so and trains on
        learner = start_service("learner", tmp_path, replay_port=replay.grpc_port)
        learner.wait_serving(START_S)
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") >= 150, START_S,
                 "150 steps with a full Redis (the priority queue holds 64)",
                 problem=lambda: learner.log()[-2000:])
        log = learner.log()
        assert "priorities not taken by replay (UNAVAILABLE" in log and "out of memory" in log
        assert metric(learner.metrics(), "muzero_learner_priority_updates_dropped_total") > 0
        client.config_set("maxmemory", 0)
        stub.AddGames(add_request(fingerprint, [("after", make_game(10, 0.0, rng))]), timeout=10)
        wait_for(lambda: health_status(replay.grpc_port) == SERVING, 60, "replay to serve again")
        assert metric(replay.metrics(), "muzero_replay_redis_full") == 0
        wait_for(lambda: "replay takes priorities again" in learner.log(), 60, "the learner's priorities")
        channel.close()
    finally:
        if learner is not None:
            learner.terminate()
        replay.terminate()
        redis.stop()


# findings 6 and 7 --------------------------------------------------------------------------------

class ScriptedParameters(pb_grpc.ParametersServicer):
    """A learner that answers GetWeights as told, and counts the calls (and when each came)."""

    def __init__(self, answer=None, refuse: grpc.StatusCode | None = None) -> None:
        self.answer, self.refuse, self.calls = answer, refuse, 0
        self.times: list[float] = []

    def GetWeights(self, request, context):
        self.times.append(time.monotonic())
        self.calls += 1
        if self.refuse is not None:
            context.abort(self.refuse, "scripted refusal")
        return self.answer


def follower_against(servicer) -> tuple[ServiceRuntime, ServiceRuntime, WeightsFollower, grpc.Channel]:
    """A follower (with a board of its own runtime) following a scripted learner."""
    learner = serve(servicer, pb_grpc.add_ParametersServicer_to_server)
    own = ServiceRuntime("actor", "127.0.0.1", 0, None, Security(), 1 << 20)
    own.start([])
    channel = connect(f"127.0.0.1:{learner.port}", Security(), 64 << 20)
    follower = WeightsFollower(channel, make_fingerprint(load_config("cartpole"), 4, 2), SHAPE,
                               own.stop_event, board=own.board)
    return learner, own, follower, channel


def test_malformed_weights_are_retried_with_backoff() -> None:
    wrong = MuZeroNetwork(NetworkShape(4, 2, 8, (32,), 5, 20)).state_dict()  # hidden 32, not 16
    servicer = ScriptedParameters(pb.WeightsResponse(updated=True, version=3,
                                                     tensors=encode_state_dict(wrong)))
    learner, own, follower, channel = follower_against(servicer)
    try:
        follower.start()
        wait_for(lambda: len(servicer.times) >= 5, 60, "5 GetWeights calls", interval=0.05)
        assert_backs_off(servicer.times[:5], initial=0.2, maximum=5.0)  # the follower's Backoff
        assert follower.snapshot is None and follower.thread.is_alive()
    finally:
        own.stop_event.set()
        follower.thread.join(10)
        channel.close()
        learner.stop(0)
        own.stop(0)


@pytest.mark.parametrize("code", [grpc.StatusCode.UNAUTHENTICATED, grpc.StatusCode.FAILED_PRECONDITION])
def test_a_refusing_learner_ends_the_follower_with_the_cause(code) -> None:
    servicer = ScriptedParameters(refuse=code)
    learner, own, follower, channel = follower_against(servicer)
    try:
        follower.start()
        assert follower.wait_first() is None  # stopped, not waiting for ever
        follower.thread.join(5)
        assert servicer.calls == 1
        assert own.board.fatal == f"the learner refuses us ({code.name}): scripted refusal"
        assert health_status(own.port) == NOT_SERVING
    finally:
        channel.close()
        learner.stop(0)
        own.stop(0)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_an_actor_with_a_wrong_token_exits_with_the_reason(tmp_path) -> None:
    learner = start_service("learner", tmp_path, env={**os.environ, "MUZERO_TOKEN": "right"})
    actor = start_service("actor", tmp_path, learner_port=learner.grpc_port,
                          env={**os.environ, "MUZERO_TOKEN": "wrong"})
    try:
        learner.wait_serving(START_S)
        code = actor.process.wait(START_S)
        log = actor.log()
        assert code == 1, log[-2000:]
        assert "the learner refuses us (UNAUTHENTICATED)" in log and "actor exits with an error" in log
    finally:
        actor.kill()
        learner.terminate()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_learner_refused_by_replay_exits_instead_of_retrying(tmp_path) -> None:
    class Refusing(ScriptedReplay):
        def SampleBatch(self, request, context):
            self.calls += 1
            context.abort(grpc.StatusCode.FAILED_PRECONDITION, "config fingerprint differs: scripted")

    replay = serve(Refusing(pb.Batch()), pb_grpc.add_ReplayServicer_to_server)
    learner = start_service("learner", tmp_path, replay_port=replay.port)
    try:
        code = learner.process.wait(START_S)
        assert code == 1, learner.log()[-2000:]
        assert "replay refuses the learner (FAILED_PRECONDITION)" in learner.log()
    finally:
        learner.kill()
        replay.stop(0)


# finding 13 --------------------------------------------------------------------------------------

def test_an_essential_thread_that_dies_takes_health_down() -> None:
    runtime = ServiceRuntime("actor", "127.0.0.1", 0, None, Security(), 1 << 20)
    runtime.start([])
    try:
        assert health_status(runtime.port) == SERVING

        def broken() -> None:
            raise KeyError("a bug")
        thread = essential_thread(runtime.board, "push", broken)
        thread.start()
        thread.join(5)
        assert runtime.stop_event.is_set()
        assert runtime.board.fatal == "thread 'push' died: KeyError: 'a bug'"
        assert health_status(runtime.port) == NOT_SERVING
    finally:
        runtime.stop(0)


def in_process_learner(tmp_path, replay_port: int) -> tuple[LearnerService, ServiceRuntime]:
    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    args = parser.parse_args(["learner", "--grpc-port", "0", "--metrics-port", "0",
                              "--replay-address", f"127.0.0.1:{replay_port}", "--out", str(tmp_path),
                              "--checkpoint-dir", str(tmp_path / "checkpoints"),
                              *[x for item in TINY for x in ("--set", item)]])
    settings = settings_from_args(args)
    runtime = ServiceRuntime("learner", "127.0.0.1", 0, None, Security(), settings.max_message_bytes)
    ctx = ServiceContext(settings, runtime, make_fingerprint(settings.config, 4, 2),
                         NetworkShape.from_config(settings.config, 4, 2))
    return LearnerService(ctx, feeder_process=False), runtime  # its stubs reachable here


def test_the_learner_stops_when_its_priorities_thread_dies(tmp_path) -> None:
    good, _ = tiny_batches()
    replay = serve(ScriptedReplay(good), pb_grpc.add_ReplayServicer_to_server)
    service, runtime = in_process_learner(tmp_path, replay.port)
    runtime.start(["muzero.v1.Parameters"])
    runner = threading.Thread(target=service.run)
    try:
        runner.start()
        wait_for(lambda: service.learner.step >= 5, 30, "5 learner steps")
        def bug(*args, **kwargs):
            raise RuntimeError("a bug")  # not an RpcError: what a bug in the thread would raise
        service.replays[0].UpdatePriorities = bug  # the batches keep coming over real gRPC
        runner.join(30)
        assert not runner.is_alive(), "the learner went on without its priorities thread"
        assert runtime.board.fatal == "thread 'priorities' died: RuntimeError: a bug"
        assert health_status(runtime.port) == NOT_SERVING
    finally:
        runtime.stop_event.set()
        runner.join(10)
        runtime.stop(0)
        replay.stop(0)


def test_reanalysis_refused_by_replay_exits_instead_of_retrying(tmp_path) -> None:
    class Refusing(ScriptedReplay):
        def GetGameForReanalysis(self, request, context):
            self.calls += 1
            context.abort(grpc.StatusCode.UNAUTHENTICATED, "missing or wrong token (scripted)")

    params = ParametersServicer(make_fingerprint(load_config("cartpole", TINY), 4, 2))
    params.publish(1, 0, 0, MuZeroNetwork(SHAPE).state_dict())
    learner = serve(params, pb_grpc.add_ParametersServicer_to_server)
    refusing = Refusing(pb.Batch())
    replay = serve(refusing, pb_grpc.add_ReplayServicer_to_server)
    reanalyze = start_service("reanalyze", tmp_path, replay_port=replay.port, learner_port=learner.port)
    try:
        code = reanalyze.process.wait(START_S)
        assert code == 1, reanalyze.log()[-2000:]
        assert "replay refuses reanalysis (UNAUTHENTICATED)" in reanalyze.log()
        assert refusing.calls == 1
    finally:
        reanalyze.kill()
        replay.stop(0)
        learner.stop(0)


def test_the_weights_thread_dying_takes_the_service_down() -> None:
    params = ParametersServicer(make_fingerprint(load_config("cartpole"), 4, 2))
    learner, own, follower, channel = follower_against(params)
    try:
        def bug(*args, **kwargs):
            raise ValueError("a bug")  # not an RpcError
        follower.stub.GetWeights = bug
        follower.start()
        follower.thread.join(10)
        assert own.board.fatal == "thread 'weights' died: ValueError: a bug"
        assert follower.wait_first() is None  # those waiting for weights are released
        assert health_status(own.port) == NOT_SERVING
    finally:
        channel.close()
        learner.stop(0)
        own.stop(0)


def test_the_actor_stops_when_its_push_thread_dies(tmp_path) -> None:
    class Accepting(ScriptedReplay):
        def AddGames(self, request, context):
            self.calls += 1
            return pb.AddGamesResponse(stored=len(request.games))

    config = load_config("cartpole", TINY)
    params = ParametersServicer(make_fingerprint(config, 4, 2))
    params.publish(1, 0, 0, MuZeroNetwork(NetworkShape.from_config(config, 4, 2)).state_dict())
    learner = serve(params, pb_grpc.add_ParametersServicer_to_server)
    accepting = Accepting(pb.Batch())
    replay = serve(accepting, pb_grpc.add_ReplayServicer_to_server)
    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    settings = settings_from_args(parser.parse_args([
        "actor", "--grpc-port", "0", "--metrics-port", "0", "--replay-address", f"127.0.0.1:{replay.port}",
        "--learner-address", f"127.0.0.1:{learner.port}", "--out", str(tmp_path),
        *[x for item in TINY for x in ("--set", item)]]))
    runtime = ServiceRuntime("actor", "127.0.0.1", 0, None, Security(), settings.max_message_bytes)
    service = ActorService(ServiceContext(settings, runtime, make_fingerprint(config, 4, 2),
                                          NetworkShape.from_config(config, 4, 2)))
    runtime.start([])
    runner = threading.Thread(target=service.run)
    try:
        runner.start()
        wait_for(lambda: accepting.calls >= 1, 60, "a first game pushed")

        def bug(*args, **kwargs):
            raise RuntimeError("a bug")  # not an RpcError
        service.replay.AddGames = bug  # the next game's push raises
        runner.join(60)
        assert not runner.is_alive(), "the actor played on without its push thread"
        assert runtime.board.fatal == "thread 'push' died: RuntimeError: a bug"
        assert health_status(runtime.port) == NOT_SERVING
    finally:
        runtime.stop_event.set()
        runner.join(10)
        runtime.stop(0)
        replay.stop(0)
        learner.stop(0)
