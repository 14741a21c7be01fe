"""What a run records about itself beside its config: seed, versions, machine."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import time

PACKAGES = ("muzero-ssl", "torch", "numpy", "numba", "gymnasium")


def run_info(seed: int) -> dict[str, object]:
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return {"seed": seed, "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "python": platform.python_version(), "cpus": os.cpu_count(), "versions": versions}
