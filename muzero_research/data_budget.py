"""The data a run learnt from (issue 33: every table with its data budget): decisions (the agent's
environment steps), frames (decisions x action_repeat) and samples per update (the batch size).
One computation for `muzero report`'s "Data budget" and `muzero diagnose`'s."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from muzero_core.config import read_yaml
from muzero_research.experiments import run_files


class Budget(NamedTuple):
    decisions: int | None  # None: no recorded env steps and no metrics.csv
    frames: int | None
    samples_per_update: int | None  # None: no config.yaml


def run_budget(run_dir: Path | str | None, env_steps: int | None = None) -> Budget:
    """The budget of one run: its recorded env steps (a variant.yaml's entry) or its metrics.csv's
    last row (archived or not); the action repeat and batch size from its config.yaml."""
    decisions = env_steps
    folder = Path(str(run_dir)) if run_dir else None
    if decisions is None and folder is not None:
        last = run_files.last_field(folder / "metrics.csv", "env_steps")  # archived or not
        decisions = int(last) if last else None
    repeat = batch = None
    if folder is not None and (folder / "config.yaml").is_file():
        values = read_yaml(folder / "config.yaml")
        repeat, batch = int(values.get("action_repeat", 1)), int(values.get("batch_size", 0)) or None
    frames = int(decisions) * repeat if decisions is not None and repeat is not None else None
    return Budget(int(decisions) if decisions is not None else None, frames, batch)
