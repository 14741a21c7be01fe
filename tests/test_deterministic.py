"""`muzero train --deterministic`: the same seed gives the same eval.csv and metrics.csv (the
wall-clock and rate columns aside), and a run stopped and resumed gives the same files as the
run that went through, on CartPole and on LunarLander (action repeat, target network, l^g and
l^c, reanalysis and the rate limiter all in play)."""

from __future__ import annotations

from pathlib import Path

import pytest
from cli_helpers import muzero, rows

TINY = ["--set", "num_simulations=8", "--set", "batch_size=16", "--set", "num_envs=4",
        "--set", "min_replay_positions=64", "--set", "eval_interval=50", "--set", "eval_episodes=2",
        "--set", "checkpoint_interval=50", "--set", "unroll_steps=3", "--set", "td_steps=5"]
# each row's own timing, which no rerun can repeat
TIMING_COLUMNS = {"wall_s", "steps_per_s"}
CASES = {
    "cartpole": ["cartpole", *TINY, "--set", "max_episode_steps=60"],
    "lunarlander": ["lunarlander", *TINY, "--set", "max_episode_steps=200",
                    "--set", "reconstruction_weight=1", "--set", "consistency_weight=1"],
}


def outcome(run: Path) -> tuple[list[dict[str, str]], list[dict[str, str]]]:
    metrics = [{k: v for k, v in row.items() if k not in TIMING_COLUMNS}
               for row in rows(run / "metrics.csv")]
    return rows(run / "eval.csv"), metrics


def train(*args: str) -> None:
    done = muzero("train", *args, "--quiet")
    assert done.returncode == 0, done.stderr


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
@pytest.mark.parametrize("case", ["cartpole", "lunarlander"])
def test_the_same_seed_repeats_exactly_resumed_or_not(tmp_path: Path, case: str) -> None:
    preset, *settings = CASES[case]
    first, second, stopped = tmp_path / "first", tmp_path / "second", tmp_path / "stopped"
    for run in (first, second):
        train(preset, "--steps", "300", "--seed", "5", "--deterministic", "--out", str(run), *settings)
    evals, metrics = outcome(first)
    assert [int(r["training_step"]) for r in evals] == list(range(0, 301, 50))
    assert len(metrics) == 30 and int(metrics[-1]["env_steps"]) > 0
    assert int(metrics[-1]["reanalysed_games"]) > 0  # reanalysis is part of what repeats
    assert outcome(second) == (evals, metrics)

    train(preset, "--steps", "150", "--seed", "5", "--deterministic", "--out", str(stopped), *settings)
    train("--resume", str(stopped), "--steps", "300")
    assert outcome(stopped) == (evals, metrics)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_without_deterministic_a_rerun_is_not_held_to_it(tmp_path: Path) -> None:
    """The default schedule (actor beside the learner) is timing-dependent; the flag is what
    makes runs repeat, and the config records which a run used."""
    preset, *settings = CASES["cartpole"]
    train(preset, "--steps", "20", "--seed", "5", "--deterministic", "--out", str(tmp_path / "d"),
          *settings)
    train(preset, "--steps", "20", "--seed", "5", "--out", str(tmp_path / "t"), *settings)
    assert "deterministic: true" in (tmp_path / "d" / "config.yaml").read_text()
    assert "deterministic: false" in (tmp_path / "t" / "config.yaml").read_text()
