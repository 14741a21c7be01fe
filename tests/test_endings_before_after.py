"""The research script muzero_research/scripts/endings_before_after.py: two endings.csv files
matched by label, seed and ending, averaged over the seeds both have."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from muzero_research.scripts import endings_before_after

COLUMNS = ["run_dir", "label", "step", "ending", "games", "value_before", "value_target_before",
           "reward_before", "reward_target_before", "value_after", "value_target_at_end"]


def _write(path: Path, rows: list[tuple[str, int, str, float]]) -> Path:
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        for label, seed, ending, value in rows:
            writer.writerow([f"runs/x/seed{seed}", label, 100, ending, 10, value, -100.0, value / 2,
                             -100.0, 0.0, 0.0])
    return path


def test_runs_are_matched_by_seed_and_ending(tmp_path: Path, capsys) -> None:
    before = _write(tmp_path / "before.csv", [("MuZero", 1, "crashed", 10.0), ("MuZero", 2, "crashed", 20.0),
                                              ("MuZero", 3, "crashed", 999.0)])
    after = _write(tmp_path / "after.csv", [("MuZero", 1, "crashed", -30.0), ("MuZero", 2, "crashed", -50.0),
                                            ("MuZero", 4, "crashed", 999.0)])
    endings_before_after.main([str(before), str(after)])
    lines = capsys.readouterr().out.splitlines()
    value = next(line for line in lines if "value at o_{T-1}" in line)
    cells = [c.strip() for c in value.strip("|").split("|")]
    # seeds 1 and 2 only: (10 + 20) / 2 before, (-30 - 50) / 2 after, each against -100
    assert cells[2] == "1, 2"
    assert cells[4:] == ["15.0 / -100.0", "-40.0 / -100.0", "+115.0", "+60.0"]


def test_a_run_folder_without_a_seed_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(",".join(COLUMNS) + "\nruns/x/final,MuZero,1,crashed,1,0,0,0,0,0,0\n")
    with pytest.raises(SystemExit, match="no seed in the run folder"):
        endings_before_after.read(path)
