"""Reward and value supports: two-hot targets invert exactly, and the range is sized right."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from muzero_core.support import (
    bin_values,
    scalar_to_support,
    support_mean,
    support_to_scalar,
    transform,
)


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


def test_the_mean_in_the_original_space_is_not_pulled_towards_zero() -> None:
    """A belief of 80 % on 0 and 20 % on -100: h^-1 of the mean bin reads -7, the mean of the
    decoded bins -20 (0.2 x the -100.12 that -100's two bins read back as)."""
    targets = scalar_to_support(torch.tensor([0.0, -100.0]), 10)
    logits = torch.log((0.8 * targets[0] + 0.2 * targets[1]).clamp_min(1e-12))
    assert support_to_scalar(logits, 10).item() == pytest.approx(-6.97, abs=0.01)
    assert support_mean(logits, 10).item() == pytest.approx(-20.02, abs=0.01)
    # a point target: the chord between its two bins (h^-1(1) ~ 3 apart near 0)
    point = torch.log(scalar_to_support(torch.tensor([1.0, 100.0]), 10).clamp_min(1e-12))
    assert support_mean(point, 10).tolist() == pytest.approx([1.2407, 100.1199], abs=1e-3)
    assert support_to_scalar(point, 10).tolist() == pytest.approx([1.0, 100.0], abs=1e-3)


def test_value_space_targets_read_back_exactly_and_spread_beliefs_as_their_mean() -> None:
    """support_space "value": two-hot between the bins' values, so a point target reads back as
    itself (not the chord above) and a mixture as its mean, on both sides of 0 and at the clip."""
    size = 10
    x = torch.tensor([0.0, 1.0, -1.0, 0.3, -3.5, 17.2, 100.0, -100.0, 119.0, 1e4, -1e4])
    target = scalar_to_support(x, size, "value")
    np.testing.assert_allclose(target.sum(-1).numpy(), 1.0, rtol=1e-6)
    assert (target >= 0).all() and ((target > 0).sum(-1) <= 2).all()
    decoded = support_to_scalar(torch.log(target.clamp_min(1e-12)), size, "value")
    top = float(bin_values(size)[-1])
    expected = x.clamp(-top, top)
    np.testing.assert_allclose(decoded.numpy(), expected.numpy(), rtol=1e-4, atol=1e-4)
    # the two bins are the ones around h(x): the same as the transformed space's
    same_bins = (scalar_to_support(x, size) > 0) | (target == 0)
    assert same_bins.all()
    mixture = torch.log((0.8 * target[0] + 0.2 * target[7]).clamp_min(1e-12))
    assert support_to_scalar(mixture, size, "value").item() == pytest.approx(-20.0, abs=1e-3)
    assert support_to_scalar(mixture, size).item() != pytest.approx(-20.0, abs=1.0)


def test_bin_values_invert_the_transform() -> None:
    values = bin_values(25)
    np.testing.assert_allclose([transform(float(v)) for v in values], np.arange(-25, 26), atol=1e-4)
