"""The fair LunarLander comparison's analysis, as its preregistration fixes it
(docs/results/lunarlander-fair/preregistration.md): per run the primary metric (final 10 %: the
mean of the greedy evaluations at training steps >= 90 % of the run), the whole-run mean, the
final policy's 100-episode mean (solved_check.json) and the paper's window (the final 500 steps);
per variant mean and std across seeds (ddof 1); two-sided permutation tests of the three metrics,
Holm-corrected over the three; the solved fractions with Clopper-Pearson intervals and Fisher's
exact test (reported, not a fourth claim); each run's data budget.

    .venv/bin/python -m muzero_research.scripts.fair_comparison GRID_OUT [--base muzero] [--other lg-lc]

Writes GRID_OUT/comparison.csv (one row per run) and GRID_OUT/comparison.md (the tables), and
prints one JSON object. Every file is read through run_files (from the run folders, or from the
grid's runs.tar.xz once archived)."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import yaml

from muzero_research.experiments import run_files
from muzero_research.experiments.layout import read_curve
from muzero_research.scripts.solved_table import CHECK_FILE, SOLVED_AT, run_folder
from muzero_research.statistics import (
    bootstrap_difference_interval,
    clopper_pearson,
    fisher_exact_p,
    holm,
    permutation_p_value,
    sample_std,
)

FINAL_SHARE = 0.9  # final 10 %: evaluations at steps >= 90 % of the run's training steps
PAPER_WINDOW = 500  # the paper's table: the final 500 training steps
METRICS = {"final_10pct": "final 10 % (primary)", "whole_run": "whole run",
           "episodes_100": "final policy, 100 episodes"}


@dataclass(frozen=True)
class RunRow:
    variant: str
    seed: int
    final_10pct: float
    whole_run: float
    final_500: float
    episodes_100: float
    landed: int
    crashed: int
    timed_out: int
    solved: int
    decisions: int  # the agent's environment steps (metrics.csv env_steps at the end)
    frames: int  # decisions x action_repeat
    samples_per_update: int  # batch size


def run_row(variant: str, seed: int, folder: Path) -> RunRow:
    config = yaml.safe_load(run_files.read_text(folder / "config.yaml"))
    curve = read_curve(folder / "eval.csv")
    steps = int(config["training_steps"])
    if max(curve) != steps:
        raise ValueError(f"{folder}: eval.csv ends at step {max(curve)}, not {steps}: unfinished")
    check = json.loads(run_files.read_text(folder / CHECK_FILE))
    decisions = int(float(run_files.last_field(folder / "metrics.csv", "env_steps") or 0))
    episodes = float(check["mean_return"])
    return RunRow(
        variant, seed,
        final_10pct=float(np.mean([r for s, r in curve.items() if s >= FINAL_SHARE * steps])),
        whole_run=float(np.mean(list(curve.values()))),
        final_500=float(np.mean([r for s, r in curve.items() if s >= steps - PAPER_WINDOW])),
        episodes_100=episodes, landed=int(check["landed"]["count"]), crashed=int(check["crashed"]["count"]),
        timed_out=int(check["timed_out"]["count"]), solved=int(episodes >= SOLVED_AT),
        decisions=decisions, frames=decisions * int(config.get("action_repeat", 1)),
        samples_per_update=int(config["batch_size"]))


def collect(grid_out: Path) -> list[RunRow]:
    plan = yaml.safe_load((grid_out / "experiment.yaml").read_text())
    return [run_row(r["variant"], int(r["seed"]), run_folder(grid_out, r["run_dir"])) for r in plan["runs"]]


def compare(rows: list[RunRow], base: str, other: str) -> dict[str, object]:
    by = {v: sorted((r for r in rows if r.variant == v), key=lambda r: r.seed) for v in (base, other)}
    if [r.seed for r in by[base]] != [r.seed for r in by[other]] or not by[base]:
        raise ValueError(f"{base} and {other} must have the same seeds: "
                         f"{[r.seed for r in by[base]]} against {[r.seed for r in by[other]]}")
    tests = {}
    for key in METRICS:
        a, b = [getattr(r, key) for r in by[base]], [getattr(r, key) for r in by[other]]
        tests[key] = {"base_mean": float(np.mean(a)), "base_std": sample_std(a),
                      "other_mean": float(np.mean(b)), "other_std": sample_std(b),
                      "difference": float(np.mean(b) - np.mean(a)),
                      "difference_95": bootstrap_difference_interval(a, b),
                      "p": permutation_p_value(a, b, draws=20000, two_sided=True)}
    for key, adjusted in zip(METRICS, holm([t["p"] for t in tests.values()]), strict=True):
        tests[key]["p_holm"] = adjusted
        tests[key]["established"] = adjusted < 0.05
    solved = {}
    for v in (base, other):
        k, n = sum(r.solved for r in by[v]), len(by[v])
        solved[v] = {"solved": k, "seeds": n, "interval_95": clopper_pearson(k, n)}
    paper = {v: {"mean": float(np.mean([r.final_500 for r in by[v]])),
                 "std": sample_std([r.final_500 for r in by[v]])} for v in (base, other)}
    budget = {v: {"decisions": [min(r.decisions for r in by[v]), max(r.decisions for r in by[v])],
                  "frames": [min(r.frames for r in by[v]), max(r.frames for r in by[v])],
                  "samples_per_update": sorted({r.samples_per_update for r in by[v]})} for v in (base, other)}
    return {"base": base, "other": other, "seeds": [r.seed for r in by[base]], "tests": tests,
            "solved": solved, "fisher_p": fisher_exact_p(solved[other]["solved"], solved[other]["seeds"],
                                                         solved[base]["solved"], solved[base]["seeds"]),
            "final_500": paper, "budget": budget}


def markdown(rows: list[RunRow], result: dict, labels: dict[str, str]) -> str:
    base, other = result["base"], result["other"]
    lines = ["| variant | seed | final 10 % | whole run | final 500 | 100 episodes | landed / crashed / "
             "timed out | solved | decisions | frames | samples per update |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sorted(rows, key=lambda r: (r.variant != base, r.seed)):
        lines.append(f"| {labels.get(r.variant, r.variant)} | {r.seed} | {r.final_10pct:.1f} | "
                     f"{r.whole_run:.1f} | {r.final_500:.1f} | {r.episodes_100:.1f} | "
                     f"{r.landed} / {r.crashed} / {r.timed_out} | {'yes' if r.solved else 'no'} | "
                     f"{r.decisions:,} | {r.frames:,} | {r.samples_per_update} |")
    n = len(result["seeds"])
    lines += ["", f"| metric ({n} seeds each) | {labels.get(base, base)}: mean (std) | "
              f"{labels.get(other, other)}: mean (std) | difference [95 % bootstrap] | p (two-sided) | "
              "p (Holm, 3) | |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for key, name in METRICS.items():
        t = result["tests"][key]
        low, high = t["difference_95"]
        verdict = "established" if t["established"] else f"not established with {n} seeds"
        lines.append(f"| {name} | {t['base_mean']:.1f} ({t['base_std']:.1f}) | {t['other_mean']:.1f} "
                     f"({t['other_std']:.1f}) | {t['difference']:+.1f} [{low:+.1f}, {high:+.1f}] | "
                     f"{t['p']:.3f} | {t['p_holm']:.3f} | {verdict} |")
    s = result["solved"]
    lines += ["", "| solved (100-episode mean >= 200) | seeds | 95 % Clopper-Pearson |",
              "| --- | --- | --- |"]
    for v in (base, other):
        low, high = s[v]["interval_95"]
        lines.append(f"| {labels.get(v, v)} | {s[v]['solved']} of {s[v]['seeds']} | "
                     f"[{low:.2f}, {high:.2f}] |")
    lines.append(f"\nFisher's exact test of the solved fractions, two-sided: p = {result['fisher_p']:.3f} "
                 "(reported, not a fourth claim).")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("grid_out", type=Path, help="a `muzero experiment --out` folder")
    parser.add_argument("--base", default="muzero", help="the variant compared against (default muzero)")
    parser.add_argument("--other", default="lg-lc", help="the variant compared (default lg-lc)")
    args = parser.parse_args(argv)
    try:
        rows = collect(args.grid_out)
        result = compare(rows, args.base, args.other)
    except (ValueError, FileNotFoundError) as exc:
        print(f"fair_comparison: {exc}", file=sys.stderr)
        return 2
    plan = yaml.safe_load((args.grid_out / "experiment.yaml").read_text())
    labels = {r["variant"]: r.get("label", r["variant"]) for r in plan["runs"]}
    with open(args.grid_out / "comparison.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(asdict(rows[0])))
        writer.writeheader()
        writer.writerows(asdict(r) for r in sorted(rows, key=lambda r: (r.variant, r.seed)))
    (args.grid_out / "comparison.md").write_text(
        f"Made by `python -m muzero_research.scripts.fair_comparison {args.grid_out}`.\n\n"
        + markdown(rows, result, labels))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
