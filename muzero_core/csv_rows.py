"""CSV files the way the paper's files and most tools expect them: `\n` line ends (Python's csv
module writes `\r\n` by default), a header first, rows appended as a run goes."""

from __future__ import annotations

import csv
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
