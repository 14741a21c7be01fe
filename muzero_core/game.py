"""A finished game as arrays (its n-step value targets: muzero_core/targets.py).

Indexing: o_0..o_T are the T+1 observations, a_t the action taken at o_t, u_t = rewards[t] the
reward it earned, pi_t and nu_t the search's policy and value at o_t. A game that ended by a time
limit (truncated) bootstraps from `bootstrap_value`, the network's value of o_T; a terminated game
bootstraps from 0."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class GameRecord:
    observations: np.ndarray  # [T + 1, O] float32
    actions: np.ndarray  # [T] int64
    rewards: np.ndarray  # [T] float32
    policies: np.ndarray  # [T, A] float32
    root_values: np.ndarray  # [T] float32
    terminated: bool
    bootstrap_value: float = 0.0
    training_step: int = 0  # learner step of the weights that played (or last reanalysed) it
    priorities: np.ndarray | None = field(default=None)  # [T] float32, |nu_t - z_t| by default

    @property
    def length(self) -> int:
        return len(self.actions)

    def validate(self, observation_dim: int, action_count: int) -> None:
        """Raise ValueError naming the first field whose shape, dtype or values are wrong."""
        t = self.length
        expected = {
            "observations": (t + 1, observation_dim), "actions": (t,), "rewards": (t,),
            "policies": (t, action_count), "root_values": (t,),
        }
        if t < 1:
            raise ValueError("game has no steps")
        for name, shape in expected.items():
            value = getattr(self, name)
            if not isinstance(value, np.ndarray) or value.shape != shape:
                got = getattr(value, "shape", type(value).__name__)
                raise ValueError(f"game field '{name}': expected shape {shape}, got {got}")
            if name != "actions" and not np.isfinite(value).all():
                raise ValueError(f"game field '{name}': contains NaN or infinity")
        if self.actions.min() < 0 or self.actions.max() >= action_count:
            raise ValueError(f"game field 'actions': values must be in [0, {action_count})")
        if not np.isfinite(self.bootstrap_value):
            raise ValueError("game field 'bootstrap_value': not finite")
        if self.priorities is not None and (self.priorities.shape != (t,)
                                            or not np.isfinite(self.priorities).all()):
            raise ValueError("game field 'priorities': expected finite values of shape (T,)")

