"""Before and after, seed by seed: the same variants and seeds of two experiment folders (as
`muzero experiment --out` writes them), e.g. a grid rerun on changed code against the committed
one. Prints a markdown table and one JSON object.

    .venv/bin/python muzero_research/scripts/compare_grids.py \\
        --pair docs/results/experiments/paper-lunarlander docs/results/experiments/paper-lunarlander-fixed \\
        --pair BEFORE2 AFTER2 [--window 500]
    .venv/bin/python -m muzero_research.scripts.compare_grids \\
        --ablation docs/results/lunarlander-solved/ablation.yaml

With --ablation, the runs are named in a YAML file instead of grids (screens made by `muzero
train`): rows of a setting and its run folder per seed, each row compared with the row it
changes (`against`) on the seeds both have; the table is one line per row.

Per variant and metric: mean ± std over seeds (std with ddof=1), the difference of means,
Cohen's d, a two-sided exact permutation test of the seed values, and Holm's correction over
every test of the invocation. Metrics: the mean evaluation reward over the final `window`
training steps (the paper's table), over the whole run (how fast it learned), and the mean age in
training steps of the targets the learner sampled (metrics.csv's target_age; absent before it was
recorded). An archived grid's metrics.csv is read from its runs.tar.xz
(muzero_research/experiments/run_files.py)."""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from muzero_research.experiments import run_files
from muzero_research.experiments.layout import read_curve
from muzero_research.statistics import cohens_d, holm, permutation_p_value, smallest_p_value

METRICS = ("final", "whole_run", "target_age")


def runs_of(out: Path) -> dict[tuple[str, str], dict[int, Path]]:
    """(variant, env) -> seed -> run folder, finished runs only: from the grid's status.csv, or
    where that is not committed from experiment.yaml's runs whose eval.csv reaches their
    config's last training step."""
    found: dict[tuple[str, str], dict[int, Path]] = {}
    if not (out / "status.csv").is_file():
        for run in yaml.safe_load((out / "experiment.yaml").read_text())["runs"]:
            folder = Path(run["run_dir"])
            config = yaml.safe_load((folder / "config.yaml").read_text())
            curve = read_curve(folder / "eval.csv") if (folder / "eval.csv").is_file() else {}
            if curve and max(curve) >= int(config["training_steps"]):
                found.setdefault((run["variant"], config["env_id"]), {})[int(run["seed"])] = folder
        return found
    with open(out / "status.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["status"] == "finished":
                found.setdefault((row["variant"], row["env"]), {})[int(row["seed"])] = Path(row["run_dir"])
    return found


def final_mean(curve: dict[int, float], window: int) -> float:
    """A curve's mean evaluation over its final `window` training steps (ends included)."""
    final = max(curve)
    return float(np.mean([r for s, r in curve.items() if s >= final - window]))


def run_values(run: Path, window: int) -> dict[str, float]:
    curve = read_curve(run / "eval.csv")
    ages: list[float] = []
    with run_files.open_text(run / "metrics.csv") as f:  # in the run folder or its grid's archive
        for row in csv.DictReader(f):
            if row.get("target_age") not in (None, ""):
                ages.append(float(row["target_age"]))
    return {"final": final_mean(curve, window),
            "whole_run": float(np.mean(list(curve.values()))),
            "target_age": float(np.mean(ages)) if ages else float("nan")}


def summary(values: list[float]) -> str:
    finite = [v for v in values if not math.isnan(v)]
    if not finite:
        return "–"
    std = np.std(finite, ddof=1) if len(finite) > 1 else float("nan")
    return f"{np.mean(finite):.1f} ± {std:.1f}"


def read_ablation(path: Path) -> tuple[int, list[dict[str, Any]]]:
    """The ablation file: `window` (training steps of the final window) and `rows`, each with
    `name`, `change`, `runs` (seed -> run folder, relative to the file) and optionally `against`
    (an earlier row's name). Anything else is refused, naming it."""
    spec = yaml.safe_load(path.read_text())
    unknown = set(spec) - {"window", "rows"}
    if unknown or not {"window", "rows"} <= set(spec):
        raise SystemExit(f"{path}: needs exactly the keys window and rows, has {sorted(spec)}")
    names: set[str] = set()
    rows = []
    for row in spec["rows"]:
        extra = set(row) - {"name", "change", "runs", "against"}
        missing_keys = {"name", "change", "runs"} - set(row)
        if extra or missing_keys:
            raise SystemExit(f"{path}: row {row.get('name')!r}: unknown keys {sorted(extra)}, "
                             f"missing keys {sorted(missing_keys)}")
        if row["name"] in names:
            raise SystemExit(f"{path}: two rows are named {row['name']!r}")
        if row.get("against") is not None and row["against"] not in names:
            raise SystemExit(f"{path}: row {row['name']!r} is against {row['against']!r}, "
                             "which is not an earlier row")
        runs = {int(seed): path.parent / folder for seed, folder in row["runs"].items()}
        missing = [str(run) for run in runs.values() if not run_files.exists(run / "eval.csv")]
        if missing:
            raise SystemExit(f"{path}: row {row['name']!r}: no eval.csv in {missing}")
        names.add(row["name"])
        rows.append({**row, "runs": runs})
    return int(spec["window"]), rows


def ablation(path: Path) -> None:
    window, spec = read_ablation(path)
    # only the final window: run_values would also read every run's metrics.csv for target ages
    finals = {row["name"]: {seed: final_mean(read_curve(run / "eval.csv"), window)
                            for seed, run in row["runs"].items()} for row in spec}
    rows = []
    for row in spec:
        mine = finals[row["name"]]
        out: dict[str, Any] = {"name": row["name"], "change": row["change"], "against": row.get("against"),
                               "final": mine, "difference": float("nan"), "p": float("nan")}
        if row.get("against"):
            base = finals[row["against"]]
            seeds = sorted(set(mine) & set(base))
            x, y = [base[s] for s in seeds], [mine[s] for s in seeds]
            out.update(paired_seeds=seeds, paired_differences=[b - a for a, b in zip(x, y)],
                       difference=float(np.mean(y) - np.mean(x)),
                       p=permutation_p_value(x, y, two_sided=True) if len(seeds) > 1 else float("nan"),
                       smallest_possible_p=smallest_p_value(len(x), len(y)))
        rows.append(out)
    for row, adjusted in zip(rows, holm([r["p"] for r in rows])):
        row["p_holm"] = adjusted
    print(f"| setting | change | final {window} steps per seed | mean ± std | against | "
          "difference (same seeds) | p (two-sided) | smallest p possible | p (Holm) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        per_seed = ", ".join(f"{v:.1f}" for _, v in sorted(r["final"].items()))
        against = r["against"] or "–"
        difference = ("–" if math.isnan(r["difference"])
                      else f"{r['difference']:+.1f} ({len(r['paired_seeds'])})")
        values = list(r["final"].values())
        spread = summary(values) if len(values) > 1 else "(1 seed)"
        print(f"| {r['name']} | {r['change']} | {per_seed} | {spread} | {against} | {difference} | "
              f"{_number(r['p'])} | {_number(r.get('smallest_possible_p', float('nan')))} | "
              f"{_number(r['p_holm'])} |")
    print(json.dumps(rows, default=str))


def _number(value: float) -> str:
    return "–" if math.isnan(value) else f"{value:.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pair", nargs=2, action="append", default=[], metavar=("BEFORE", "AFTER"))
    parser.add_argument("--ablation", type=Path, help="a YAML file of screened settings (see above)")
    parser.add_argument("--window", type=int, default=500)
    args = parser.parse_args()
    if bool(args.pair) == bool(args.ablation):
        parser.error("give either --pair (one or more) or --ablation")
    if args.ablation:
        ablation(args.ablation)
        return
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
