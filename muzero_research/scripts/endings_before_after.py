"""Endings before and after a change, seed by seed: two `endings.csv` files that `muzero
diagnose` wrote (e.g. a grid and its rerun with one setting changed), matched by label, seed and
ending. Prints a markdown table: for each head read at the end of the episodes, the prediction
and the target before and after, and the mean error (prediction - target) over the matched runs.

    .venv/bin/python -m muzero_research.scripts.endings_before_after \\
        docs/results/lunarlander-fair/final/endings/endings.csv \\
        docs/results/lunarlander-fair/support-value/endings/endings.csv
"""

from __future__ import annotations

import argparse
import csv
import re
from pathlib import Path

import numpy as np

# (column of the prediction, column of its target, what it is)
HEADS = (("value_before", "value_target_before", "value at o_{T-1}"),
         ("reward_before", "reward_target_before", "reward r_{T-1}"),
         ("value_after", "value_target_at_end", "value after a_{T-1}"))


def read(path: Path) -> dict[tuple[str, int, str], dict[str, float]]:
    """(label, seed, ending) -> the row's numbers; the seed from the run folder's name."""
    rows = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            found = re.search(r"seed(\d+)", row["run_dir"])
            if found is None:
                raise SystemExit(f"{path}: no seed in the run folder {row['run_dir']!r}")
            numbers = {k: float(v) for k, v in row.items() if k not in ("run_dir", "label", "ending")}
            rows[(row["label"], int(found.group(1)), row["ending"])] = numbers
    return rows


def table(before: dict, after: dict) -> list[str]:
    shared = sorted(set(before) & set(after))
    lines = ["| label | ending | seeds | head | before: predicted / target | after: predicted / target "
             "| error before | error after |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    groups: dict[tuple[str, str], list[int]] = {}
    for label, seed, ending in shared:
        groups.setdefault((label, ending), []).append(seed)
    for (label, ending), seeds in groups.items():
        for predicted, target, name in HEADS:
            cells = []
            errors = []
            for rows in (before, after):
                p = np.mean([rows[(label, s, ending)][predicted] for s in seeds])
                t = np.mean([rows[(label, s, ending)][target] for s in seeds])
                cells.append(f"{p:.1f} / {t:.1f}")
                errors.append(p - t)
            lines.append(f"| {label} | {ending} | {', '.join(map(str, seeds))} | {name} | {cells[0]} | "
                         f"{cells[1]} | {errors[0]:+.1f} | {errors[1]:+.1f} |")
    return lines


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("before", type=Path, help="endings.csv of the runs before the change")
    parser.add_argument("after", type=Path, help="endings.csv of the runs after it")
    args = parser.parse_args(argv)
    print("\n".join(table(read(args.before), read(args.after))))


if __name__ == "__main__":
    main()
