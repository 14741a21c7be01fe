"""Before and after, seed by seed: the same variants and seeds of two experiment folders (as
`muzero experiment --out` writes them), e.g. a grid rerun on changed code against the committed
one. Prints a markdown table and one JSON object.

    .venv/bin/python bench/compare_grids.py \\
        --pair docs/results/experiments/paper-lunarlander docs/results/experiments/paper-lunarlander-fixed \\
        --pair BEFORE2 AFTER2 [--window 500]

Per variant and metric: mean ± std over seeds (std with ddof=1), the difference of means,
Cohen's d, a two-sided exact permutation test of the seed values, and Holm's correction over
every test of the invocation. Metrics: the mean evaluation reward over the final `window`
training steps (the paper's table), over the whole run (how fast it learned), and the mean age in
training steps of the targets the learner sampled (metrics.csv's target_age; absent before it was
recorded)."""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from muzero_cli.experiments.layout import read_curve
from muzero_cli.statistics import cohens_d, holm, permutation_p_value, smallest_p_value

METRICS = ("final", "whole_run", "target_age")


def runs_of(out: Path) -> dict[tuple[str, str], dict[int, Path]]:
    """(variant, env) -> seed -> run folder, from the grid's status.csv (finished runs only)."""
    found: dict[tuple[str, str], dict[int, Path]] = {}
    with open(out / "status.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["status"] == "finished":
                found.setdefault((row["variant"], row["env"]), {})[int(row["seed"])] = Path(row["run_dir"])
    return found


def run_values(run: Path, window: int) -> dict[str, float]:
    curve = read_curve(run / "eval.csv")
    final = max(curve)
    ages: list[float] = []
    with open(run / "metrics.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row.get("target_age") not in (None, ""):
                ages.append(float(row["target_age"]))
    return {"final": float(np.mean([r for s, r in curve.items() if s >= final - window])),
            "whole_run": float(np.mean(list(curve.values()))),
            "target_age": float(np.mean(ages)) if ages else float("nan")}


def summary(values: list[float]) -> str:
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return "–"
    std = np.std(finite, ddof=1) if len(finite) > 1 else float("nan")
    return f"{np.mean(finite):.1f} ± {std:.1f}"


def _number(value: float) -> str:
    return "–" if math.isnan(value) else f"{value:.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pair", nargs=2, action="append", required=True, metavar=("BEFORE", "AFTER"))
    parser.add_argument("--window", type=int, default=500)
    args = parser.parse_args()
    rows = []
    for before_dir, after_dir in args.pair:
        before, after = runs_of(Path(before_dir)), runs_of(Path(after_dir))
        for key in sorted(set(before) & set(after)):
            seeds = sorted(set(before[key]) & set(after[key]))
            b = [run_values(before[key][s], args.window) for s in seeds]
            a = [run_values(after[key][s], args.window) for s in seeds]
            for metric in METRICS:
                x, y = [v[metric] for v in b], [v[metric] for v in a]
                testable = not any(math.isnan(v) for v in x + y)
                rows.append({"grid": Path(after_dir).name, "variant": key[0], "env": key[1], "metric": metric,
                             "seeds": seeds, "before": x, "after": y,
                             "difference": float(np.mean(y) - np.mean(x)) if testable else float("nan"),
                             "cohens_d": cohens_d(x, y) if testable else float("nan"),
                             "p": permutation_p_value(x, y, two_sided=True) if testable else float("nan"),
                             "smallest_possible_p": smallest_p_value(len(x), len(y))})
    for row, adjusted in zip(rows, holm([r["p"] for r in rows])):
        row["p_holm"] = adjusted
    print("| grid | variant | metric | seeds | before | after | difference | d | p (two-sided) | p (Holm) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['grid']} | {r['variant']} | {r['metric']} | {len(r['seeds'])} | "
              f"{summary(r['before'])} | {summary(r['after'])} | {r['difference']:+.1f} | "
              f"{_number(r['cohens_d'])} | {_number(r['p'])} | {_number(r['p_holm'])} |")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
