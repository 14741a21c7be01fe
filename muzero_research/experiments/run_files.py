"""A run's files, from its folder or, once archived, from its grid's runs.tar.xz.

A committed grid keeps only what a reader needs as plain files in each run folder (config.yaml,
eval.csv, eval_reference.csv); the rest of the run (metrics.csv, eval_details.csv, train.log,
reward.png, *.jsonl, the seed<S>.yaml it was started with) lies in ONE archive at the top of its
grid folder, `<grid>/runs.tar.xz`, under its path relative to that folder
(docs/results/ARCHIVES.md; muzero_research/experiments/archive.py makes them). Every tool that reads a
run's file reads it through `read_bytes`/`read_text`/`open_text`/`exists`/`last_field`: the file
in its folder if it is there, else the member of the nearest enclosing folder's runs.tar.xz that
has it, else FileNotFoundError (or False / None).

A tar.xz is decompressed from its start to reach any member, so an archive is read whole the
first time one of its members is asked for and its files are kept in memory (the largest grid's
runs are ~30 MB); later reads are dictionary look-ups."""

from __future__ import annotations

import io
import tarfile
from functools import lru_cache
from pathlib import Path

ARCHIVE_NAME = "runs.tar.xz"


@lru_cache(maxsize=4)
def _archive_files(archive: str, mtime_ns: int, size: int) -> dict[str, bytes]:
    """Every regular file of `archive` by its member name (mtime and size key the cache)."""
    files: dict[str, bytes] = {}
    with tarfile.open(archive, "r:xz") as tar:
        for member in tar:
            if member.isfile():
                data = tar.extractfile(member)
                if data is not None:
                    files[member.name.removeprefix("./")] = data.read()
    return files


def archive_files(archive: Path) -> dict[str, bytes]:
    stat = archive.stat()
    return _archive_files(str(archive.resolve()), stat.st_mtime_ns, stat.st_size)


def find_in_archive(path: Path) -> tuple[Path, str] | None:
    """(archive, member name) of the nearest enclosing runs.tar.xz that holds `path`, or None."""
    path = Path(path).absolute()
    for folder in path.parents:
        archive = folder / ARCHIVE_NAME
        if archive.is_file():
            member = path.relative_to(folder).as_posix()
            if member in archive_files(archive):
                return archive, member
    return None


def read_bytes(path: Path) -> bytes:
    """The file at `path`, or its archived copy; FileNotFoundError naming both places if neither."""
    path = Path(path)
    if path.is_file():
        return path.read_bytes()
    found = find_in_archive(path)
    if found is None:
        raise FileNotFoundError(f"{path}: not there, nor in a {ARCHIVE_NAME} of a folder above it")
    archive, member = found
    return archive_files(archive)[member]


def read_text(path: Path) -> str:
    return read_bytes(path).decode()


def open_text(path: Path) -> io.StringIO:
    """A text stream of the file (newlines untranslated: give it to csv.reader as it is)."""
    return io.StringIO(read_text(path), newline="")


def exists(path: Path) -> bool:
    path = Path(path)
    return path.is_file() or find_in_archive(path) is not None


def last_field(path: Path, column: str) -> str | None:
    """`column` of the CSV's last row, as muzero_core.csv_rows.last_field, from the folder (its
    tail, for a file still growing) or the archive; None if the file or the column is absent."""
    path = Path(path)
    if path.is_file():
        from muzero_core import csv_rows

        return csv_rows.last_field(path, column)
    try:
        text = read_text(path)
    except FileNotFoundError:
        return None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if len(lines) < 2:
        return None
    header = lines[0].strip().split(",")
    values = lines[-1].split(",")
    if column not in header or len(values) != len(header):
        return None
    return values[header.index(column)]
