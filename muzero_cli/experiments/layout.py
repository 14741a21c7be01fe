"""The paper's results layout, written by `muzero experiment` and read by `muzero report`:

    <results>/<group>/<env>/lr<weight>.csv              training_step,reward: mean over seeds
    <results>/<group>/<env>/lr<weight>/seed<S>.csv      the same for one seed (its eval.csv)
    <results>/<group>/<env>/lr<weight>/variant.yaml     label, seeds, config changes, wall time

e.g. results/default/CartPole-v1/lr0.0.csv for MuZero and results/hybrid/CartPole-v1/lr1.0.csv
for l^g + l^c, as in the paper's figures."""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from muzero_core import csv_rows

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
    """`training_step,reward` rows; a step written twice (a resumed run) keeps its last value."""
    curve: Curve = {}
    with open(path, newline="") as f:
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


def find_curve_sets(results: Path) -> list[CurveSet]:
    """Every <group>/<env>/lr<tag>.csv under `results`, with its seeds and variant.yaml if any."""
    found = []
    for path in sorted(results.glob("*/*/lr*.csv")):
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
        item.seeds = dict(sorted(item.seeds.items()))
        found.append(item)
    return found
