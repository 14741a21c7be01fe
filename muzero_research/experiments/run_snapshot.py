"""A run folder as one compressed blob, taken at a point the run can resume from exactly.

A Swarm grid's run lives in a container on some worker; what reaches the manager is a snapshot
of its folder (swarm_job pushes one at each checkpoint, and the whole folder at the end). A run
killed with its worker resumes from its last snapshot on another node, so a snapshot must be a
state the run passes through: checkpoint N, every evaluation due at or before N already written,
and no row of any later step. `consistent_snapshot` finds the newest such checkpoint among those
the run keeps (an evaluation runs in a thread of its own and may lag the training by a
checkpoint), cuts the CSVs at its step and leaves the other checkpoints out; a resumed
`--deterministic` run then writes the same files as one that was never interrupted.

`unpack` writes a snapshot beside its destination and swaps it into place by two renames: a
reader finds the old folder or the new one, never a mix (for an instant, between the renames,
neither; a swap cut there is finished by the next `unpack`)."""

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


def _whole_lines(data: bytes) -> list[str]:
    """The file's lines that are whole: a last line without its newline is still being written."""
    lines = data.decode(errors="replace").splitlines(keepends=True)
    return lines if not lines or lines[-1].endswith("\n") else lines[:-1]


def _steps_in(path: Path, column: str) -> set[int]:
    try:
        lines = _whole_lines(path.read_bytes())
    except OSError:
        return set()
    try:
        return {int(float(row[column])) for row in csv.DictReader(lines) if row.get(column)}
    except (ValueError, KeyError):
        return set()


def complete_at(run_dir: Path, config: MuZeroConfig, step: int) -> bool:
    """Whether every evaluation due by learner step `step` is in the run's files (a greedy one in
    eval.csv and then eval_details.csv: both are written before a snapshot can be taken)."""
    for protocol, steps in evaluations_due(config, step).items():
        files = ["eval.csv", "eval_details.csv"] if protocol == GREEDY else [EVAL_FILES[protocol]]
        if not all(steps <= _steps_in(run_dir / name, "training_step") for name in files):
            return False
    return True


def _cut_csv(data: bytes, column: str, limit: int) -> bytes:
    """The header and the rows whose `column` is at most `limit` (a torn last line goes too)."""
    lines = _whole_lines(data)
    if not lines:
        return b""
    header = next(csv.reader([lines[0]]))
    if column not in header:
        return data
    at = header.index(column)
    kept = [lines[0]]
    for line in lines[1:]:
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
    """step -> its checkpoint files, .npz before .pt, from `held` or else the run's folder."""
    found: dict[int, dict[str, Path]] = {}
    for folder in (run_dir / CHECKPOINTS, held):  # a held link wins: it cannot be rotated away
        if folder is None or not folder.is_dir():
            continue
        for path in folder.glob("step_*"):
            step = step_of_checkpoint(path)
            if step is not None and path.suffix in (".pt", ".npz"):
                found.setdefault(step, {})[path.suffix] = path
    return {step: [files[s] for s in (".npz", ".pt") if s in files] for step, files in found.items()}


def pack(run_dir: Path, step: int | None = None, pretrain_steps: int = 0,
         checkpoint: list[Path] | None = None) -> bytes:
    """The folder as a tar.gz; with `step`, rows up to it and only checkpoint `step`: the
    `checkpoint` files given (from where a watcher holds them), else the folder's."""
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
        if step is not None and checkpoint is None:
            checkpoint = _checkpoint_files(run_dir, None).get(step, [])
        for path in checkpoint or []:
            _add(tar, f"{CHECKPOINTS}/{path.name}", path.read_bytes())
    return buffer.getvalue()


def consistent_snapshot(run_dir: Path, config: MuZeroConfig, newer_than: int = -1,
                        held: Path | None = None) -> tuple[int, bytes] | None:
    """(step, blob) of the newest checkpoint past `newer_than` that the run can resume from as
    if never stopped, or None while there is none (yet). `held`: where the job keeps links to
    checkpoints the run may have rotated away (hold_checkpoints)."""
    for step, files in sorted(_checkpoint_files(run_dir, held).items(), reverse=True):
        if step <= newer_than:
            return None
        if files[-1].suffix != ".pt" or not complete_at(run_dir, config, step):
            continue
        try:
            return step, pack(run_dir, step, config.pretrain_steps, files)
        except FileNotFoundError:  # rotated away while read (and not held): a newer one comes
            return None
    return None


def hold_checkpoints(run_dir: Path, held: Path, newer_than: int = -1) -> None:
    """Hard links in `held` to the run's complete checkpoints past `newer_than`, and none to
    older ones. The run keeps only its newest two, and one whose evaluations are still being
    written may be the newest a snapshot can be taken at by the time they are. The .npz is
    linked first: the trainer writes it before the .pt and deletes it after, so a held .pt
    always has its replay arrays beside it."""
    held.mkdir(parents=True, exist_ok=True)
    for step, files in _checkpoint_files(run_dir, None).items():
        if step <= newer_than or files[-1].suffix != ".pt":
            continue
        for path in files:
            try:
                (held / path.name).hardlink_to(path)
            except FileExistsError:
                continue
            except FileNotFoundError:  # rotated away between the listing and the link
                break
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
