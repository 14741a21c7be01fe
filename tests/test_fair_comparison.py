"""muzero_research/scripts/fair_comparison.py on a made-up grid whose numbers are known: the
preregistered windows, the per-variant statistics (ddof 1), Holm over the three tests, the solved
fractions and the data budget; an unfinished run is refused by name."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from muzero_research.experiments.layout import write_curve
from muzero_research.statistics import holm, permutation_p_value

REPO = Path(__file__).resolve().parents[1]
SEEDS = [1, 2, 3, 4]


def make_run(folder: Path, level: float, episodes_mean: float, steps: int = 1000) -> None:
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump({"training_steps": steps, "action_repeat": 4,
                                                        "batch_size": 256}))
    # rewards: -100 until step 800, then `level` (the final 10 % is steps 900 and 1000)
    write_curve(folder / "eval.csv", {s: (level if s >= 800 else -100.0) for s in range(0, steps + 1, 100)})
    (folder / "metrics.csv").write_text("step,env_steps\n10,500\n1000,12345\n")
    (folder / "solved_check.json").write_text(json.dumps({
        "episodes": 100, "mean_return": episodes_mean, "landed": {"count": 90},
        "crashed": {"count": 8}, "timed_out": {"count": 2}}))


def make_grid(root: Path) -> dict[str, list[float]]:
    levels = {"muzero": [150.0, 160.0, 170.0, 180.0], "lg-lc": [210.0, 220.0, 230.0, 240.0]}
    plan = {"runs": []}
    for variant, group in (("muzero", "default"), ("lg-lc", "hybrid")):
        for seed, level in zip(SEEDS, levels[variant]):
            rel = f"runs/{group}/LunarLander-v3/lr0.0/seed{seed}"
            make_run(root / rel, level, level + 5.0)
            plan["runs"].append({"variant": variant, "label": variant.upper(), "seed": seed,
                                 "run_dir": f"docs/results/x/{rel}"})
    (root / "experiment.yaml").write_text(yaml.safe_dump(plan))
    return levels


def run_script(root: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "muzero_research.scripts.fair_comparison", str(root)],
                          capture_output=True, text=True, cwd=REPO, timeout=120)


def test_the_preregistered_statistics_of_a_known_grid(tmp_path: Path) -> None:
    levels = make_grid(tmp_path)
    done = run_script(tmp_path)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    final = result["tests"]["final_10pct"]
    assert final["base_mean"] == pytest.approx(165.0) and final["other_mean"] == pytest.approx(225.0)
    assert final["base_std"] == pytest.approx(np.std(levels["muzero"], ddof=1))
    assert final["difference"] == pytest.approx(60.0)
    # 4 vs 4 fully separated: the smallest two-sided p of 70 splits
    assert final["p"] == pytest.approx(2 / 70)
    whole = result["tests"]["whole_run"]  # 8 evaluations at -100, 3 at the level
    assert whole["base_mean"] == pytest.approx((8 * -100 + 3 * 165.0) / 11)
    ps = [result["tests"][k]["p"] for k in ("final_10pct", "whole_run", "episodes_100")]
    assert [result["tests"][k]["p_holm"] for k in ("final_10pct", "whole_run", "episodes_100")] == \
        pytest.approx(holm(ps))
    assert ps[2] == pytest.approx(permutation_p_value([155.0, 165.0, 175.0, 185.0],
                                                      [215.0, 225.0, 235.0, 245.0], two_sided=True))
    assert result["tests"]["final_10pct"]["established"] is (holm(ps)[0] < 0.05)
    # solved: the 100-episode means 155-185 (none) against 215-245 (all four)
    assert result["solved"]["muzero"]["solved"] == 0 and result["solved"]["lg-lc"]["solved"] == 4
    assert result["fisher_p"] == pytest.approx(2 / 70)
    assert result["budget"]["muzero"] == {"decisions": [12345, 12345], "frames": [49380, 49380],
                                          "samples_per_update": [256]}
    with open(tmp_path / "comparison.csv") as f:
        table = list(csv.DictReader(f))
    # the paper's window, steps >= 500: three evaluations at -100, three at the level
    assert len(table) == 8 and {r["final_500"] for r in table if r["variant"] == "muzero"} == \
        {"25.0", "30.0", "35.0", "40.0"}
    text = (tmp_path / "comparison.md").read_text()
    assert "| MUZERO | 1 | 150.0 |" in text and "not established with 4 seeds" in text


def test_an_unfinished_run_is_refused_by_name(tmp_path: Path) -> None:
    make_grid(tmp_path)
    unfinished = tmp_path / "runs/hybrid/LunarLander-v3/lr0.0/seed3"
    write_curve(unfinished / "eval.csv", {0: -100.0, 500: 20.0})
    done = run_script(tmp_path)
    assert done.returncode == 2 and "seed3" in done.stderr and "unfinished" in done.stderr, done.stderr
