"""A run folder as one compressed blob, taken at a point the run can resume from exactly.

A Swarm grid's run lives in a container on some worker; what reaches the manager is a snapshot
of its folder (swarm_job pushes one at each checkpoint, and the whole folder at the end). A run
killed with its worker resumes from its last snapshot on another node, so a snapshot must be a
state the run passes through: checkpoint N, every evaluation due at or before N already written,
and no row of any later step. `consistent_snapshot` finds the newest such checkpoint among those
the run keeps (an evaluation runs in a thread of its own and may lag the training by a
checkpoint), cuts the CSVs at its step and leaves the other checkpoints out; a resumed
`--deterministic` run then writes the same files as one that was never interrupted.

`unpack` writes a snapshot beside its destination and renames it into place: a reader sees the
old folder or the new one, never half of one."""

from __future__ import annotations

import csv
import io
import shutil
import tarfile
import time
from pathlib import Path

from muzero_core.checkpoint import step_of_checkpoint
from muzero_core.config import REFERENCE_EVAL_CSV, MuZeroConfig
from muzero_core.schedule import GREEDY, REFERENCE, EvaluationSchedule

CHECKPOINTS = "checkpoints"
# the CSVs a run appends to, the column that says each row's step, and whether it counts
# training steps (after pretraining) or every learner step
STEP_COLUMNS = {"metrics.csv": ("step", False), "eval.csv": ("training_step", True),
                "eval_details.csv": ("training_step", True), REFERENCE_EVAL_CSV: ("training_step", True)}
EVAL_FILES = {GREEDY: "eval.csv", REFERENCE: REFERENCE_EVAL_CSV}


def evaluations_due(config: MuZeroConfig, step: int) -> dict[str, set[int]]:
    """The training steps each protocol has been evaluated at once the learner reached `step`
    (the embedded trainer asks the same schedule after every step)."""
    schedule = EvaluationSchedule(config)
    due: dict[str, set[int]] = {protocol: set() for protocol in schedule.intervals}
    for training_step in range(0, step - config.pretrain_steps + 1):
        for protocol in schedule.take(training_step):
            due[protocol].add(training_step)
    return due


def _steps_in(path: Path, column: str) -> set[int]:
    try:
        with open(path, newline="") as f:
            return {int(float(row[column])) for row in csv.DictReader(f) if row.get(column)}
    except (OSError, ValueError, KeyError):
        return set()


def complete_at(run_dir: Path, config: MuZeroConfig, step: int) -> bool:
    """Whether every evaluation due by learner step `step` is in the run's files."""
    return all(steps <= _steps_in(run_dir / EVAL_FILES[protocol], "training_step")
               for protocol, steps in evaluations_due(config, step).items())


def _cut_csv(data: bytes, column: str, limit: int) -> bytes:
    """The header and the rows whose `column` is at most `limit` (a torn last line goes too)."""
    lines = data.decode(errors="replace").splitlines(keepends=True)
    if not lines:
        return data
    header = next(csv.reader([lines[0]]))
    if column not in header:
        return data
    at = header.index(column)
    kept = [lines[0]]
    for line in lines[1:]:
        if not line.endswith("\n"):
            break  # being written
        values = next(csv.reader([line]), [])
        try:
            if len(values) == len(header) and int(float(values[at])) <= limit:
                kept.append(line)
        except ValueError:
            continue
    return "".join(kept).encode()


def _add(tar: tarfile.TarFile, name: str, data: bytes) -> None:
    info = tarfile.TarInfo(name)
    info.size, info.mtime, info.mode = len(data), int(time.time()), 0o644
    tar.addfile(info, io.BytesIO(data))


def _checkpoint_files(run_dir: Path, held: Path | None) -> dict[int, list[Path]]:
    """step -> its checkpoint files (.pt, and .npz if any), from the run's folder or `held`."""
    found: dict[int, list[Path]] = {}
    for folder in (held, run_dir / CHECKPOINTS):
        if folder is None or not folder.is_dir():
            continue
        for path in folder.glob("step_*"):
            step = step_of_checkpoint(path)
            if step is not None and path.suffix in (".pt", ".npz"):
                found.setdefault(step, [])
                found[step] = [p for p in found[step] if p.name != path.name] + [path]
    return found


def pack(run_dir: Path, step: int | None = None, pretrain_steps: int = 0, held: Path | None = None) -> bytes:
    """The folder as a tar.gz; with `step`, only checkpoint `step` (from the folder or `held`,
    where a watcher keeps checkpoints the run has rotated away) and rows up to it."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz", compresslevel=3) as tar:
        for path in sorted(p for p in run_dir.rglob("*") if p.is_file()):
            name = path.relative_to(run_dir).as_posix()
            if name.startswith(f"{CHECKPOINTS}/"):
                if step is None and not name.startswith(f"{CHECKPOINTS}/."):  # not one being written
                    _add(tar, name, path.read_bytes())
                continue
            data = path.read_bytes()
            if step is not None and name in STEP_COLUMNS:
                column, after_pretraining = STEP_COLUMNS[name]
                data = _cut_csv(data, column, step - pretrain_steps if after_pretraining else step)
            _add(tar, name, data)
        if step is not None:
            for path in _checkpoint_files(run_dir, held).get(step, []):
                _add(tar, f"{CHECKPOINTS}/{path.name}", path.read_bytes())
    return buffer.getvalue()


def consistent_snapshot(run_dir: Path, config: MuZeroConfig, newer_than: int = -1,
                        held: Path | None = None) -> tuple[int, bytes] | None:
    """(step, blob) of the newest checkpoint past `newer_than` that the run can resume from as
    if never stopped, or None while there is none (yet)."""
    for step, files in sorted(_checkpoint_files(run_dir, held).items(), reverse=True):
        if step <= newer_than:
            return None
        if not any(f.suffix == ".pt" for f in files) or not complete_at(run_dir, config, step):
            continue
        try:
            return step, pack(run_dir, step, config.pretrain_steps, held)
        except FileNotFoundError:  # rotated away while read: the next look finds a newer one
            return None
    return None


def hold_checkpoints(run_dir: Path, held: Path, newer_than: int = -1) -> None:
    """Hard links to the run's complete checkpoints past `newer_than`, in `held`: the run deletes
    all but its newest two, and one whose evaluations are still running may be the newest
    that a snapshot can be taken at by the time they are written."""
    held.mkdir(parents=True, exist_ok=True)
    for step, files in _checkpoint_files(run_dir, None).items():
        if step <= newer_than or not any(f.suffix == ".pt" for f in files):
            continue  # the .pt is written last: with it, the .npz is complete too
        for path in files:
            try:
                (held / path.name).hardlink_to(path)
            except FileExistsError:
                pass
            except FileNotFoundError:  # rotated away between the listing and the link
                pass
    for path in held.glob("step_*"):
        if (step_of_checkpoint(path) or 0) <= newer_than:
            path.unlink(missing_ok=True)


def unpack(blob: bytes, destination: Path) -> None:
    """The snapshot as `destination`, swapped in whole (what was there is replaced)."""
    destination.parent.mkdir(parents=True, exist_ok=True)
    old = destination.with_name(f".{destination.name}.replaced")
    if old.exists() and not destination.exists():  # a swap cut between its two renames
        old.rename(destination)
    staging = destination.with_name(f".{destination.name}.incoming")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir()
    with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as tar:
        # by hand, not extractall(filter=...): Debian's Python 3.11.2 (the images') predates it
        for member in tar:
            parts = Path(member.name).parts
            if Path(member.name).is_absolute() or ".." in parts or not (member.isfile() or member.isdir()):
                raise ValueError(f"snapshot member {member.name!r}: not a file under the run's folder")
            target = staging.joinpath(*parts)
            if member.isdir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            source = tar.extractfile(member)
            target.write_bytes(source.read() if source is not None else b"")
    shutil.rmtree(old, ignore_errors=True)
    if destination.exists():
        destination.rename(old)
    staging.rename(destination)
    shutil.rmtree(old, ignore_errors=True)
