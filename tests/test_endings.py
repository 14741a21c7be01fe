"""Predictions where episodes end (`muzero diagnose`'s Endings): each stored game named by how it
ended, the targets at o_T and o_{T-1} as the episode's end defines them, the predictions those
of the network itself; and `muzero diagnose` writing them for a trained run."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import torch
from cli_helpers import muzero

from muzero_core.config import load_config
from muzero_core.endings import ending_of, ending_predictions
from muzero_core.game import GameRecord
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.support import support_to_scalar


def game(rng: np.random.Generator, length: int, last_reward: float, terminated: bool,
         bootstrap: float = 0.0) -> GameRecord:
    rewards = rng.normal(size=length).astype(np.float32)
    rewards[-1] = last_reward
    return GameRecord(observations=rng.normal(size=(length + 1, 8)).astype(np.float32),
                      actions=rng.integers(0, 4, length), rewards=rewards,
                      policies=np.full((length, 4), 0.25, np.float32),
                      root_values=np.zeros(length, np.float32), terminated=terminated,
                      bootstrap_value=bootstrap, training_step=0)


def test_endings_are_named_by_how_the_episode_stopped() -> None:
    lunar, cartpole = load_config("lunarlander"), load_config("cartpole")
    assert ending_of(lunar, True, 97.0) == "landed"
    assert ending_of(lunar, True, -103.0) == "crashed"
    assert ending_of(lunar, True, -3.0) == "terminated"
    assert ending_of(lunar, False, -103.0) == "timed out"
    assert ending_of(cartpole, True, 1.0) == "fell"
    assert ending_of(cartpole, False, 1.0) == "timed out"


def test_targets_and_predictions_at_the_end_of_each_stored_game() -> None:
    config = load_config("lunarlander")
    rng = np.random.default_rng(3)
    replay = ReplayBuffer.from_config(config, 8, 4)
    games = [game(rng, 12, -100.0, True), game(rng, 9, 110.0, True), game(rng, 15, -98.0, True),
             game(rng, 7, -1.5, False, bootstrap=20.0)]
    for g in games:
        replay.add_game(g)
    torch.manual_seed(0)
    network = MuZeroNetwork(NetworkShape.from_config(config, 8, 4)).eval()
    rows = {r.ending: r for r in ending_predictions(network, replay.state_arrays(), config)}
    assert {name: r.games for name, r in rows.items()} == {"crashed": 2, "landed": 1, "timed out": 1}
    crashed, timed_out = rows["crashed"], rows["timed out"]
    assert crashed.value_target_at_end == 0.0
    assert crashed.reward_target_before == pytest.approx(-99.0)
    assert crashed.value_target_before == pytest.approx(-99.0)
    assert timed_out.value_target_at_end == pytest.approx(20.0)
    assert timed_out.value_target_before == pytest.approx(-1.5 + config.discount * 20.0)
    # the predictions are the network's own: v(h(o_T)) of the two crashes, by hand
    with torch.no_grad():
        ends = torch.as_tensor(np.stack([games[0].observations[-1], games[2].observations[-1]]))
        by_hand = support_to_scalar(network.predict(network.represent(ends))[1],
                                    network.shape.value_support_size)
    assert crashed.value_at_end == pytest.approx(float(by_hand.mean()), rel=1e-5, abs=1e-4)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_diagnose_writes_the_endings_of_a_trained_run(tmp_path: Path) -> None:
    run = tmp_path / "run"
    done = muzero("train", "cartpole", "--steps", "20", "--out", str(run), "--quiet",
                  "--set", "num_simulations=8", "--set", "batch_size=16", "--set", "num_envs=4",
                  "--set", "min_replay_positions=64", "--set", "eval_interval=10",
                  "--set", "eval_episodes=1", "--set", "checkpoint_interval=10",
                  "--set", "unroll_steps=3", "--set", "td_steps=5", "--set", "max_episode_steps=60")
    assert done.returncode == 0, done.stderr
    diagnosed = muzero("diagnose", str(run), "--samples", "50")
    assert diagnosed.returncode == 0, diagnosed.stderr
    with open(run / "diagnostics" / "endings.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows and {r["ending"] for r in rows} <= {"fell", "timed out"}
    fell = [r for r in rows if r["ending"] == "fell"]
    assert fell and float(fell[0]["reward_target_before"]) == 1.0
    assert float(fell[0]["value_target_at_end"]) == 0.0
    assert "## Endings" in (run / "diagnostics" / "diagnostics.md").read_text()
