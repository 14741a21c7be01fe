"""Issue 35 item 2: a learner whose checkpoint folder cannot be written from the start still
publishes weights, with versions that are unique and grow (from the clock while no reservation
can be written), also across a restart on the same folder; an actor plays with them; and an
actor with no weights to play with says so in its health and its log instead of SERVING.
Real processes, real gRPC. The unwritable folder sits under a plain file (mkdir fails with
ENOTDIR, for root too, where a read-only mode would not stop it)."""

from __future__ import annotations

import grpc
import pytest
from service_helpers import SERVING, TINY, health_status, metric, start_service, wait_for
from test_checkpoints import parameters_health, weights_version
from test_health_truth import serve
from test_poison import ScriptedReplay, tiny_batches

from muzero_core.config import load_config
from services.learner import ParametersServicer
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint


def parameters_serving(port: int) -> bool:
    """The Parameters service answers SERVING (False while the learner is not up yet)."""
    try:
        return parameters_health(port) == SERVING
    except grpc.RpcError:
        return False


def scraped(service, name: str, **labels: str) -> float:
    """A metric of `service`, 0 while its /metrics is not up yet (or has no such sample)."""
    try:
        return metric(service.metrics(), name, **labels)
    except (OSError, KeyError):
        return 0.0


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_learner_that_cannot_write_checkpoints_publishes_growing_versions(tmp_path) -> None:
    good, _ = tiny_batches()
    replay = serve(ScriptedReplay(good), pb_grpc.add_ReplayServicer_to_server)
    (tmp_path / "a-file").write_text("not a folder")
    unwritable = ["--checkpoint-dir", str(tmp_path / "a-file" / "checkpoints")]
    learner = start_service("learner", tmp_path / "learner", replay_port=replay.port, extra=unwritable)
    actor = None
    try:
        # overall health is NOT_SERVING (checkpoint_failed); Parameters serves
        wait_for(lambda: parameters_serving(learner.grpc_port), 120,
                 "the learner's Parameters service", problem=lambda: learner.log()[-2000:])
        first = weights_version(learner.grpc_port)
        assert first > 0, learner.log()[-2000:]
        wait_for(lambda: weights_version(learner.grpc_port) > first, 120, "newer weights",
                 problem=lambda: learner.log()[-2000:])
        samples = learner.metrics()
        assert metric(samples, "muzero_health_problem", reason="checkpoint_failed") == 1
        assert "publishing versions from the clock" in learner.log()
        actor = start_service("actor", tmp_path / "actor", replay_port=replay.port,
                              learner_port=learner.grpc_port)
        wait_for(lambda: scraped(actor, "muzero_actor_env_steps_total") > 0, 180,
                 "the actor to play with the published weights", problem=lambda: actor.log()[-2000:])
        # a restart on the same folder: versions keep growing, none is handed out twice
        last = weights_version(learner.grpc_port)
        assert learner.stop(30) == 0, learner.log()[-2000:]
        learner = start_service("learner", tmp_path / "learner", replay_port=replay.port, extra=unwritable,
                                grpc_port=learner.grpc_port)
        wait_for(lambda: parameters_serving(learner.grpc_port), 120, "the restarted learner",
                 problem=lambda: learner.log()[-2000:])
        assert weights_version(learner.grpc_port) > last
    finally:
        if actor is not None:
            actor.kill()
        learner.kill()
        replay.stop(0)


@pytest.mark.slow  # real services, ~30 s
def test_an_actor_without_weights_says_so_instead_of_serving(tmp_path) -> None:
    # a learner that serves but never publishes (version 0), as one whose publishing is stuck
    params = ParametersServicer(make_fingerprint(load_config("cartpole", TINY), 4, 2))
    learner = serve(params, pb_grpc.add_ParametersServicer_to_server)
    actor = start_service("actor", tmp_path, learner_port=learner.port)
    try:
        # what the learner answers, repeated in the log while the actor waits
        wait_for(lambda: "no weights yet after" in actor.log() and "nothing published yet" in actor.log(),
                 120, "the actor to log that it waits, and why", problem=lambda: actor.log()[-2000:])
        wait_for(lambda: scraped(actor, "muzero_health_problem", reason="waiting_for_weights") == 1,
                 30, "the health problem", problem=lambda: actor.log()[-2000:])
        assert health_status(actor.grpc_port) != SERVING
        assert actor.process.poll() is None  # waiting, not failing
    finally:
        actor.kill()
        learner.stop(0)
