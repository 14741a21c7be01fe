"""muzero_research/scripts/replay_outcomes.py: the games of a real replay window, written and read back as a
checkpoint's npz, classed by how they ended."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from replay_window import checkpoint_window  # noqa: E402

from muzero_core.game import GameRecord
from muzero_research.scripts import replay_outcomes


def game(rewards: list[float], terminated: bool) -> GameRecord:
    t = len(rewards)
    return GameRecord(observations=np.zeros((t + 1, 8), np.float32),
                      actions=np.zeros(t, np.int64), rewards=np.asarray(rewards, np.float32),
                      policies=np.full((t, 4), 0.25, np.float32),
                      root_values=np.zeros(t, np.float32), terminated=terminated)


def test_games_are_classed_by_their_final_reward_and_termination(tmp_path: Path) -> None:
    games = [
        game([1.0, -100.0], True),  # evicted: the window keeps the newest 5
        game([3.0, 2.0, 100.0 + 4.5], True),  # landed (the repeat's other frames: +4.5)
        game([5.0, -100.0 - 7.0], True),  # crashed
        game([1.0, 1.0, 1.0, 1.0], False),  # the time limit
        game([2.0, 3.0], True),  # terminated without +-100
        game([-2.0, 100.0 - 3.0], True),  # landed
    ]
    found = replay_outcomes.game_outcomes(checkpoint_window(games, 5, tmp_path))
    assert [g[0] for g in found] == ["landed", "crashed", "timed_out", "other", "landed"]
    assert [g[2] for g in found] == [3, 2, 4, 2, 2]
    assert found[1][1] == pytest.approx(5.0 - 107.0)
    report = replay_outcomes.window_report(checkpoint_window(games, 5, tmp_path), 1.0, newest=0.4)
    assert report["window"]["games"] == 5 and report["window"]["landed"] == pytest.approx(0.4)
    assert report["newest"] == {"games": 2, "mean_return": pytest.approx((5.0 + 95.0) / 2, abs=0.05),
                                "landed": 0.5, "crashed": 0.0, "timed_out": 0.0, "other": 0.5}


def test_the_reference_variants_third_is_its_scale(tmp_path: Path) -> None:
    third = 1 / 3
    games = [game([1.0, 100.0 * third], True), game([1.0, -100.0 * third], True)]
    arrays = checkpoint_window(games, 5, tmp_path)
    assert [g[0] for g in replay_outcomes.game_outcomes(arrays, third)] == ["landed", "crashed"]
    # on the original scale those +-33.3 are neither
    assert [g[0] for g in replay_outcomes.game_outcomes(arrays)] == ["other", "other"]


def test_checkpoints_are_read_in_step_order(tmp_path: Path) -> None:
    for step in (10000, 2000, 900):
        (tmp_path / f"step_{step}.npz").touch()
    (tmp_path / "step_5.pt").touch()
    assert [s for s, _ in replay_outcomes.checkpoint_files(tmp_path)] == [900, 2000, 10000]
