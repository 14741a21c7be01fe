"""`max_grad_norm`: the learner clips the gradient's global norm before the optimiser sees it."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from test_learner_device import SHAPE, replay

from muzero_core.config import ConfigError, load_config
from muzero_core.learner import Learner


def norms_seen_by_optimiser(max_grad_norm: float, count: int = 4) -> list[float]:
    config = load_config("cartpole", ["device=cpu", "unroll_steps=3", f"max_grad_norm={max_grad_norm}"])
    learner = Learner(config, SHAPE, seed=0)
    seen: list[float] = []
    step = learner.optimizer.step

    def recording_step(*args: object, **kwargs: object) -> object:
        grads = [p.grad for p in learner.network.parameters() if p.grad is not None]
        seen.append(float(torch.nn.utils.get_total_norm(grads)))
        return step(*args, **kwargs)

    learner.optimizer.step = recording_step  # type: ignore[method-assign]
    rb, rng = replay(), np.random.default_rng(1)
    for _ in range(count):
        learner.train_step(rb.sample_batch(16, rng))
    return seen


def test_clipping_caps_the_norm_the_optimiser_sees() -> None:
    free = norms_seen_by_optimiser(0.0)
    cap = min(free) / 4  # below every unclipped norm, so every step must be clipped
    clipped = norms_seen_by_optimiser(cap)
    assert all(n > cap for n in free)
    assert all(n == pytest.approx(cap, rel=1e-4) for n in clipped)


def test_no_clipping_leaves_the_first_gradient_alone() -> None:
    # same seed, same batch: with a cap far above the norm the first step's gradient is untouched
    assert norms_seen_by_optimiser(1e9, 1) == pytest.approx(norms_seen_by_optimiser(0.0, 1), rel=1e-6)


def test_negative_cap_names_the_key() -> None:
    with pytest.raises(ConfigError, match="max_grad_norm"):
        load_config("cartpole", ["max_grad_norm=-1"])
