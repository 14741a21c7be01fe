"""The research script muzero_research/scripts/value_by_place.py: a real replay window, written and
read back as a checkpoint's npz, and a real network: each position's value against the return that
followed it, grouped by height, touchdown place and outcome."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from replay_window import checkpoint_window  # noqa: E402

from muzero_core.game import GameRecord
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_research.scripts import value_by_place


def flight(xs: list[float], heights: list[float], contact_at: int, rewards: list[float],
           terminated: bool = True) -> GameRecord:
    """A game whose observation t is at (xs[t], heights[t]), legs down from row contact_at."""
    obs = np.zeros((len(rewards) + 1, 8), np.float32)
    obs[:, 0], obs[:, 1] = xs, heights
    obs[contact_at:, 6] = 1.0
    t = len(rewards)
    return GameRecord(observations=obs, actions=np.zeros(t, np.int64),
                      rewards=np.asarray(rewards, np.float32),
                      policies=np.full((t, 4), 0.25, np.float32),
                      root_values=np.zeros(t, np.float32), terminated=terminated)


def test_discounted_returns_run_backwards_from_the_end() -> None:
    returns = value_by_place.discounted_returns(np.array([1.0, 2.0, 100.0]), 0.5)
    assert returns.tolist() == pytest.approx([1 + 0.5 * 2 + 0.25 * 100, 2 + 0.5 * 100, 100])


def test_positions_are_grouped_by_height_touchdown_place_and_outcome(tmp_path: Path) -> None:
    games = [
        # landed over the pad: touched at row 3 (x 0.1)
        flight([0.5, 0.3, 0.2, 0.1, 0.1], [1.2, 0.7, 0.3, 0.0, 0.0], 3, [-1.0, -1.0, 2.0, 100.0]),
        # crashed off the pad: touched at row 2 (x -0.6)
        flight([-0.4, -0.5, -0.6, -0.6], [0.8, 0.1, 0.0, 0.0], 2, [-2.0, -3.0, -100.0]),
        # timed out: left out (its return is cut off)
        flight([0.0, 0.0, 0.0], [1.3, 1.3, 1.3], 3, [0.5, 0.5], terminated=False),
    ]
    torch.manual_seed(0)
    network = MuZeroNetwork(NetworkShape(8, 4, 6, (16,), 10, 25)).eval()
    arrays = checkpoint_window(games, 10, tmp_path)
    rows = value_by_place.position_rows(arrays, network, 0.9, 1.0, newest=1.0)
    assert len(rows) == 4 + 3
    landed = [r for r in rows if r["game"] == 0]
    assert [r["band"] for r in landed] == ["above 1.0", "0.5-1.0", "0.2-0.5", "after contact"]
    assert {(r["place"], r["outcome"]) for r in landed} == {("over the pad", "landed")}
    crashed = [r for r in rows if r["game"] == 1]
    assert [r["band"] for r in crashed] == ["0.5-1.0", "below 0.2", "after contact"]
    assert {(r["place"], r["outcome"]) for r in crashed} == {("off the pad", "crashed")}
    expected = value_by_place.discounted_returns(np.array([-1.0, -1.0, 2.0, 100.0]), 0.9)
    assert [r["return"] for r in landed] == pytest.approx(expected.tolist())
    values = value_by_place.predicted_values(network, games[0].observations[:4])
    assert [r["value"] for r in landed] == pytest.approx(values.tolist())

    summary = value_by_place.summarise(rows)
    assert summary["positions"] == 7 and summary["games"] == 2
    band = next(g for g in summary["gaps"] if g["band"] == "0.5-1.0")
    # one position of each game in that band: the gaps are the two positions' differences
    assert band["pad_return_gap"] == pytest.approx(landed[1]["return"] - crashed[0]["return"], abs=0.05)
    assert band["landed_value_gap"] == pytest.approx(landed[1]["value"] - crashed[0]["value"], abs=0.05)
    row = next(r for r in summary["rows"] if r["band"] == "after contact" and r["outcome"] == "crashed")
    assert row["positions"] == 1 and row["mean_error"] == pytest.approx(
        crashed[2]["value"] - crashed[2]["return"], abs=0.05)


def test_newest_reads_only_the_newest_games(tmp_path: Path) -> None:
    games = [flight([0.0] * 3, [1.2, 0.1, 0.0], 2, [1.0, 100.0]) for _ in range(4)]
    network = MuZeroNetwork(NetworkShape(8, 4, 6, (16,), 10, 25)).eval()
    rows = value_by_place.position_rows(checkpoint_window(games, 10, tmp_path), network, 0.9, 1.0, newest=0.5)
    assert sorted({r["game"] for r in rows}) == [2, 3]
