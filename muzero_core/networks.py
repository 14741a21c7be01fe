"""The four learned functions of MuZero plus the paper's reconstruction function, as MLPs:
h (representation), g (dynamics), f (prediction), h^-1 (reconstruction).

States are min-max scaled to [0, 1] after h and after g, as in the reference (g's reward head reads
the state before that scaling, as there too). This module is the
training (autograd) path; `inference.py` runs the same weights in compiled code for the search."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from muzero_core.config import MuZeroConfig


@dataclass(frozen=True)
class NetworkShape:
    observation_dim: int
    action_count: int
    state_dim: int
    hidden: tuple[int, ...]
    reward_support_size: int
    value_support_size: int
    support_space: str = "transformed"  # how both heads are written and read (support.py)

    @classmethod
    def from_config(cls, config: MuZeroConfig, observation_dim: int, action_count: int) -> NetworkShape:
        return cls(observation_dim, action_count, config.state_dim, tuple(config.hidden),
                   config.reward_support_size, config.value_support_size, config.support_space)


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
        hidden = list(shape.hidden)
        s, a = shape.state_dim, shape.action_count
        self.representation = mlp([shape.observation_dim, *hidden, s])
        self.dynamics = mlp([s + a, *hidden, s])
        self.reward = mlp([s, *hidden, 2 * shape.reward_support_size + 1])
        self.value = mlp([s, *hidden, 2 * shape.value_support_size + 1])
        self.policy = mlp([s, *hidden, a])
        self.reconstruction = mlp([s, *hidden, shape.observation_dim])

    def represent(self, observation: torch.Tensor) -> torch.Tensor:
        return scale_state(self.representation(observation))

    def dynamics_unscaled(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """g's next state before min-max scaling: what the reward head reads."""
        one_hot = torch.nn.functional.one_hot(action.long(), self.shape.action_count).to(state.dtype)
        return self.dynamics(torch.cat([state, one_hot], dim=-1))

    def predict(self, state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """f: (policy logits, value logits)."""
        return self.policy(state), self.value(state)

    def layers(self) -> dict[str, list[nn.Linear]]:
        """The linear layers of each sub-network, in order, for the compiled inference path."""
        names = ("representation", "dynamics", "reward", "value", "policy")
        return {n: [m for m in getattr(self, n) if isinstance(m, nn.Linear)] for n in names}
