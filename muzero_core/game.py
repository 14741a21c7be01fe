"""A finished game as arrays, and the n-step value targets computed from it.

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


def n_step_targets(rewards: np.ndarray, root_values: np.ndarray, bootstrap_value: float,
                   td_steps: int, discount: float) -> np.ndarray:
    """z_t for t = 0..T: sum_{i<n} discount^i u_{t+i} + discount^n nu_{t+n}, where rewards past
    the end are 0 and nu_T is the bootstrap value (0 for a terminated game). z_T = nu_T."""
    t_len = len(rewards)
    values = np.zeros(t_len + 1 + td_steps, dtype=np.float64)
    values[:t_len] = root_values
    values[t_len] = bootstrap_value
    padded = np.zeros(t_len + 1 + td_steps, dtype=np.float64)
    padded[:t_len] = rewards
    positions = np.arange(t_len + 1)
    # the horizon of each position is cut at the end of the game, where it bootstraps
    horizon = np.minimum(td_steps, t_len - positions)
    z = np.zeros(t_len + 1, dtype=np.float64)
    for i in range(td_steps):
        z += np.where(i < horizon, discount ** i * padded[positions + i], 0.0)
    z += discount ** horizon * values[positions + horizon]
    return z.astype(np.float32)


def initial_priorities(game: GameRecord, td_steps: int, discount: float) -> np.ndarray:
    """|nu_t - z_t|: how far the search's value was from the n-step target when the game was played."""
    z = n_step_targets(game.rewards, game.root_values, game.bootstrap_value, td_steps, discount)
    return np.abs(game.root_values - z[:game.length]).astype(np.float32)
