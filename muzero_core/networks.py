"""The four learned functions of MuZero plus the paper's reconstruction function, as MLPs:
h (representation), g (dynamics), f (prediction), h^-1 (reconstruction).

States are min-max scaled to [0, 1] after h and after g, as in the reference (g's reward head reads
the state before that scaling, as there too). This module is the
training (autograd) path; `inference.py` runs the same weights in compiled code for the search."""

from __future__ import annotations

import torch
from torch import nn

from muzero_core.network_shape import NetworkShape

__all__ = ["MuZeroNetwork", "NetworkShape", "mlp", "scale_state"]


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with ELU between them and a linear output."""
    layers: list[nn.Module] = []
    for i in range(len(sizes) - 1):
        layers.append(nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(nn.ELU())
    return nn.Sequential(*layers)


def scale_state(state: torch.Tensor) -> torch.Tensor:
    low = state.min(dim=-1, keepdim=True).values
    high = state.max(dim=-1, keepdim=True).values
    return (state - low) / (high - low).clamp_min(1e-5)


class MuZeroNetwork(nn.Module):
    def __init__(self, shape: NetworkShape) -> None:
        super().__init__()
        self.shape = shape
        sizes = shape.layer_sizes()  # shape.parameter_layout() names what these hold
        self.representation = mlp(sizes["representation"])
        self.dynamics = mlp(sizes["dynamics"])
        self.reward = mlp(sizes["reward"])
        self.value = mlp(sizes["value"])
        self.policy = mlp(sizes["policy"])
        self.reconstruction = mlp(sizes["reconstruction"])

    def represent(self, observation: torch.Tensor) -> torch.Tensor:
        return scale_state(self.representation(observation))

    def dynamics_unscaled(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """g's next state before min-max scaling: what the reward head reads."""
        one_hot = torch.nn.functional.one_hot(action.long(), self.shape.action_count).to(state.dtype)
        return self.dynamics(torch.cat([state, one_hot], dim=-1))

    def predict(self, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """f: (policy logits, value logits)."""
        return self.policy(state), self.value(state)
