"""The endings probe (muzero_research/scripts/ending_probe.py): it finds a run of observations
that repeat the last one, and its reward-only network learns a reward the inputs determine (so
that where it fails on the endings, the inputs did not determine them)."""

from __future__ import annotations

import numpy as np
import pytest

from muzero_core.config import load_config
from muzero_core.networks import NetworkShape
from muzero_research.scripts.ending_probe import (
    decisions,
    neighbour_rewards,
    predicted_rewards,
    same_as_last,
    train_probe,
)


def test_the_observations_that_repeat_the_last_decisions() -> None:
    obs = np.random.default_rng(0).normal(size=(10, 8)).astype(np.float32)
    obs[5:8] = obs[8]  # three decisions before the last (row 8) at the same place
    assert same_as_last(obs, 0, 8) == 3
    obs[6, 0] += 1e-3  # one coordinate apart: no longer the same
    assert same_as_last(obs, 0, 8) == 2
    assert same_as_last(obs, 8, 8) == 0


def test_decisions_are_every_stored_step_and_each_games_last() -> None:
    arrays = {"ids": np.array([100, 0, 0, 0]),
              "meta": np.array([[0, 100, 3, 1, 0], [1, 104, 2, 0, 0]])}  # o_0..o_3, then o_0..o_2
    rows, game_of, last = decisions(arrays)
    assert rows.tolist() == [0, 1, 2, 4, 5] and game_of.tolist() == [0, 0, 0, 1, 1]
    assert last.tolist() == [2, 5]


def test_the_probe_learns_a_reward_its_inputs_determine() -> None:
    config = load_config("lunarlander", ["batch_size=64"])
    shape = NetworkShape.from_config(config, 8, 4)
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(2000, 8)).astype(np.float32)
    actions = rng.integers(0, 4, 2000)
    rewards = np.where(actions == 2, 40.0, 0.0).astype(np.float32)
    network = train_probe(shape, config, obs, actions, rewards, steps=400, seed=0)
    test = rng.normal(size=(200, 8)).astype(np.float32)
    assert predicted_rewards(network, test, np.full(200, 2)).mean() == pytest.approx(40.0, abs=4.0)
    assert abs(predicted_rewards(network, test, np.zeros(200, np.int64)).mean()) < 2.0


def test_the_nearest_stored_decisions_leave_the_query_out() -> None:
    obs = np.zeros((6, 2), np.float32)
    obs[:, 0] = [0.0, 0.1, 0.2, 5.0, 5.1, 9.0]
    rows = np.arange(6)
    near = neighbour_rewards(obs, rows, np.array([0, 4]), k=2)
    assert near[0].tolist() == [1, 2]  # not row 0 itself
    assert near[1].tolist() == [3, 5]  # 0.1 and 3.9 away; row 2 is 4.9 away
