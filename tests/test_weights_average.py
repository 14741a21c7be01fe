"""`weights_average_decay`: acting sees an exponential moving average of the learner's weights,
kept across a checkpoint; with 0 it sees the learner's own."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from test_learner_device import SHAPE, replay

from muzero_core.config import ConfigError, load_config
from muzero_core.inference import export_weights
from muzero_core.learner import Learner, acting_state


def learner(decay: float) -> Learner:
    return Learner(load_config("cartpole", ["device=cpu", "unroll_steps=3",
                                            f"weights_average_decay={decay}"]), SHAPE, seed=0)


def flat(network: torch.nn.Module) -> np.ndarray:
    return torch.cat([p.detach().flatten() for p in network.parameters()]).numpy().astype(np.float64)


def test_the_average_follows_the_warmed_up_recursion() -> None:
    decay = 0.5
    lr, rb, rng = learner(decay), replay(), np.random.default_rng(1)
    expected = flat(lr.network)
    for t in range(30):  # the warm-up's (1 + t) / (10 + t) until t = 8, then the decay itself
        lr.train_step(rb.sample_batch(16, rng))
        d = min(decay, (1 + t) / (10 + t))
        expected = d * expected + (1 - d) * flat(lr.network)
    np.testing.assert_allclose(flat(lr.acting_network), expected, rtol=1e-4, atol=1e-6)
    assert not np.allclose(flat(lr.acting_network), flat(lr.network))  # acting lags the learner
    exported = export_weights(lr.acting_network)
    got = lr.export()
    for a, b in zip(got.representation_w, exported.representation_w, strict=True):
        np.testing.assert_array_equal(a, b)


def test_without_a_decay_acting_is_the_learner() -> None:
    lr, rb, rng = learner(0.0), replay(), np.random.default_rng(1)
    for _ in range(3):
        lr.train_step(rb.sample_batch(16, rng))
    assert lr.acting_network is lr.network and "average" not in lr.state_dict()
    assert acting_state(lr.state_dict()) is not None


def test_a_checkpoint_keeps_the_average() -> None:
    lr, rb, rng = learner(0.99), replay(), np.random.default_rng(1)
    for _ in range(5):
        lr.train_step(rb.sample_batch(16, rng))
    state = lr.state_dict()
    again = learner(0.99)
    again.load_state_dict(state)
    np.testing.assert_array_equal(flat(again.acting_network), flat(lr.acting_network))
    np.testing.assert_array_equal(flat(again.network), flat(lr.network))
    # a checkpoint made without an average starts it at that checkpoint's weights
    plain = learner(0.0)
    plain.load_state_dict({k: v for k, v in state.items() if k != "average"})
    started = learner(0.99)
    started.load_state_dict(plain.state_dict())
    np.testing.assert_array_equal(flat(started.acting_network), flat(lr.network))


@pytest.mark.parametrize("value", ["1.0", "-0.1"])
def test_a_decay_outside_0_1_names_the_key(value: str) -> None:
    with pytest.raises(ConfigError, match="weights_average_decay"):
        load_config("cartpole", [f"weights_average_decay={value}"])
