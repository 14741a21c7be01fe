"""A run's files from its folder or from its grid's runs.tar.xz (muzero_research/experiments/run_files.py),
and the archiving of a grid (muzero_research/experiments/archive.py)."""

from __future__ import annotations

import csv
import tarfile
from pathlib import Path

import pytest
import yaml

from muzero_core.config import ConfigError
from muzero_research.experiments import run_files
from muzero_research.experiments.archive import archive_grid, drop_seed_copies
from muzero_research.experiments.layout import find_curve_sets, read_curve, write_curve, write_curve_set

METRICS = "step,env_steps,total\n10,100,1.5\n20,230,1.25\n"


def make_run(run: Path, rewards: dict[int, float]) -> None:
    run.mkdir(parents=True)
    (run / "config.yaml").write_text("env_id: CartPole-v1\n")
    write_curve(run / "eval.csv", rewards)
    (run / "metrics.csv").write_text(METRICS)
    (run / "train.log").write_text("trained\n")
    (run / "notes.md").write_text("a summary stays\n")
    (run / "deep").mkdir()
    (run / "deep" / "outcomes.jsonl").write_text('{"landed": 1}\n')
    run.with_suffix(".yaml").write_text("env_id: CartPole-v1\n")


@pytest.fixture
def grid(tmp_path: Path) -> Path:
    grid = tmp_path / "grid"
    make_run(grid / "runs" / "default" / "CartPole-v1" / "lr0.0" / "seed0", {0: 10.0, 10: 20.0})
    make_run(grid / "runs" / "default" / "CartPole-v1" / "lr0.0" / "seed1", {0: 12.0, 10: 30.0})
    return grid


def test_a_file_is_read_from_its_folder_then_from_the_archive_and_missing_is_said(grid: Path) -> None:
    run = grid / "runs" / "default" / "CartPole-v1" / "lr0.0" / "seed0"
    metrics = run / "metrics.csv"
    in_folder = (run_files.read_text(metrics), run_files.last_field(metrics, "env_steps"))
    assert in_folder == (METRICS, "230")
    archive, moved = archive_grid(grid)
    assert archive == grid / "runs.tar.xz" and moved == 2 * 4  # metrics.csv, train.log, a jsonl, seedN.yaml
    assert not (run / "metrics.csv").exists() and not (run / "deep").exists()
    assert sorted(p.name for p in run.iterdir()) == ["config.yaml", "eval.csv", "notes.md"]
    with tarfile.open(archive) as tar:  # a plain tar.xz: `tar -xJf runs.tar.xz` restores the files
        assert "runs/default/CartPole-v1/lr0.0/seed0/metrics.csv" in tar.getnames()
        assert "runs/default/CartPole-v1/lr0.0/seed1.yaml" in tar.getnames()
    assert (run_files.read_text(metrics), run_files.last_field(metrics, "env_steps")) == in_folder
    assert run_files.exists(run / "deep" / "outcomes.jsonl") and run_files.exists(run / "eval.csv")
    with run_files.open_text(run / "metrics.csv") as f:
        assert [r["total"] for r in csv.DictReader(f)] == ["1.5", "1.25"]
    # a plain file wins over its archived copy
    (run / "metrics.csv").write_text("step,env_steps\n30,999\n")
    assert run_files.last_field(run / "metrics.csv", "env_steps") == "999"
    missing = run / "nothing.csv"
    assert not run_files.exists(missing) and run_files.last_field(missing, "x") is None
    with pytest.raises(FileNotFoundError, match="nothing.csv: not there, nor in a runs.tar.xz"):
        run_files.read_bytes(missing)


def test_archiving_again_keeps_the_earlier_members(grid: Path) -> None:
    archive_grid(grid)
    later = grid / "runs" / "default" / "CartPole-v1" / "lr0.0" / "seed2"
    make_run(later, {0: 1.0})
    _, moved = archive_grid(grid)
    assert moved == 4
    names = set(run_files.archive_files(grid / "runs.tar.xz"))
    assert {f"runs/default/CartPole-v1/lr0.0/seed{s}/metrics.csv" for s in (0, 1, 2)} <= names


def test_a_screen_of_run_folders_is_archived_in_its_own_folder(tmp_path: Path) -> None:
    screen = tmp_path / "screen"
    make_run(screen / "a-seed0", {0: 1.0})
    (screen / "screening.md").write_text("stays\n")
    archive_grid(screen)
    assert run_files.read_text(screen / "a-seed0" / "train.log") == "trained\n"
    assert (screen / "screening.md").is_file() and (screen / "a-seed0" / "eval.csv").is_file()


def test_seed_copies_go_and_the_curves_are_read_from_the_runs(grid: Path) -> None:
    results = grid / "results"
    runs = grid / "runs" / "default" / "CartPole-v1" / "lr0.0"
    seeds = {s: {0: 10.0 + 2 * s, 10: 20.0 + 10 * s} for s in (0, 1)}
    meta = {"label": "MuZero", "seeds": [0, 1], "protocol": "greedy",
            "runs": [{"seed": s, "run_dir": str(runs / f"seed{s}")} for s in (0, 1)]}
    write_curve_set(results, "default", "CartPole-v1", "0.0", seeds, meta)
    before = find_curve_sets(results)
    archive_grid(grid)
    mean = results / "default" / "CartPole-v1" / "lr0.0.csv"
    assert read_curve(mean) == {0: 11.0, 10: 25.0}
    assert drop_seed_copies(results) == (3, [])  # two seed copies, then the mean of their runs
    assert not list((results / "default" / "CartPole-v1" / "lr0.0").glob("seed*.csv"))
    assert not mean.exists()
    after = find_curve_sets(results)
    assert [i.seeds for i in after] == [i.seeds for i in before] == [seeds]
    assert [(i.group, i.env, i.tag, i.mean_path) for i in after] == [("default", "CartPole-v1", "0.0", mean)]
    # a copy that differs from its run is kept, and a seed without a readable run is an error
    write_curve(results / "default" / "CartPole-v1" / "lr0.0" / "seed0.csv", {0: 99.0})
    kept = drop_seed_copies(results)
    assert kept[0] == 0 and "differs from" in kept[1][0]
    (results / "default" / "CartPole-v1" / "lr0.0" / "seed0.csv").unlink()
    meta["runs"][1]["run_dir"] = str(grid / "gone")
    (results / "default" / "CartPole-v1" / "lr0.0" / "variant.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(ConfigError, match="no readable run for seed 1"):
        find_curve_sets(results)


def test_a_mean_that_is_not_the_mean_of_its_runs_is_kept(grid: Path) -> None:
    results = grid / "results"
    runs = grid / "runs" / "default" / "CartPole-v1" / "lr0.0"
    meta = {"seeds": [0, 1], "runs": [{"seed": s, "run_dir": str(runs / f"seed{s}")} for s in (0, 1)]}
    curves = {0: {0: 10.0, 10: 20.0}, 1: {0: 12.0, 10: 30.0}}
    write_curve_set(results, "default", "CartPole-v1", "0.0", curves, meta)
    mean = results / "default" / "CartPole-v1" / "lr0.0.csv"
    write_curve(mean, {0: 11.0, 10: 26.0})  # not the runs' mean (25.0 at step 10)
    deleted, kept = drop_seed_copies(results)
    assert deleted == 2 and mean.is_file() and "differs from the mean" in kept[0], kept


def test_a_relative_run_dir_is_found_under_a_folder_above_the_results(grid: Path,
                                                                      monkeypatch: pytest.MonkeyPatch,
                                                                      tmp_path: Path) -> None:
    results = grid / "results"
    relative = "grid/runs/default/CartPole-v1/lr0.0/seed{}"  # as written from tmp_path
    meta = {"seeds": [0, 1], "runs": [{"seed": s, "run_dir": relative.format(s)} for s in (0, 1)]}
    curves = {0: {0: 10.0, 10: 20.0}, 1: {0: 12.0, 10: 30.0}}
    write_curve_set(results, "default", "CartPole-v1", "0.0", curves, meta)
    drop_seed_copies(results)
    monkeypatch.chdir(grid / "runs")  # elsewhere: found from the results folder's parents
    [item] = find_curve_sets(results)
    assert item.seeds == curves
    assert item.meta["runs"][0]["run_dir"] == str(tmp_path / relative.format(0))
