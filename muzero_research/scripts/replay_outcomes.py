"""How the self-play games in a LunarLander run's replay window ended, checkpoint by checkpoint:
landed, crashed or timed out, over the whole window and over its newest tenth. It tells whether a
run that lands has stopped keeping crash games to learn their values from (a window of landings
only), and how the actors' games moved while the greedy evaluation rose or fell.

Each checkpoint's `step_N.npz` holds the replay window as it was at step N (the trainer keeps its
newest two; copy them as the run goes to see the whole run). A game ended by termination ends on
LunarLander's +100 (at rest) or -100 (crash, out of bounds); with `action_repeat` the stored final
reward is that plus the shaping of the decision's other frames, so a game is classed by the sign
of a final reward beyond +-50 (x 1/3 on the reference's variant). A game that did not terminate
hit the time limit.

    .venv/bin/python muzero_research/scripts/replay_outcomes.py RUN_DIR [--checkpoints DIR] [--newest 0.1]

Prints one JSON object per checkpoint, oldest first.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from muzero_core.checkpoint import list_checkpoints, step_of_checkpoint
from muzero_core.reference_lunarlander import reward_scale
from muzero_research.scripts.lunarlander_outcomes import (  # the greedy episodes' classes
    CRASHED,
    LANDED,
    OTHER,
    TIMED_OUT,
)

OUTCOMES = (LANDED, CRASHED, TIMED_OUT, OTHER)


def game_outcomes(arrays: dict[str, np.ndarray], scale: float = 1.0) -> list[tuple[str, float, int]]:
    """(outcome, return, decisions) of each stored game, oldest first, from a replay window's
    `state_arrays()` (the checkpoint's npz)."""
    head = int(arrays["ids"][0])
    rewards = arrays["reward"]
    games = []
    for _, first, length, terminated, _ in arrays["meta"]:
        start = int(first) - head
        played = rewards[start:start + int(length)]
        final = float(played[-1])
        if not terminated:
            outcome = TIMED_OUT
        elif final >= 50.0 * scale:
            outcome = LANDED
        elif final <= -50.0 * scale:
            outcome = CRASHED
        else:
            outcome = OTHER
        games.append((outcome, float(played.sum()), int(length)))
    return games


def summarise(games: list[tuple[str, float, int]]) -> dict[str, Any]:
    out: dict[str, Any] = {"games": len(games)}
    if not games:
        return out
    out["mean_return"] = round(float(np.mean([g[1] for g in games])), 1)
    for outcome in OUTCOMES:
        chosen = [g for g in games if g[0] == outcome]
        out[outcome] = round(len(chosen) / len(games), 3)
    return out


def window_report(arrays: dict[str, np.ndarray], scale: float, newest: float) -> dict[str, Any]:
    games = game_outcomes(arrays, scale)
    recent = games[len(games) - max(1, round(newest * len(games))):] if games else []
    return {"window": summarise(games), "newest": summarise(recent)}


def checkpoint_files(directory: Path) -> list[tuple[int, Path]]:
    return [(step_of_checkpoint(p), p) for p in list_checkpoints(directory, ".npz")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path, help="a run directory of `muzero train`")
    parser.add_argument("--checkpoints", type=Path,
                        help="a folder of step_N.npz (default RUN_DIR/checkpoints)")
    parser.add_argument("--newest", type=float, default=0.1,
                        help="the share of the window's games, newest first, also summarised apart")
    args = parser.parse_args()
    if not 0 < args.newest <= 1:
        parser.error(f"--newest must be in (0, 1], got {args.newest}")
    from muzero_cli.embedded_trainer import load_run_config

    scale = reward_scale(load_run_config(args.run_dir))
    directory = args.checkpoints or args.run_dir / "checkpoints"
    files = checkpoint_files(directory)
    if not files:
        raise SystemExit(f"{directory}: no step_N.npz")
    for step, path in files:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in ("ids", "meta", "reward")}
        print(json.dumps({"step": step, **window_report(arrays, scale, args.newest)}))


if __name__ == "__main__":
    main()
