"""Make a finished grid light: its runs' bulk into one `<grid>/runs.tar.xz`, the plain files kept.

    .venv/bin/python -m muzero_research.experiments.archive GRID [GRID ...]
    .venv/bin/python -m muzero_research.experiments.archive --seed-copies RESULTS [RESULTS ...]

A GRID is a folder of `muzero experiment --out` (its run folders under GRID/runs/) or a folder
whose subfolders are run folders (screens of `muzero train`). Each run folder (one holding
config.yaml) keeps KEEP (config.yaml, eval.csv, eval_reference.csv) and its *.md; every other
file under it, and the seed<S>.yaml beside it, goes into GRID/runs.tar.xz under its path
relative to GRID, then is deleted. An existing archive is extended (its members kept; a file
archived again replaces its member). Readers find the members through
muzero_research/experiments/run_files.py.

--seed-copies: in a results layout, each lr<w>/seed<S>.csv whose curve equals that of the run
variant.yaml names for seed S (eval.csv, or eval_reference.csv for the reference protocol) is
deleted: `muzero report` then reads the run's own file (experiments/layout.py); then the
variant's lr<w>.csv, if it equals the mean of those runs' curves (the report computes it). A copy
that differs, or whose run is not found, is kept and named."""

from __future__ import annotations

import argparse
import io
import re
import sys
import tarfile
from pathlib import Path

import yaml

from muzero_research.experiments import run_files
from muzero_research.experiments.layout import (
    META_FILE,
    SEED_FILE,
    read_curve,
    run_curve_path,
    seed_statistics,
    variant_runs,
)

KEEP = ("config.yaml", "eval.csv", "eval_reference.csv")
SEED_CONFIG = re.compile(r"seed\d+\.yaml$")


def run_folders(grid: Path) -> list[Path]:
    """The run folders of a grid: under GRID/runs/ if it has one, else GRID's own subfolders."""
    base = grid / "runs" if (grid / "runs").is_dir() else grid
    if base == grid:
        return sorted(p for p in grid.iterdir() if (p / "config.yaml").is_file())
    return sorted(p.parent for p in base.rglob("config.yaml"))


def files_to_archive(grid: Path) -> list[Path]:
    chosen = []
    for run in run_folders(grid):
        for path in sorted(run.rglob("*")):
            if path.is_file() and not (path.parent == run and path.name in KEEP) and path.suffix != ".md":
                chosen.append(path)
        beside = run.with_suffix(".yaml")
        if SEED_CONFIG.match(beside.name) and beside.is_file():
            chosen.append(beside)
    return chosen


def archive_grid(grid: Path, preset: int = 9) -> tuple[Path, int]:
    """Move the grid's bulk into GRID/runs.tar.xz; returns (archive, files moved in)."""
    chosen = files_to_archive(grid)
    archive = grid / run_files.ARCHIVE_NAME
    if not chosen:
        return archive, 0
    members: dict[str, bytes] = dict(run_files.archive_files(archive)) if archive.is_file() else {}
    for path in chosen:
        members[path.relative_to(grid).as_posix()] = path.read_bytes()
    partial = archive.with_name(archive.name + ".partial")
    with tarfile.open(partial, "w:xz", preset=preset) as tar:
        for name in sorted(members):
            info = tarfile.TarInfo(name)
            info.size, info.mode, info.mtime = len(members[name]), 0o644, 0
            tar.addfile(info, io.BytesIO(members[name]))
    with tarfile.open(partial, "r:xz") as tar:  # read back whole before anything is deleted
        back = {m.name: tar.extractfile(m).read() for m in tar if m.isfile()}  # type: ignore[union-attr]
    if back != members:
        partial.unlink()
        raise RuntimeError(f"{partial}: did not read back as written; nothing deleted")
    partial.replace(archive)
    for path in chosen:
        path.unlink()
    for folder in sorted({p.parent for p in chosen}, key=lambda p: -len(p.parts)):
        while folder != grid and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
            folder = folder.parent
    return archive, len(chosen)


def drop_seed_copies(results: Path) -> tuple[int, list[str]]:
    """Delete the seed CSVs of `results` that equal their runs' curves; (deleted, kept with why)."""
    deleted, kept = 0, []
    for meta_path in sorted(results.glob(f"*/*/lr*/{META_FILE}")):
        meta = yaml.safe_load(meta_path.read_text()) or {}
        runs = variant_runs(meta, results)
        for seed_file in sorted(meta_path.parent.glob("seed*.csv")):
            match = SEED_FILE.match(seed_file.name)
            if not match:
                continue
            run_dir = runs.get(int(match.group(1)))
            source = run_curve_path(run_dir, meta) if run_dir is not None else None
            if source is None or not run_files.exists(source):
                kept.append(f"{seed_file}: its run is not found")
            elif read_curve(source) != read_curve(seed_file):
                kept.append(f"{seed_file}: differs from {source}")
            else:
                seed_file.unlink()
                deleted += 1
        deleted += _drop_mean_copy(meta_path, meta, results, kept)
    return deleted, kept


def _drop_mean_copy(meta_path: Path, meta: dict, results: Path, kept: list[str]) -> int:
    """Delete a variant's lr<w>.csv once its seeds are read from the runs and it equals their mean
    as `muzero experiment` wrote it (seed_statistics over the steps every seed has); 1 if deleted."""
    mean_file = meta_path.parent.parent / f"{meta_path.parent.name}.csv"  # lr0.5/ -> lr0.5.csv
    if not mean_file.is_file() or any(SEED_FILE.match(p.name) for p in meta_path.parent.glob("seed*.csv")):
        return 0  # nothing to delete, or seeds of its own (a grid's layout keeps its mean beside them)
    runs = variant_runs(meta, results)
    curves = []
    for seed in meta.get("seeds") or []:
        run_dir = runs.get(int(seed))
        source = run_curve_path(run_dir, meta) if run_dir is not None else None
        if source is None or not run_files.exists(source):
            kept.append(f"{mean_file}: the run of seed {seed} is not found")
            return 0
        curves.append(read_curve(source))
    steps, mean, _ = seed_statistics(curves)
    written = read_curve(mean_file)
    # equal up to the order of the sum (the seeds' order when it was written)
    same = bool(curves) and list(written) == steps.tolist() and all(
        abs(written[s] - m) <= 1e-9 * max(1.0, abs(m)) for s, m in zip(steps.tolist(), mean.tolist()))
    if not same:
        kept.append(f"{mean_file}: differs from the mean of its seeds' runs")
        return 0
    mean_file.unlink()
    return 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--seed-copies", action="store_true",
                        help="the folders are results layouts: delete their seed CSVs that copy a "
                        "run's curve")
    args = parser.parse_args(argv)
    for folder in args.folders:
        if args.seed_copies:
            deleted, kept = drop_seed_copies(folder)
            print(f"{folder}: {deleted} copies deleted (seed curves, then the mean of their runs), "
                  f"{len(kept)} kept")
            for why in kept:
                print(f"  kept {why}", file=sys.stderr)
        else:
            archive, moved = archive_grid(folder)
            print(f"{archive}: {moved} files moved in")
    return 0


if __name__ == "__main__":
    sys.exit(main())
