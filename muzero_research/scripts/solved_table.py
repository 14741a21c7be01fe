"""The field's "solved" check of a grid's runs, one row per run: `solved.csv` with
`variant,seed,episodes,mean_return,landed,crashed,timed_out,solved`, from the JSON that
`lunarlander_outcomes.py RUN --episodes 100 --seed 900000 > RUN/solved_check.json` printed for
each run (the fair protocol, docs/results/lunarlander-fair/preregistration.md). A run is
solved when the mean return of those episodes, as the check printed it (one decimal), is at
least 200. Runs without the check are left out and
named on stderr.

    .venv/bin/python -m muzero_research.scripts.solved_table GRID_OUT [--out GRID_OUT/solved.csv]

GRID_OUT is a `muzero experiment --out` folder: its experiment.yaml names each run's variant,
seed and folder. A run's check is read from its folder or, once archived, from the grid's
runs.tar.xz (muzero_research/experiments/run_files.py).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import yaml

from muzero_research.experiments import run_files

SOLVED_AT = 200.0
CHECK_FILE = "solved_check.json"
COLUMNS = ["variant", "seed", "episodes", "mean_return", "landed", "crashed", "timed_out", "solved"]


def run_folder(grid_out: Path, run_dir: str) -> Path:
    """A run's folder as experiment.yaml names it: relative to the repository (where the grid
    ran from) or absolute; found under GRID_OUT by its path below `runs/` either way."""
    path = Path(run_dir)
    parts = path.parts
    if "runs" in parts:
        return grid_out.joinpath(*parts[parts.index("runs"):])
    return path


def rows(grid_out: Path) -> tuple[list[dict[str, object]], list[str]]:
    plan = yaml.safe_load((grid_out / "experiment.yaml").read_text())
    table, missing = [], []
    for run in plan["runs"]:
        folder = run_folder(grid_out, run["run_dir"])
        check = folder / CHECK_FILE
        if not run_files.exists(check):  # in the folder, or in the grid's runs.tar.xz
            missing.append(str(folder))
            continue
        found = json.loads(run_files.read_text(check))
        table.append({"variant": run["variant"], "seed": run["seed"], "episodes": found["episodes"],
                      "mean_return": round(float(found["mean_return"]), 2),
                      "landed": found["landed"]["count"], "crashed": found["crashed"]["count"],
                      "timed_out": found["timed_out"]["count"],
                      "solved": int(float(found["mean_return"]) >= SOLVED_AT)})
    return table, missing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("grid_out", type=Path, help="a `muzero experiment --out` folder")
    parser.add_argument("--out", type=Path, help="where to write (default: GRID_OUT/solved.csv)")
    args = parser.parse_args()
    if not (args.grid_out / "experiment.yaml").is_file():
        parser.error(f"{args.grid_out} has no experiment.yaml: not a `muzero experiment --out` folder")
    table, missing = rows(args.grid_out)
    out = args.out or args.grid_out / "solved.csv"
    with open(out, "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(table)
    print(f"{out}: {len(table)} runs", file=sys.stderr)
    for folder in missing:
        print(f"no {CHECK_FILE} (not checked yet): {folder}", file=sys.stderr)


if __name__ == "__main__":
    main()
