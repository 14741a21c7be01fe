"""Issue 35 item 3: every Batch field is checked where it reaches the learner (dtype, shape,
range, finiteness, the bootstrap fields' consistency) and a batch the learner cannot train on is
skipped, counted, logged once and backed off, never a crash. The process test is a real learner
(`muzero serve learner`, a target network so that the bootstrap fields count) fed over real gRPC
by a replay that answers with each poison in turn."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np
import pytest
from service_helpers import make_game, metric, start_service, wait_for
from test_poison import ScriptedReplay

from muzero_core.config import load_config
from muzero_core.replay_buffer import Batch, ReplayBuffer
from services.replay.game_validation import GameRejected, check_batch
from services.runtime.grpc_runtime import Security, ServiceRuntime
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import BatchShape, WireError, decode_batch, encode_array, encode_batch

TARGET_NETWORK = ["unroll_steps=5", "td_steps=10", "target_network_interval=10"]
B, K, OBS, A = 32, 5, 4, 2
SHAPE = BatchShape(B, K, OBS, A, bootstrap=True)


def good_batch() -> Batch:
    """A batch the TINY learner with a target network trains on (bootstrap fields [B, K+1, ...])."""
    buffer = ReplayBuffer.from_config(load_config("cartpole", TARGET_NETWORK), OBS, A)
    rng = np.random.default_rng(7)
    for tag in range(3):
        game = make_game(40, float(tag), rng)
        game.terminated = tag != 0
        buffer.add_game(game)
    batch = buffer.sample_batch(B, rng)
    assert batch.bootstrap_observations.shape == (B, K + 1, OBS)
    return batch


def poisoned(batch: Batch, field: str, value) -> Batch:
    array = np.array(getattr(batch, field), copy=True)
    array[...] = value
    return batch._replace(**{field: array})


# each: (what, the message to send) from the good batch; all came from the adversarial run or
# are the same kind of thing for another field
POISONS: dict[str, Callable[[Batch], pb.Batch]] = {
    "bootstrap observations [B, K, O]": lambda b: encode_batch(
        b._replace(bootstrap_observations=b.bootstrap_observations[:, :K])),
    "bootstrap observations [B, 0, O]": lambda b: encode_batch(
        b._replace(bootstrap_observations=b.bootstrap_observations[:, :0])),
    "bootstrap discounts of NaN": lambda b: encode_batch(poisoned(b, "bootstrap_discounts", np.nan)),
    "bootstrap discounts of 1e30": lambda b: encode_batch(poisoned(b, "bootstrap_discounts", 1e30)),
    "bootstrap observations of 3e38": lambda b: encode_batch(poisoned(b, "bootstrap_observations", 3e38)),
    "observations of 3e38": lambda b: encode_batch(poisoned(b, "observations", 3e38)),
    "actions of 2^40": lambda b: encode_batch(poisoned(b, "actions", 2 ** 40)),
    "actions of -1": lambda b: encode_batch(poisoned(b, "actions", -1)),
    "observations as float64": lambda b: encode_batch(
        b._replace(observations=b.observations.astype(np.float64))),
    "actions as float32": lambda b: encode_batch(b._replace(actions=b.actions.astype(np.float32))),
    "actions [B, K+1]": lambda b: encode_batch(b._replace(actions=np.zeros((B, K + 1), np.int64))),
    "policies of 3 actions": lambda b: encode_batch(
        b._replace(target_policies=np.full((B, K + 1, 3), 1 / 3, np.float32))),
    "rows of another size": lambda b: encode_batch(Batch(*(a[:B - 1] for a in b))),
    "weights of -1": lambda b: encode_batch(poisoned(b, "weights", -1.0)),
    "weights of 1e30": lambda b: encode_batch(poisoned(b, "weights", 1e30)),
    "target values of infinity": lambda b: encode_batch(poisoned(b, "target_values", np.inf)),
    "target rewards of 1e30": lambda b: encode_batch(poisoned(b, "target_rewards", 1e30)),
    "a mask of 0.5": lambda b: encode_batch(poisoned(b, "mask", 0.5)),
    "policies that do not sum to 1": lambda b: encode_batch(poisoned(b, "target_policies", 0.9)),
    "negative position ids": lambda b: encode_batch(poisoned(b, "position_ids", -5)),
    "target steps of 2^62": lambda b: encode_batch(poisoned(b, "target_steps", 2 ** 62)),
    "a field missing": lambda b: pb.Batch(**{name: encode_array(getattr(b, name))
                                             for name in Batch._fields if name != "weights"}),
}


def test_the_good_batch_passes() -> None:
    batch = decode_batch(encode_batch(good_batch()), SHAPE)
    check_batch(batch, A)


@pytest.mark.parametrize("what", POISONS)
def test_every_poison_is_refused_on_arrival(what: str) -> None:
    message = POISONS[what](good_batch())
    with pytest.raises((WireError, GameRejected)):
        check_batch(decode_batch(message, SHAPE), A)


def test_without_a_shape_the_fields_must_agree_with_each_other() -> None:
    batch = good_batch()
    decode_batch(encode_batch(batch))  # consistent with itself
    for what in ("bootstrap observations [B, K, O]", "actions [B, K+1]", "observations as float64",
                 "a field missing"):
        with pytest.raises(WireError):
            decode_batch(POISONS[what](batch))


class CyclingReplay(ScriptedReplay):
    """Answers SampleBatch with each poison in turn, then (once told) with the good batch."""

    def __init__(self, poisons: list[pb.Batch], good: pb.Batch) -> None:
        super().__init__(good)
        self.poisons = poisons
        self.healed = threading.Event()

    def SampleBatch(self, request, context):
        self.calls += 1
        if self.healed.is_set():
            return pb.SampleBatchResponse(ready=True, batch=self.batch)
        return pb.SampleBatchResponse(ready=True, batch=self.poisons[(self.calls - 1) % len(self.poisons)])


@pytest.mark.slow  # real services, ~30 s
def test_a_learner_fed_every_poison_skips_each_and_trains_on_the_good_batches(tmp_path) -> None:
    good = good_batch()
    poisons = [make(good) for make in POISONS.values()]
    replay = CyclingReplay(poisons, encode_batch(good))
    runtime = ServiceRuntime("replay", "127.0.0.1", 0, None, Security(), 64 << 20)
    pb_grpc.add_ReplayServicer_to_server(replay, runtime.server)
    runtime.start(["muzero.v1.Replay"])
    learner = start_service("learner", tmp_path, replay_port=runtime.port,
                            overrides=["target_network_interval=10", "pretrain_steps=0"])
    try:
        learner.wait_serving(timeout=180)

        def skipped() -> float:
            if learner.process.poll() is not None:
                raise AssertionError(f"the learner exited ({learner.process.returncode}):\n"
                                     f"{learner.log()[-3000:]}")
            return sum(v for labels, v in learner.metrics().get("muzero_learner_skipped_batches_total", []))
        wait_for(lambda: skipped() >= len(poisons), 180, f"the learner to skip all {len(poisons)} poisons",
                 problem=lambda: learner.log()[-3000:])
        assert metric(learner.metrics(), "muzero_learner_training_step") == 0, "trained on a poison"
        assert metric(learner.metrics(), "muzero_learner_skipped_batches_total",
                      reason="malformed") >= len(poisons)
        assert learner.log().count("skipped 1 batch(es) so far") == 1  # logged once, not per batch
        replay.healed.set()
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") >= 5, 120,
                 "the learner to train once good batches come", problem=lambda: learner.log()[-3000:])
        assert learner.process.poll() is None
    finally:
        learner.terminate()
        runtime.stop(0)
