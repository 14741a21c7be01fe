"""What a run records about itself beside its config (seed, versions, machine), in config.yaml."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
import time
from pathlib import Path

from muzero_core.config import MuZeroConfig, read_yaml, save_config

PACKAGES = ("muzero-ssl", "torch", "numpy", "numba", "gymnasium")
RUN_INFO_KEY = "run_info"
SOURCE_ROOT = Path(__file__).resolve().parents[1]  # the checkout holding muzero_core and muzero_cli
CODE_FOLDERS = ("muzero_core", "muzero_cli", "services", "proto")


def code_commit(root: Path = SOURCE_ROOT) -> str:
    """The git commit of the code that runs, with "+uncommitted" when its source folders differ
    from it, so a result can be traced to its code; "unknown" outside a git checkout (an
    installed wheel, a container image)."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()

    if not (root / ".git").exists():  # an install inside some other repository is not its code
        return "unknown"
    try:
        commit = git("rev-parse", "HEAD")
        changed = git("status", "--porcelain", "--", *CODE_FOLDERS)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("+uncommitted" if changed else "")


def run_info(seed: int) -> dict[str, object]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {"seed": seed, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "commit": code_commit(), "python": platform.python_version(), "cpus": os.cpu_count(),
            "versions": versions}


def write_run_config(config: MuZeroConfig, run_dir: Path, resumed: bool) -> None:
    """RUN_DIR/config.yaml: the config and its run_info; a resumed run keeps the run_info of its
    first start (when it has one), so the folder says when and where the run began."""
    path = run_dir / "config.yaml"
    info = read_yaml(path).get(RUN_INFO_KEY) if resumed and path.is_file() else None
    save_config(config, path, {RUN_INFO_KEY: info or run_info(config.seed)})


def commit_of(info: object) -> str | None:
    """The commit in a config.yaml's run_info; None for runs made before runs recorded it."""
    commit = info.get("commit") if isinstance(info, dict) else None
    return str(commit) if commit else None


def recorded_commit(run_dir: Path) -> str | None:
    """The commit a run's config.yaml says made it (None as `commit_of`)."""
    path = run_dir / "config.yaml"
    return commit_of(read_yaml(path).get(RUN_INFO_KEY)) if path.is_file() else None
