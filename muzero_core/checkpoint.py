"""Checkpoints as files: `step_<N>.pt` (tensors and numbers only, read with weights_only=True)
beside an optional `step_<N>.npz` of arrays (the replay buffer), written atomically and durably
(fsync of the file before the rename, of the directory after). Loading falls back to the newest
checkpoint that reads: a crash or a full disk can leave the newest one truncated."""

from __future__ import annotations

import io
import logging
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

log = logging.getLogger("muzero.checkpoint")

_NAME = re.compile(r"step_(\d+)\.(pt|npz)$")


class CheckpointError(RuntimeError):
    """Checkpoints exist but none of them can be read."""


def _fsync_directory(directory: Path) -> None:
    """Makes a rename in `directory` durable (POSIX: the new entry lives in the directory)."""
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write_atomically(path: Path, serialise: Callable[[IO[bytes]], None]) -> None:
    """`path` appears whole or not at all; a failed write (ENOSPC...) raises OSError and leaves
    no temporary. Serialised in memory first: torch.save into a file that fills up raises a
    RuntimeError of its own, not the OSError saying why."""
    buffer = io.BytesIO()
    serialise(buffer)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(buffer.getbuffer())
            f.flush()
            os.fsync(f.fileno())  # the data is on disk before the name points at it
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_directory(path.parent)


def save_checkpoint(directory: Path, step: int, state: dict[str, Any],
                    arrays: dict[str, np.ndarray] | None = None, keep: int = 2) -> Path:
    import torch  # here, so that listing checkpoints (grids, probes) does not load torch

    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"step_{step}.pt"
    if arrays is not None:
        _write_atomically(path.with_suffix(".npz"), lambda f: np.savez(f, **arrays))
    _write_atomically(path, lambda f: torch.save(state, f))  # the .pt last: complete once it exists
    for old in list_checkpoints(directory)[:-keep]:
        old.unlink(missing_ok=True)
        old.with_suffix(".npz").unlink(missing_ok=True)
    return path


def remove_temporaries(directory: Path) -> list[Path]:
    """Delete the `.<name>.tmp` files a writer killed mid-write left behind (they may fill the
    disk). Only for the process that owns the directory: another one may be writing them."""
    removed = [p for p in directory.glob(".*.tmp") if p.is_file()] if directory.is_dir() else []
    for path in removed:
        path.unlink(missing_ok=True)
    return removed


def step_of_checkpoint(path: Path) -> int | None:
    """N of a step_N.pt (or step_N.npz) file; None for any other name."""
    m = _NAME.search(path.name)
    return int(m.group(1)) if m else None


def list_checkpoints(directory: Path, suffix: str = ".pt") -> list[Path]:
    """step_N.pt files oldest first (suffix ".npz": the replay windows saved beside them)."""
    found = [(step, p) for p in directory.glob(f"step_*{suffix}")
             if (step := step_of_checkpoint(p)) is not None]
    return [p for _, p in sorted(found)]


def _load(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    import torch

    state = torch.load(path, weights_only=True, map_location="cpu")  # a GPU run resumes anywhere
    npz = path.with_suffix(".npz")
    arrays = None
    if npz.exists():
        with np.load(npz, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    return state, arrays


def load_latest(directory: Path) -> tuple[dict[str, Any], dict[str, np.ndarray] | None] | None:
    """The newest checkpoint that reads (None when there is none); CheckpointError when there
    are some and none reads. A checkpoint that does not read (truncated, corrupt, or holding
    more than tensors and numbers) is skipped with a warning."""
    paths = list_checkpoints(directory) if directory.is_dir() else []
    problems = []
    for path in reversed(paths):
        try:
            found = _load(path)
        except Exception as exc:  # EOFError, zip and unpickling errors: whatever torch raises
            problems.append(f"{path.name}: {type(exc).__name__}: {exc}")
            log.warning("checkpoint %s does not read (%s: %s): trying an older one", path,
                        type(exc).__name__, str(exc)[:200])
            continue
        return found
    if problems:
        raise CheckpointError(f"no checkpoint in {directory} reads: " + "; ".join(problems))
    return None
