"""Callers cannot take every gRPC worker thread: Health.Watch (which needs no token) is not served,
and long polls or rate-limited calls beyond the pool's wait slots answer at once, so health and
quick calls still answer while many callers wait. Real gRPC on loopback, real Redis.

No time windows: the test waits until every wait slot is held and every other caller has been
answered, then asks for health and a quick call with a deadline shorter than the waits held, so
that they can only answer from a thread that no waiting call holds, and checks the slots are still
all held once they have."""

from __future__ import annotations

import time

import grpc
import numpy as np
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc
from service_helpers import SERVING, add_request, make_game, wait_for

from muzero_core.config import load_config
from muzero_core.networks import MuZeroNetwork, NetworkShape
from services.learner import ParametersServicer
from services.replay.replay_service import ReplayServicer
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import Security, ServiceRuntime, connect
from services.runtime.metrics import ReplayMetrics
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint

CONFIG = load_config("cartpole")
FINGERPRINT = make_fingerprint(CONFIG, 4, 2)
WORKERS = 8  # 6 wait slots, 2 threads kept for calls that do not wait
HELD_S = 60  # how long a held call would wait; the quick calls' deadlines are far shorter
QUICK_S = 20


def health_check(port: int, timeout: float = 2.0) -> int:
    channel = connect(f"127.0.0.1:{port}", Security(), 1 << 20)
    try:
        return health_pb2_grpc.HealthStub(channel).Check(health_pb2.HealthCheckRequest(),
                                                         timeout=timeout).status
    finally:
        channel.close()


def answered_at_once(slots, calls: list) -> list | None:
    """The calls answered, once every wait slot is held and all calls but those have answered."""
    done = [c for c in calls if c.done()]
    return done if slots.in_use == slots.limit and len(done) == len(calls) - slots.limit else None


def test_health_watch_streams_and_long_polls_leave_the_learner_answering() -> None:
    runtime = ServiceRuntime("learner", "127.0.0.1", 0, None, Security(), 1 << 20, workers=WORKERS)
    params = ParametersServicer(FINGERPRINT, runtime.wait_slots)
    pb_grpc.add_ParametersServicer_to_server(params, runtime.server)
    runtime.start(["muzero.v1.Parameters"])
    state = MuZeroNetwork(NetworkShape.from_config(CONFIG, 4, 2)).state_dict()
    params.publish(1, 0, 0, state)
    channel = connect(f"127.0.0.1:{runtime.port}", Security(), 64 << 20)
    watches = []
    try:
        health = health_pb2_grpc.HealthStub(channel)
        watches = [health.Watch(health_pb2.HealthCheckRequest()) for _ in range(2 * WORKERS)]
        with pytest.raises(grpc.RpcError) as err:
            next(watches[0])
        assert err.value.code() == grpc.StatusCode.UNIMPLEMENTED
        stub = pb_grpc.ParametersStub(channel)
        polls = [stub.GetWeights.future(pb.GetWeightsRequest(fingerprint=FINGERPRINT, since_version=1,
                                                             max_wait_s=HELD_S), timeout=HELD_S + 30)
                 for _ in range(2 * WORKERS)]
        slots = runtime.wait_slots
        assert slots.limit == WORKERS - 2
        answered = wait_for(lambda: answered_at_once(slots, polls), 60,
                            "every wait slot held and the other polls answered", interval=0.05,
                            problem=lambda: f"{slots.in_use} held, {sum(p.done() for p in polls)} answered")
        held = [p for p in polls if p not in answered]
        assert all(not p.result().updated and p.result().version == 1 for p in answered)  # "nothing newer"
        assert health_check(runtime.port, timeout=QUICK_S) == SERVING
        quick = stub.GetWeights(pb.GetWeightsRequest(fingerprint=FINGERPRINT), timeout=QUICK_S)
        assert quick.updated and quick.version == 1
        # answered while every slot was held: from the threads kept for calls that do not wait
        assert slots.in_use == slots.limit and not any(p.done() for p in held)
        params.publish(2, 1, 1, state)
        replies = [p.result() for p in held]
        assert all(r.updated and r.version == 2 for r in replies)  # those held got version 2
        assert slots.in_use == 0  # given back before each answered
    finally:
        for watch in watches:
            watch.cancel()
        channel.close()
        runtime.stop(0)


def test_rate_limited_inserts_leave_sampling_answering(redis_server) -> None:
    # one training step per environment step, no slack: inserts wait for samples
    config = load_config("cartpole", ["min_replay_positions=1", "train_steps_per_env_step=1",
                                      "rate_limit_slack=0"])
    store = RedisReplayStore(redis_server.url, f"pool-{time.monotonic_ns()}", 500, 4, 2)
    runtime = ServiceRuntime("replay", "127.0.0.1", 0, None, Security(), 8 << 20, workers=WORKERS)
    servicer = ReplayServicer(config, FINGERPRINT, store, ReplayMetrics(runtime.registry),
                              insert_wait_s=HELD_S, slots=runtime.wait_slots)
    servicer.rebuild()
    pb_grpc.add_ReplayServicer_to_server(servicer, runtime.server)
    runtime.start(["muzero.v1.Replay"])
    channel = connect(f"127.0.0.1:{runtime.port}", Security(), 8 << 20)
    rng = np.random.default_rng(0)
    try:
        stub = pb_grpc.ReplayStub(channel)
        stub.AddGames(add_request(FINGERPRINT, [("first", make_game(50, 0.0, rng))]), timeout=10)
        waiting = [stub.AddGames.future(add_request(FINGERPRINT, [(f"w{i}", make_game(50, 0.0, rng))]),
                                        timeout=HELD_S + 30) for i in range(2 * WORKERS)]
        slots = runtime.wait_slots
        refused = wait_for(lambda: answered_at_once(slots, waiting), 60,
                           "every wait slot held and the other inserts refused", interval=0.05,
                           problem=lambda: f"{slots.in_use} held, {sum(f.done() for f in waiting)} answered")
        assert all(f.exception().code() == grpc.StatusCode.RESOURCE_EXHAUSTED for f in refused)
        held = [f for f in waiting if f not in refused]
        assert health_check(runtime.port, timeout=QUICK_S) == SERVING
        assert slots.in_use == slots.limit and not any(f.done() for f in held)  # all still waiting
        # only a sample lets a held insert go on: a pool they had taken would answer it when they
        # give up (after HELD_S), past its deadline
        batch = stub.SampleBatch(pb.SampleBatchRequest(fingerprint=FINGERPRINT, batch_size=8),
                                 timeout=QUICK_S)
        assert batch.ready
        assert not any(f.done() and f.exception() is not None for f in held)  # none gave up
    finally:
        channel.close()
        runtime.stop(0)
        store.clear()
