"""One grid run as a `muzero train` process: its command, its environment, and how far it got on
disk. The same for a run the local grid starts and for one a Swarm job starts in a container."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from muzero_core.checkpoint import list_checkpoints, step_of_checkpoint
from muzero_core.config import MuZeroConfig, save_config
from muzero_research.experiments import run_files

FRESH, RESUME = "fresh", "resume"


def train_arguments(config_file: Path, run_dir: Path, training_steps: int, how: str) -> list[str]:
    """`muzero train` for a run: from its config file, or resumed from its newest checkpoint."""
    base = [sys.executable, "-m", "muzero_cli.main", "train"]
    if how == RESUME:
        return [*base, "--resume", str(run_dir), "--steps", str(training_steps), "--quiet"]
    return [*base, str(config_file), "--out", str(run_dir), "--quiet"]


def child_env() -> dict[str, str]:
    """One thread per library: a run is two threads' work (learner and actor), `--jobs` of them
    share the machine."""
    env = dict(os.environ)
    for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS"):
        env.setdefault(name, "1")
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


def steps_done(run_dir: Path) -> int:
    value = run_files.last_field(run_dir / "metrics.csv", "step")
    try:
        return int(value) if value else 0
    except ValueError:
        return 0


def checkpoint_step(run_dir: Path) -> int | None:
    paths = list_checkpoints(run_dir / "checkpoints") if (run_dir / "checkpoints").is_dir() else []
    return step_of_checkpoint(paths[-1]) if paths else None


def prepare_fresh(run_dir: Path, config: MuZeroConfig) -> None:
    """An empty run folder and, beside it, the config it starts from (RUN_DIR.yaml)."""
    if run_dir.exists():  # a run that never reached its first checkpoint
        shutil.rmtree(run_dir)
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    save_config(config, run_dir.with_suffix(".yaml"))
    run_dir.mkdir()
