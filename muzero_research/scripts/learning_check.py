"""Learning check for CartPole: `muzero train cartpole` for each variant and seed, one after the
other (each run uses both cores), then one JSON object: per run, the mean greedy evaluation
reward over the last 10% of training steps, the first evaluation that reached 500 (training
step and wall seconds since the run started) and the run's wall time.

    .venv/bin/python muzero_research/scripts/learning_check.py --seeds 0 1 2 --out runs/learning-check
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

from muzero_research.experiments import run_files

VARIANTS = {"muzero": [], "lg+lc": ["--set", "reconstruction_weight=1", "--set", "consistency_weight=1"]}


def summarise(run: Path, steps: int) -> dict[str, object]:
    with run_files.open_text(run / "eval_details.csv") as f:  # in the folder or an archive
        rows = list(csv.DictReader(f))
    last = [float(r["mean"]) for r in rows if int(r["training_step"]) >= 0.9 * steps]
    first = next((r for r in rows if float(r["mean"]) >= 500), None)
    return {"last_10pct_mean_reward": round(sum(last) / len(last), 1), "last_10pct_evaluations": len(last),
            "first_500": None if first is None else {"training_step": int(first["training_step"]),
                                                      "wall_s": float(first["wall_s"])}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--out", default="runs/learning-check")
    args = parser.parse_args()
    results = {}
    for variant in args.variants:
        for seed in args.seeds:
            run = Path(args.out) / f"{variant}-seed{seed}"
            started = time.perf_counter()
            subprocess.run([sys.executable, "-m", "muzero_cli.main", "train", "cartpole", "--quiet",
                            "--steps", str(args.steps), "--seed", str(seed), "--out", str(run),
                            *VARIANTS[variant]], check=True, stdout=subprocess.DEVNULL)
            results[f"{variant}/seed{seed}"] = {**summarise(run, args.steps),
                                                "process_wall_s": round(time.perf_counter() - started, 1)}
            print(json.dumps({f"{variant}/seed{seed}": results[f"{variant}/seed{seed}"]}), file=sys.stderr)
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
