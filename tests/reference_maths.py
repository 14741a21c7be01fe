"""Readable numpy references the tests check the product's compiled or fused code against: the
n-step value targets (muzero_core/targets.py) and one dynamics step g (muzero_core/loss.py and
muzero_core/inference.py run it inline). Test oracles only; the product has one implementation
of each."""

from __future__ import annotations

import numpy as np
import torch

from muzero_core.game import GameRecord
from muzero_core.networks import MuZeroNetwork, scale_state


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


def dynamics_step(network: MuZeroNetwork, state: torch.Tensor,
                  action: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """g: (next state, min-max scaled; reward logits). The reward head reads the state before
    scaling, as in the reference implementation."""
    raw = network.dynamics_unscaled(state, action)
    return scale_state(raw), network.reward(raw)
