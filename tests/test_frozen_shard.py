"""Issue 35 item 5: a frozen replay shard (SIGSTOP) costs the learner a bounded share of its rate.
The learner (a real process) samples two real replay shards (real processes, real Redis); one is
frozen: the learner's health names it (degraded: NOT_SERVING overall, Parameters SERVING), it
keeps training from the other, and it waits on the frozen shard once per outage (the SampleBatch
in flight when it froze), not at every batch: the shard is probed in the background and
readmitted once it answers, which it is once thawed. Behaviour, not timings: the test counts the
calls that ran into the deadline while the learner made hundreds of steps."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
from service_helpers import (
    SERVING,
    TINY,
    add_request,
    health_status,
    make_game,
    metric,
    start_service,
    wait_for,
)
from test_checkpoints import parameters_health

from muzero_core.config import load_config
from services.runtime.grpc_runtime import Security, connect
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint


def deadline_calls(samples: dict, method: str) -> float:
    return sum(v for labels, v in samples.get("muzero_grpc_errors_total", [])
               if labels.get("side") == "client" and labels.get("method") == method
               and labels.get("code") == "DEADLINE_EXCEEDED")


def away(learner) -> float:
    """1 while the learner's health has a shard away, 0 before the problem is first set or after."""
    try:
        return metric(learner.metrics(), "muzero_health_problem", reason="replay_shard_away")
    except KeyError:
        return 0.0


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_frozen_shard_is_left_out_named_and_readmitted(tmp_path, redis_server) -> None:
    fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
    shards = [start_service("replay", tmp_path / f"shard{i}", redis_url=redis_server.url,
                            redis_prefix=f"frozen-{os.getpid()}-{i}", name=f"replay{i}") for i in range(2)]
    learner = None
    try:
        rng = np.random.default_rng(0)
        for i, shard in enumerate(shards):
            shard.wait_serving(timeout=180)
            channel = connect(f"127.0.0.1:{shard.grpc_port}", Security(), 64 << 20)
            games = [(f"s{i}g{g}", make_game(40, float(g), rng)) for g in range(10)]  # 400 positions
            pb_grpc.ReplayStub(channel).AddGames(add_request(fingerprint, games), timeout=30)
            channel.close()
        addresses = ",".join(f"127.0.0.1:{s.grpc_port}" for s in shards)
        learner = start_service("learner", tmp_path / "learner", extra=["--replay-address", addresses])
        learner.wait_serving(timeout=180)

        def steps() -> float:
            return metric(learner.metrics(), "muzero_learner_steps_total")
        wait_for(lambda: steps() >= 50, 120, "the learner to train from both shards",
                 problem=lambda: learner.log()[-2000:])
        frozen = shards[1]
        os.kill(frozen.process.pid, signal.SIGSTOP)
        try:
            wait_for(lambda: away(learner) == 1, 60, "the learner's health to name the frozen shard",
                     problem=lambda: learner.log()[-2000:])
            assert f"replay shard 1 (127.0.0.1:{frozen.grpc_port})" in learner.log()
            assert health_status(learner.grpc_port) != SERVING
            assert parameters_health(learner.grpc_port) == SERVING  # it still serves weights
            start = steps()
            waited = deadline_calls(learner.metrics(), "/muzero.v1.Replay/SampleBatch")
            # hundreds of steps from the other shard while this one stays frozen
            wait_for(lambda: steps() >= start + 300, 180, "training to go on from the other shard",
                     problem=lambda: learner.log()[-2000:])
            # the batches drawn meanwhile did not wait on the frozen shard (each wait would be a
            # SampleBatch past its deadline): at most one more, the one in flight at the freeze
            assert deadline_calls(learner.metrics(), "/muzero.v1.Replay/SampleBatch") <= waited + 1
        finally:
            os.kill(frozen.process.pid, signal.SIGCONT)
        wait_for(lambda: away(learner) == 0, 180, "the thawed shard to be readmitted",
                 problem=lambda: learner.log()[-2000:])
        assert "answers again" in learner.log()
        assert learner.process.poll() is None
    finally:
        if learner is not None:
            learner.terminate()
        for shard in shards:
            shard.stop(10)
