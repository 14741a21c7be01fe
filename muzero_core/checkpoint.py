"""Checkpoints as files: `step_<N>.pt` (tensors and numbers only, read with weights_only=True)
beside an optional `step_<N>.npz` of arrays (the replay buffer), written atomically."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import numpy as np

_NAME = re.compile(r"step_(\d+)\.pt$")


def save_checkpoint(directory: Path, step: int, state: dict[str, Any],
                    arrays: dict[str, np.ndarray] | None = None, keep: int = 2) -> Path:
    import torch  # here, so that listing checkpoints (grids, probes) does not load torch

    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"step_{step}.pt"
    if arrays is not None:
        tmp_arrays = directory / f".step_{step}.npz.tmp"
        with open(tmp_arrays, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp_arrays, directory / f"step_{step}.npz")
    tmp = directory / f".step_{step}.pt.tmp"
    torch.save(state, tmp)
    os.replace(tmp, path)  # the .pt appears last: a checkpoint is complete once it exists
    for old in list_checkpoints(directory)[:-keep]:
        old.unlink(missing_ok=True)
        old.with_suffix(".npz").unlink(missing_ok=True)
    return path


def list_checkpoints(directory: Path) -> list[Path]:
    found = [(int(m.group(1)), p) for p in directory.glob("step_*.pt") if (m := _NAME.search(p.name))]
    return [p for _, p in sorted(found)]


def load_latest(directory: Path) -> tuple[dict[str, Any], dict[str, np.ndarray] | None] | None:
    paths = list_checkpoints(directory) if directory.is_dir() else []
    if not paths:
        return None
    import torch

    path = paths[-1]
    state = torch.load(path, weights_only=True, map_location="cpu")  # a GPU run resumes anywhere
    npz = path.with_suffix(".npz")
    arrays = None
    if npz.exists():
        with np.load(npz, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    return state, arrays
