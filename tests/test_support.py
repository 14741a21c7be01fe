"""Reward and value supports: two-hot targets invert exactly, and the range is sized right."""

from __future__ import annotations

import numpy as np
import torch

from muzero_core.support import scalar_to_support, support_to_scalar, transform


def test_two_hot_round_trip() -> None:
    x = torch.tensor([0.0, 1.0, -3.5, 17.2, 150.0, 333.0, -80.0])
    target = scalar_to_support(x, 20)
    np.testing.assert_allclose(target.sum(-1).numpy(), 1.0, rtol=1e-6)
    # a distribution equal to the two-hot target decodes back to the scalar
    decoded = support_to_scalar(torch.log(target.clamp_min(1e-12)), 20)
    np.testing.assert_allclose(decoded.numpy(), x.numpy(), rtol=1e-3, atol=1e-3)


def test_cartpole_returns_fit_the_preset_support(cartpole_config) -> None:
    # the reference's 10-bin support clipped values near 117; 333 must survive a round trip
    assert transform(333.0) <= cartpole_config.value_support_size
    target = scalar_to_support(torch.tensor([333.0]), cartpole_config.value_support_size)
    decoded = support_to_scalar(torch.log(target.clamp_min(1e-12)),
                                cartpole_config.value_support_size)
    assert abs(float(decoded[0]) - 333.0) < 0.5
    clipped = support_to_scalar(torch.log(scalar_to_support(torch.tensor([333.0]), 10)
                                          .clamp_min(1e-12)), 10)
    assert float(clipped[0]) < 130  # the defect the preset avoids
