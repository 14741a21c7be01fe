"""Categorical supports for reward and value: h(x) = sign(x)(sqrt(|x|+1)-1) + eps x, then a
two-hot distribution over the integer bins -n..n. `inference.py` has the compiled decoder."""

from __future__ import annotations

import torch

from muzero_core.value_scaling import EPS, transform

__all__ = ["EPS", "transform", "scalar_to_support", "support_to_scalar", "support_mean"]


def scalar_to_support(x: torch.Tensor, size: int) -> torch.Tensor:
    """Two-hot targets [..., 2 size + 1] whose expectation is h(x), clipped to the support."""
    # sqrt(|x|+1) - 1 written as |x| / (sqrt(|x|+1) + 1): the same number without float32's
    # cancellation for small |x|
    y = (torch.sign(x) * x.abs() / (torch.sqrt(x.abs() + 1) + 1) + EPS * x).clamp(-size, size)
    low = y.floor()
    upper = (y - low).unsqueeze(-1)
    index = (low + size).long().unsqueeze(-1)
    out = torch.zeros(*x.shape, 2 * size + 1, dtype=x.dtype, device=x.device)
    out.scatter_(-1, index, 1 - upper)
    # at the top bin upper is 0, so clamping the index adds nothing
    out.scatter_add_(-1, (index + 1).clamp(max=2 * size), upper)
    return out


def support_to_scalar(logits: torch.Tensor, size: int) -> torch.Tensor:
    """Expectation of softmax(logits) over the bins, mapped back through h^-1."""
    bins = torch.arange(-size, size + 1, dtype=logits.dtype, device=logits.device)
    y = (torch.softmax(logits, dim=-1) * bins).sum(-1)
    return torch.sign(y) * (_inverse_root(y.abs()) ** 2 - 1)


def support_mean(logits: torch.Tensor, size: int) -> torch.Tensor:
    """The mean of softmax(logits) in the original space, sum_i p_i h^-1(i): not
    `support_to_scalar`'s h^-1(sum_i p_i i), which pulls a spread belief towards 0 (h^-1 is
    convex for positive values: 80 % on 0 and 20 % on -100 reads -7 there, -20 here). A two-hot
    target reads back as the chord between its two bins instead of x: 1.24 for 1 (bins 0 and 1
    are 0 and ~3 apart), 100.12 for 100. Diagnostics only so far (`muzero diagnose`'s Endings)."""
    bins = torch.arange(-size, size + 1, dtype=logits.dtype, device=logits.device)
    decoded = torch.sign(bins) * (_inverse_root(bins.abs()) ** 2 - 1)
    return (torch.softmax(logits, dim=-1) * decoded).sum(-1)


def _inverse_root(y: torch.Tensor) -> torch.Tensor:
    """(sqrt(1 + 4 eps (y + 1 + eps)) - 1) / (2 eps), written without the subtraction: in float32
    that cancels to ~1e-4 relative error near y = 0 (rewards of CartPole), here it is ~1e-7."""
    c = y + 1 + EPS
    return 2 * c / (torch.sqrt(1 + 4 * EPS * c) + 1)
