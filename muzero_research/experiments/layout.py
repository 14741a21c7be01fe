"""The paper's results layout, written by `muzero experiment` and read by `muzero report`:

    <results>/<group>/<env>/lr<weight>.csv              training_step,reward: mean over seeds
    <results>/<group>/<env>/lr<weight>/seed<S>.csv      the same for one seed (its eval.csv)
    <results>/<group>/<env>/lr<weight>/variant.yaml     label, seeds, config changes, wall time

e.g. results/default/CartPole-v1/lr0.0.csv for MuZero and results/hybrid/CartPole-v1/lr1.0.csv
for l^g + l^c, as in the paper's figures.

A variant without seed<S>.csv files (a committed grid's, docs/results/ARCHIVES.md: the copies were
deleted where the runs are committed beside them) has its seeds' curves read from the runs that
variant.yaml names (`runs`: seed, run_dir), their eval.csv (eval_reference.csv for the reference
protocol), through run_files; one without lr<weight>.csv (deleted where it equalled the mean of
those curves) is found by its variant.yaml, and its mean is computed. A run_dir is taken as
written (absolute, or relative to the working folder), else relative to a folder above the
results folder (a checkout's root)."""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from muzero_core import csv_rows
from muzero_core.config import ConfigError
from muzero_research.experiments import run_files

SEED_FILE = re.compile(r"seed(\d+)\.csv$")
META_FILE = "variant.yaml"

Curve = dict[int, float]  # training_step -> reward


@dataclass
class CurveSet:
    """One variant on one environment: its mean curve and its seeds' curves."""

    group: str
    env: str
    tag: str
    mean_path: Path
    seeds: dict[int, Curve] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return str(self.meta.get("label") or f"{self.group} {self.tag}")


def curve_path(results: Path, group: str, env: str, tag: str) -> Path:
    return results / group / env / f"lr{tag}.csv"


def seed_folder(results: Path, group: str, env: str, tag: str) -> Path:
    return results / group / env / f"lr{tag}"


def read_curve(path: Path) -> Curve:
    """`training_step,reward` rows; a step written twice (a resumed run) keeps its last value.
    An archived run's file is read from its grid's archive (run_files)."""
    curve: Curve = {}
    with run_files.open_text(path) as f:
        for row in csv.DictReader(f):
            if row.get("training_step") not in (None, "") and row.get("reward") not in (None, ""):
                curve[int(float(row["training_step"]))] = float(row["reward"])
    return dict(sorted(curve.items()))


def write_curve(path: Path, curve: Curve) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        writer = csv_rows.writer(f)
        writer.writerow(["training_step", "reward"])
        for step, reward in sorted(curve.items()):
            writer.writerow([step, reward])


def seed_statistics(curves: list[Curve]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps every curve has, mean over curves, std over curves (ddof=1; 0 for one curve))."""
    if not curves:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(0)
    steps = sorted(set.intersection(*(set(c) for c in curves)))
    values = np.array([[c[s] for s in steps] for c in curves], np.float64).reshape(len(curves), -1)
    std = values.std(axis=0, ddof=1) if len(curves) > 1 else np.zeros(len(steps))  # ddof=1: the paper's
    return np.array(steps, np.int64), values.mean(axis=0), std


def write_curve_set(results: Path, group: str, env: str, tag: str, seeds: dict[int, Curve],
                    meta: dict[str, Any]) -> Path:
    """Per-seed files, their mean, and variant.yaml; seed files of other seeds are removed."""
    folder = seed_folder(results, group, env, tag)
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("seed*.csv"):
        match = SEED_FILE.match(old.name)
        if match and int(match.group(1)) not in seeds:
            old.unlink()
    for seed, curve in seeds.items():
        write_curve(folder / f"seed{seed}.csv", curve)
    steps, mean, _ = seed_statistics(list(seeds.values()))
    path = curve_path(results, group, env, tag)
    write_curve(path, dict(zip(steps.tolist(), mean.tolist())))
    (folder / META_FILE).write_text(yaml.safe_dump(meta, sort_keys=False))
    return path


REFERENCE_CURVE = "eval_reference.csv"  # muzero_core.config.REFERENCE_EVAL_CSV


def resolve_run_dir(run_dir: str, results: Path) -> Path:
    """A variant.yaml's run_dir: as written if it is there, else under a folder above `results`."""
    path = Path(run_dir)
    if path.is_absolute() or path.is_dir():
        return path
    for folder in Path(results).absolute().parents:
        if (folder / path).is_dir():
            return folder / path
    return path


def variant_runs(meta: dict[str, Any], results: Path) -> dict[int, Path]:
    """seed -> run folder of the runs a variant.yaml names (the last row of a seed wins)."""
    return {int(row["seed"]): resolve_run_dir(str(row["run_dir"]), results)
            for row in meta.get("runs") or [] if row.get("run_dir") and row.get("seed") is not None}


def run_curve_path(run_dir: Path, meta: dict[str, Any]) -> Path:
    """The curve file of a run that a variant's protocol reads."""
    return run_dir / (REFERENCE_CURVE if meta.get("protocol") == "reference" else "eval.csv")


def _seeds_from_runs(item: CurveSet, results: Path) -> None:
    """A variant whose seed CSVs are not kept: its seeds' curves from the runs variant.yaml names."""
    runs = variant_runs(item.meta, results)
    for seed in item.meta.get("seeds") or []:
        run_dir = runs.get(int(seed))
        path = run_curve_path(run_dir, item.meta) if run_dir is not None else None
        if path is None or not run_files.exists(path):
            raise ConfigError(f"{item.mean_path.with_suffix('')}: no seed{seed}.csv, and "
                                    f"{META_FILE} names no readable run for seed {seed} "
                                    f"({path or 'no run_dir'})")
        item.seeds[int(seed)] = read_curve(path)


def find_curve_sets(results: Path) -> list[CurveSet]:
    """Every <group>/<env>/lr<tag>.csv under `results`, with its seeds and variant.yaml if any:
    the seeds from seed<S>.csv, or where there are none from the runs variant.yaml names."""
    found = []
    means = set(results.glob("*/*/lr*.csv"))
    # a variant whose mean file is not kept (its copy of the seeds' mean was deleted) is found by
    # its variant.yaml; its mean is then the seeds' (seed_statistics)
    means |= {m.parent.parent / f"{m.parent.name}.csv" for m in results.glob(f"*/*/lr*/{META_FILE}")}
    for path in sorted(means):
        group, env, tag = path.parent.parent.name, path.parent.name, path.stem[2:]
        item = CurveSet(group, env, tag, path)
        folder = path.with_suffix("")
        if folder.is_dir():
            for seed_file in folder.glob("seed*.csv"):
                match = SEED_FILE.match(seed_file.name)
                if match:
                    item.seeds[int(match.group(1))] = read_curve(seed_file)
            if (folder / META_FILE).is_file():
                item.meta = yaml.safe_load((folder / META_FILE).read_text()) or {}
            for row in item.meta.get("runs") or []:  # the report reads the runs' files from there
                if row.get("run_dir"):
                    row["run_dir"] = str(resolve_run_dir(str(row["run_dir"]), results))
            if not item.seeds and item.meta.get("seeds"):
                _seeds_from_runs(item, results)
        item.seeds = dict(sorted(item.seeds.items()))
        found.append(item)
    return found
