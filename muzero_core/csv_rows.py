"""CSV files the way the paper's files and most tools expect them: `\n` line ends (Python's csv
module writes `\r\n` by default), a header first, rows appended as a run goes."""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import IO, Any

LINE_END = "\n"


def writer(f: IO[str]) -> Any:
    """csv.writer with `\n` line ends; open the file with newline=""."""
    return csv.writer(f, lineterminator=LINE_END)


def dict_writer(f: IO[str], fieldnames: Sequence[str]) -> csv.DictWriter:
    return csv.DictWriter(f, fieldnames=fieldnames, lineterminator=LINE_END)


def write_rows(path: Path, header: Sequence[Any], rows: Iterable[Sequence[Any]] = ()) -> None:
    """A new file: the header, then `rows`."""
    with open(path, "w", newline="") as f:
        w = writer(f)
        w.writerow(header)
        w.writerows(rows)


def append_row(path: Path, row: Sequence[Any]) -> None:
    with open(path, "a", newline="") as f:
        writer(f).writerow(row)


def last_field(path: Path, column: str) -> str | None:
    """`column` of the last row of a CSV (read from its tail, as the file may be growing)."""
    try:
        with open(path, "rb") as f:
            header = f.readline().decode().strip().split(",")
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 4096))
            lines = [ln for ln in f.read().decode(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return None
    if column not in header or len(lines) < 2:
        return None
    values = lines[-1].split(",")
    return values[header.index(column)] if len(values) == len(header) else None
