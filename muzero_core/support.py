"""Categorical supports for reward and value: h(x) = sign(x)(sqrt(|x|+1)-1) + eps x, and a
distribution over the integer bins -n..n of the transformed space, bin i standing for the value
h^-1(i). Two ways to read and write such a head (config `support_space`):

- "transformed" (MuZero's): a target x is two-hot around h(x), linear in the transformed space;
  the head's scalar is h^-1 of its mean bin. A spread belief reads towards 0 (h^-1 is convex for
  positive values): 80 % on 0 and 20 % on -100 reads -7.
- "value": a target x is two-hot between the values h^-1(i) <= x < h^-1(i+1) of its two bins,
  linear in the original space; the head's scalar is the mean of its distribution over those
  values. Point targets read back exactly and the belief above reads -20, its mean.

`inference.py` has the compiled decoder."""

from __future__ import annotations

import torch

from muzero_core.config import SUPPORT_SPACES
from muzero_core.value_scaling import EPS, bin_values_array, transform

__all__ = ["EPS", "SUPPORT_SPACES", "transform", "bin_values", "scalar_to_support",
           "support_to_scalar", "support_mean"]


def _transformed(x: torch.Tensor, size: int) -> torch.Tensor:
    # sqrt(|x|+1) - 1 written as |x| / (sqrt(|x|+1) + 1): the same number without float32's
    # cancellation for small |x|
    return (torch.sign(x) * x.abs() / (torch.sqrt(x.abs() + 1) + 1) + EPS * x).clamp(-size, size)


def bin_values(size: int, dtype: torch.dtype = torch.float32,
               device: torch.device | str | None = None) -> torch.Tensor:
    """h^-1(i) for the bins i = -size..size: the value each bin stands for (value_scaling's)."""
    return torch.tensor(bin_values_array(size), dtype=dtype, device=device)  # a copy: the array is cached


def scalar_to_support(x: torch.Tensor, size: int, space: str = "transformed") -> torch.Tensor:
    """Two-hot targets [..., 2 size + 1] of x, clipped to the support: their mean bin is h(x)
    ("transformed"), or their mean over the bins' values is x ("value")."""
    y = _transformed(x, size)
    low = y.floor().clamp(max=size - 1)  # the top value's weight goes on the top bin as 1 - 0
    if space == "transformed":
        upper = y - low
    else:
        # h is increasing, so the bins around h(x) are also the values around x; the weight is
        # x's place between their values, clamped against float's rounding at a bin's edge
        values = bin_values(size, x.dtype, x.device)
        index = (low + size).long()
        below, above = values[index], values[index + 1]
        upper = ((x.clamp(values[0], values[-1]) - below) / (above - below)).clamp(0, 1)
    index = (low + size).long().unsqueeze(-1)
    upper = upper.unsqueeze(-1)
    out = torch.zeros(*x.shape, 2 * size + 1, dtype=x.dtype, device=x.device)
    out.scatter_(-1, index, 1 - upper)
    out.scatter_add_(-1, index + 1, upper)
    return out


def support_to_scalar(logits: torch.Tensor, size: int, space: str = "transformed") -> torch.Tensor:
    """The head's scalar: h^-1 of the mean bin ("transformed"), or `support_mean` ("value")."""
    if space == "value":
        return support_mean(logits, size)
    bins = torch.arange(-size, size + 1, dtype=logits.dtype, device=logits.device)
    y = (torch.softmax(logits, dim=-1) * bins).sum(-1)
    return torch.sign(y) * (_inverse_root(y.abs()) ** 2 - 1)


def support_mean(logits: torch.Tensor, size: int) -> torch.Tensor:
    """The mean of softmax(logits) in the original space, sum_i p_i h^-1(i). On a head trained
    with "transformed" targets (diagnostics: `muzero diagnose`'s Endings) a point target reads
    back as the chord between its two bins: 1.24 for 1 (bins 0 and 1 are 0 and ~3 apart)."""
    values = bin_values(size, logits.dtype, logits.device)
    return (torch.softmax(logits, dim=-1) * values).sum(-1)


def _inverse_root(y: torch.Tensor) -> torch.Tensor:
    """(sqrt(1 + 4 eps (y + 1 + eps)) - 1) / (2 eps), written without the subtraction: in float32
    that cancels to ~1e-4 relative error near y = 0 (rewards of CartPole), here it is ~1e-7."""
    c = y + 1 + EPS
    return 2 * c / (torch.sqrt(1 + 4 * EPS * c) + 1)
