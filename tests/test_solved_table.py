"""muzero_research/scripts/solved_table.py: one row per checked run, solved at a mean of 200 and
not below, runs not checked yet named and left out."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]


def check(mean: float, landed: int, crashed: int, timed_out: int) -> dict:
    return {"episodes": 100, "mean_return": mean, "landed": {"count": landed},
            "crashed": {"count": crashed}, "timed_out": {"count": timed_out}}


def test_one_row_per_checked_run_and_the_unchecked_named(tmp_path: Path) -> None:
    runs = [("muzero", 1, "default", 200.0, (80, 10, 10)), ("lg-lc", 1, "hybrid", 199.96, (70, 20, 10)),
            ("muzero", 2, "default", None, None)]
    plan = {"runs": []}
    for variant, seed, group, mean, counts in runs:
        # as a grid run from the repository names them: relative to it, not to the grid folder
        run_dir = f"docs/results/x/runs/{group}/LunarLander-v3/lr0.0/seed{seed}"
        plan["runs"].append({"variant": variant, "seed": seed, "run_dir": run_dir})
        folder = tmp_path / "runs" / group / "LunarLander-v3" / "lr0.0" / f"seed{seed}"
        folder.mkdir(parents=True)
        if mean is not None:
            (folder / "solved_check.json").write_text(json.dumps(check(mean, *counts)))
    (tmp_path / "experiment.yaml").write_text(yaml.safe_dump(plan))
    done = subprocess.run([sys.executable, "-m", "muzero_research.scripts.solved_table", str(tmp_path)],
                          capture_output=True, text=True, cwd=REPO, timeout=60)
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "solved.csv") as f:
        table = list(csv.DictReader(f))
    assert [(r["variant"], r["seed"], r["mean_return"], r["landed"], r["solved"]) for r in table] == [
        ("muzero", "1", "200.0", "80", "1"), ("lg-lc", "1", "199.96", "70", "0")]
    assert "not checked yet" in done.stderr and "seed2" in done.stderr
    # the checks archived with the runs' bulk (runs.tar.xz): the same table
    for folder in (tmp_path / "runs").glob("*/*/*/seed*"):
        (folder / "config.yaml").write_text("seed: 1\n")  # what makes a folder a run to archive
    archived = subprocess.run([sys.executable, "-m", "muzero_research.experiments.archive", str(tmp_path)],
                              capture_output=True, text=True, cwd=REPO, timeout=60)
    assert archived.returncode == 0, archived.stderr
    assert not list(tmp_path.glob("runs/*/*/*/seed*/solved_check.json"))
    (tmp_path / "solved.csv").unlink()
    again = subprocess.run([sys.executable, "-m", "muzero_research.scripts.solved_table", str(tmp_path)],
                           capture_output=True, text=True, cwd=REPO, timeout=60)
    assert again.returncode == 0, again.stderr
    with open(tmp_path / "solved.csv") as f:
        assert list(csv.DictReader(f)) == table


def test_a_folder_without_a_plan_is_refused(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "muzero_research.scripts.solved_table", str(tmp_path)],
                          capture_output=True, text=True, cwd=REPO, timeout=60)
    assert done.returncode == 2 and "no experiment.yaml" in done.stderr
