"""Running the `muzero` command from tests, and reading the CSV files it writes."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path


def muzero(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "muzero_cli.main", *args], capture_output=True,
                          text=True, timeout=timeout)


def rows(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header; none if it does not exist yet."""
    if not path.exists():
        return []
    with open(path) as f:
        return list(csv.DictReader(f))
