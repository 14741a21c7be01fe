"""A replay window as a checkpoint stores it: real `ReplayBuffer.state_arrays()`, written to a
step_N.npz and read back, for the bench scripts that read checkpoints' windows."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from muzero_core.game import GameRecord
from muzero_core.replay_buffer import ReplayBuffer


def checkpoint_window(games: list[GameRecord], max_games: int, tmp_path: Path) -> dict[str, np.ndarray]:
    """The newest `max_games` of `games` (LunarLander's 8 observations, 4 actions) as the
    checkpoint's npz holds them."""
    buffer = ReplayBuffer(8, 4, max_games, unroll_steps=5, td_steps=10, discount=0.99,
                          alpha=0.5, beta=1.0)
    for g in games:
        buffer.add_game(g)
    path = tmp_path / "step_7000.npz"
    np.savez(path, **buffer.state_arrays())  # as the checkpoint writes it
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}
