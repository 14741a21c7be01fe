"""The network's sizes and parameter layout, without torch: what a process that only searches
(an actor, the evaluator, reanalysis) needs to check and run weights it receives. `networks.py`
builds its torch modules from the same sizes, so the two cannot drift apart."""

from __future__ import annotations

from dataclasses import dataclass

from muzero_core.config import MuZeroConfig

# the sub-networks the search runs (inference.py), in its order; "reconstruction" (h^-1, l^g's
# decoder) is trained but never searched with
SEARCHED = ("representation", "dynamics", "reward", "value", "policy")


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

    def layer_sizes(self) -> dict[str, list[int]]:
        """Each sub-network's layer widths, input first: an MLP (linear layers, ELU between)."""
        hidden = list(self.hidden)
        s, a = self.state_dim, self.action_count
        return {"representation": [self.observation_dim, *hidden, s],
                "dynamics": [s + a, *hidden, s],
                "reward": [s, *hidden, 2 * self.reward_support_size + 1],
                "value": [s, *hidden, 2 * self.value_support_size + 1],
                "policy": [s, *hidden, a],
                "reconstruction": [s, *hidden, self.observation_dim]}

    def parameter_layout(self) -> dict[str, tuple[int, ...]]:
        """The state dict's names and shapes (float32), as torch names them: a linear layer
        sits at every second index of its sub-network's Sequential (ELU between)."""
        layout: dict[str, tuple[int, ...]] = {}
        for name, sizes in self.layer_sizes().items():
            for i in range(len(sizes) - 1):
                layout[f"{name}.{2 * i}.weight"] = (sizes[i + 1], sizes[i])
                layout[f"{name}.{2 * i}.bias"] = (sizes[i + 1],)
        return layout
