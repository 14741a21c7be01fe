"""Predictions where episodes end (`muzero diagnose`'s Endings): each stored game named by how it
ended, the targets at o_T and o_{T-1} as the episode's end defines them, the predictions those
of the network itself; and `muzero diagnose` writing them, and its data budget, for a trained run."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from cli_helpers import muzero

from muzero_cli.main import main
from muzero_core.config import load_config
from muzero_core.endings import ending_of, ending_predictions
from muzero_core.game import GameRecord
from muzero_core.networks import MuZeroNetwork, NetworkShape, scale_state
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.support import support_mean, support_to_scalar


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
    # after the last action, in the model's own state: v(g(h(o_{T-1}), a_{T-1}))
    with torch.no_grad():
        befores = torch.as_tensor(np.stack([games[0].observations[-2], games[2].observations[-2]]))
        last_actions = torch.as_tensor([int(games[0].actions[-1]), int(games[2].actions[-1])])
        after = scale_state(network.dynamics_unscaled(network.represent(befores), last_actions))
        after_by_hand = support_to_scalar(network.predict(after)[1], network.shape.value_support_size)
    assert crashed.value_after == pytest.approx(float(after_by_hand.mean()), rel=1e-5, abs=1e-4)
    # the reward of the last step read as the mean of its distribution in the original space
    with torch.no_grad():
        logits = network.reward(network.dynamics_unscaled(network.represent(befores), last_actions))
        mean_by_hand = support_mean(logits, network.shape.reward_support_size)
    assert crashed.reward_before_mean == pytest.approx(float(mean_by_hand.mean()), rel=1e-5, abs=1e-4)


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
    text = (run / "diagnostics" / "diagnostics.md").read_text()
    assert "## Endings" in text
    # the data budget, from the run's own files: decisions at metrics.csv's last env_steps, frames
    # = decisions x action_repeat, samples per update = the batch size
    with open(run / "metrics.csv") as f:
        decisions = int(list(csv.DictReader(f))[-1]["env_steps"])
    config = yaml.safe_load((run / "config.yaml").read_text())
    frames, batch = decisions * int(config["action_repeat"]), int(config["batch_size"])
    assert decisions > 0 and batch == 16
    assert f"| {run} | MuZero | {decisions:,} | {frames:,} | {batch} |" in text, \
        text[text.find("## Data budget"):]
    # a run without its metrics.csv says so rather than a number
    (run / "metrics.csv").unlink()
    assert main(["diagnose", str(run), "--samples", "10"]) == 0
    assert f"| {run} | MuZero | no env_steps in a metrics.csv | – | {batch} |" in \
        (run / "diagnostics" / "diagnostics.md").read_text()


def test_how_often_windows_start_one_decision_before_the_end() -> None:
    """Equal priorities: o_{T-1} starts windows as often as any position (1x, weighted 1x); a
    last position whose priority^alpha is 4x the others' is drawn 4 N / (total) times as often,
    and the importance weights leave (that)^(1 - beta) of it."""
    config = load_config("lunarlander")
    rng = np.random.default_rng(5)
    replay = ReplayBuffer.from_config(config, 8, 4)
    for g in (game(rng, 12, -100.0, True), game(rng, 9, 110.0, True), game(rng, 15, -98.0, True)):
        replay.add_game(g)
    ids = np.concatenate([replay.game_position_ids(gid) for gid in replay.games])
    replay.update_priorities(ids, np.ones(len(ids)))
    network = MuZeroNetwork(NetworkShape.from_config(config, 8, 4)).eval()
    rows = {r.ending: r for r in ending_predictions(network, replay.state_arrays(), config)}
    assert rows["crashed"].starts_before == pytest.approx(1.0)
    assert rows["crashed"].weight_before == pytest.approx(1.0)
    # the crashes' o_{T-1} (the last position of games 0 and 2) at 4x the others' priority^alpha
    last = np.array([replay.game_position_ids(gid)[-1] for gid in list(replay.games)[::2]])
    replay.update_priorities(last, np.full(2, 4.0 ** (1 / config.priority_alpha)))
    n = replay.num_positions
    rate = 4 * n / (n - 2 + 2 * 4)
    rows = {r.ending: r for r in ending_predictions(network, replay.state_arrays(), config)}
    assert rows["crashed"].starts_before == pytest.approx(rate, rel=1e-4)
    assert rows["crashed"].weight_before == pytest.approx(rate ** (1 - config.priority_beta), rel=1e-4)
    assert rows["landed"].starts_before == pytest.approx(n / (n - 2 + 2 * 4), rel=1e-4)
