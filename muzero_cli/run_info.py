"""What a run records about itself beside its config (seed, versions, machine), in config.yaml."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import time
from pathlib import Path

from muzero_core.config import MuZeroConfig, read_yaml, save_config

PACKAGES = ("muzero-ssl", "torch", "numpy", "numba", "gymnasium")
RUN_INFO_KEY = "run_info"


def run_info(seed: int) -> dict[str, object]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {"seed": seed, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "python": platform.python_version(), "cpus": os.cpu_count(), "versions": versions}


def write_run_config(config: MuZeroConfig, run_dir: Path, resumed: bool) -> None:
    """RUN_DIR/config.yaml: the config and its run_info; a resumed run keeps the run_info of its
    first start (when it has one), so the folder says when and where the run began."""
    path = run_dir / "config.yaml"
    info = read_yaml(path).get(RUN_INFO_KEY) if resumed and path.is_file() else None
    save_config(config, path, {RUN_INFO_KEY: info or run_info(config.seed)})
