"""`muzero experiment`, `muzero report` and `muzero diagnose` on a 2-variant x 2-seed grid of tiny
CartPole runs: the paper's results layout, the table and figures, resuming, and the unroll
diagnostics."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
import yaml
from cli_helpers import muzero, rows

from muzero_cli.main import main
from muzero_cli.run_info import RUN_INFO_KEY, code_commit
from muzero_core.config import ConfigError
from muzero_research.experiments.grid import read_grid, resolve_runs
from muzero_research.experiments.layout import read_curve, write_curve
from muzero_research.report_command import parse_thresholds, permutation_p_value, write_report

TINY = {"num_simulations": 8, "batch_size": 16, "num_envs": 4, "min_replay_positions": 64,
        "eval_interval": 10, "eval_episodes": 2, "checkpoint_interval": 10, "unroll_steps": 3,
        "td_steps": 5, "max_episode_steps": 60, "training_steps": 20, "reference_eval_interval": 5}
GRID = """name: tiny
base: cartpole
seeds: 2
set: {tiny}
variants:
  - {{name: muzero, label: MuZero, group: default, weight: 0.0}}
  - name: lg-lc
    label: l^g + l^c
    group: hybrid
    weight: 1.0
    set: {{reconstruction_weight: 1.0, consistency_weight: 1.0}}
"""
PNG = b"\x89PNG\r\n\x1a\n"


def run_dir(out: Path, group: str, tag: str, seed: int) -> Path:
    return out / "runs" / group / "CartPole-v1" / f"lr{tag}" / f"seed{seed}"


@pytest.fixture(scope="module")
def grid(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict]:
    folder = tmp_path_factory.mktemp("grid")
    grid_file = folder / "tiny.yaml"
    grid_file.write_text(GRID.format(tiny=json.dumps(TINY)))
    out = folder / "out"
    done = muzero("experiment", str(grid_file), "--out", str(out), "--jobs", "2", "--quiet")
    assert done.returncode == 0, done.stdout + done.stderr
    return grid_file, out, json.loads(done.stdout.strip().splitlines()[-1])


def test_paper_presets_expand_to_the_papers_grid(tmp_path: Path) -> None:
    grid, _ = read_grid("paper-cartpole")
    specs = resolve_runs(grid, tmp_path, [])
    assert len(specs) == 8 * 5 and sorted({s.seed for s in specs}) == [0, 1, 2, 3, 4]
    places = {(s.variant.group, s.variant.tag) for s in specs}
    assert places == {("default", "0.0"), ("reconstruction", "0.5"), ("reconstruction", "1.0"),
                      ("consistency", "0.5"), ("consistency", "1.0"), ("hybrid", "0.5"),
                      ("hybrid", "1.0"), ("pretrained", "1.0")}
    pre = next(s for s in specs if s.variant.group == "pretrained")
    assert (pre.config.pretrain_steps, pre.config.reconstruction_weight,
            pre.config.consistency_weight, pre.config.training_steps) == (5000, 1.0, 1.0, 10000)
    half = next(s for s in specs if s.variant.name == "half-lg-half-lc")
    assert (half.config.reconstruction_weight, half.config.consistency_weight) == (0.5, 0.5)
    assert pre.run_dir == tmp_path / "pretrained" / "CartPole-v1" / "lr1.0" / f"seed{pre.seed}"
    assert specs[0].seed == 0 and specs[7].seed == 0 and specs[8].seed == 1  # seed-major

    lunar, _ = read_grid("paper-lunarlander")
    specs = resolve_runs(lunar, tmp_path, ["num_envs=8"], steps=100, seeds=2)
    assert len(specs) == 5 * 2
    assert {s.env for s in specs} == {"LunarLander-v3"}
    assert all(s.config.training_steps == 100 and s.config.num_envs == 8 for s in specs)

    limited, _ = read_grid("paper-cartpole-sample-limited")
    specs = resolve_runs(limited, tmp_path, [])
    assert len(specs) == 4 * 5
    assert all((s.config.train_steps_per_env_step, s.config.num_envs, s.config.training_steps)
               == (1.5, 1, 10000) for s in specs)

    budget, _ = read_grid("paper-cartpole-reference-budget")
    specs = resolve_runs(budget, tmp_path, [])
    assert len(specs) == 8 * 10
    assert {(s.variant.group, s.variant.tag) for s in specs} == places
    assert all((s.config.train_steps_per_env_step, s.config.num_envs, s.config.reference_eval_interval)
               == (1.5, 1, 100) for s in specs)


def test_the_reference_protocol_gets_its_own_results_and_report(grid: tuple[Path, Path, dict]) -> None:
    _, out, summary = grid
    reference = out / "results-reference"
    assert summary["results"] == [str(out / "results"), str(reference)]
    assert summary["report"] == [str(out / "results" / "report.md"), str(reference / "report.md")]
    for group, tag in (("default", "0.0"), ("hybrid", "1.0")):
        for seed in (0, 1):
            own = read_curve(run_dir(out, group, tag, seed) / "eval_reference.csv")
            assert list(own) == [0, 5, 10, 15, 20]  # one test episode every 5 training steps
            assert read_curve(reference / group / "CartPole-v1" / f"lr{tag}" / f"seed{seed}.csv") == own
            assert all(1 <= reward <= 60 for reward in own.values())  # a single episode's return
    assert "reference code's protocol" in (reference / "report.md").read_text()
    assert "mean of a few greedy episodes" in (out / "results" / "report.md").read_text()


def test_sweeps_and_bad_grids(tmp_path: Path) -> None:
    path = tmp_path / "sweep.yaml"
    path.write_text("base: cartpole\nseeds: [3]\nsweep: {reconstruction_weight: [0.25, 2]}\n")
    grid, _ = read_grid(str(path))
    specs = resolve_runs(grid, tmp_path, [])
    assert [(s.variant.group, s.variant.tag, s.config.reconstruction_weight, s.seed) for s in specs] \
        == [("reconstruction_weight", "0.25", 0.25, 3), ("reconstruction_weight", "2.0", 2.0, 3)]

    path.write_text("base: cartpole\nvariants:\n  - {name: x, set: {consistency_wieght: 1}}\n")
    grid, _ = read_grid(str(path))
    with pytest.raises(ConfigError, match="variant 'x': unknown config key 'consistency_wieght'"):
        resolve_runs(grid, tmp_path, [])
    path.write_text("base: cartpole\nvariants:\n  - {name: a, group: g}\n  - {name: b, group: g}\n")
    with pytest.raises(ConfigError, match="share the group and weight"):
        read_grid(str(path))


def test_grid_writes_the_papers_layout_table_and_figures(grid: tuple[Path, Path, dict]) -> None:
    _, out, summary = grid
    assert summary["finished"] == 4 and summary["failed"] == [] and summary["skipped"] == 0
    results = out / "results"
    for group, tag in (("default", "0.0"), ("hybrid", "1.0")):
        mean_file = results / group / "CartPole-v1" / f"lr{tag}.csv"
        assert mean_file.read_text().splitlines()[0] == "training_step,reward"
        seeds = [read_curve(mean_file.with_suffix("") / f"seed{s}.csv") for s in (0, 1)]
        assert all(list(c) == [0, 10, 20] for c in seeds)
        assert seeds[0] == read_curve(run_dir(out, group, tag, 0) / "eval.csv")
        mean = read_curve(mean_file)
        assert mean == pytest.approx({s: (seeds[0][s] + seeds[1][s]) / 2 for s in (0, 10, 20)})
    assert [r["status"] for r in rows(out / "status.csv")] == ["finished"] * 4

    table = {r["variant"]: r for r in rows(results / "table.csv")}
    assert set(table) == {"MuZero", "l^g + l^c"} and table["MuZero"]["seeds"] == "2"
    report = (results / "report.md").read_text()
    assert "| MuZero |" in report and "| l<sup>g</sup> + l<sup>c</sup> |" in report
    assert (results / "figures" / "hybrid.png").read_bytes()[:8] == PNG
    assert "(figures/hybrid.png)" in report
    for name in ("reconstruction", "consistency", "pretrained"):  # no runs of theirs in this grid
        assert not (results / "figures" / f"{name}.png").exists()
        assert f"(figures/{name}.png)" not in report


def test_status_lists_each_runs_state_and_the_summary(grid: tuple[Path, Path, dict]) -> None:
    grid_file, out, _ = grid
    done = muzero("experiment", str(grid_file), "--out", str(out), "--seeds", "3", "--status")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[-1] == "4 done, 0 running, 2 queued, 0 unfinished"
    states = dict(line.rsplit(": ", 1) for line in lines[:-1])
    assert states == {f"{g}/CartPole-v1/lr{t} seed {s}": ("done" if s < 2 else "queued")
                      for g, t in (("default", "0.0"), ("hybrid", "1.0")) for s in range(3)}
    assert not run_dir(out, "default", "0.0", 2).exists()  # --status starts nothing


def test_the_report_names_the_code_that_made_its_runs(grid: tuple[Path, Path, dict], tmp_path: Path) -> None:
    _, out, _ = grid
    commit = code_commit()
    variant_file = out / "results" / "hybrid" / "CartPole-v1" / "lr1.0" / "variant.yaml"
    variant = yaml.safe_load(variant_file.read_text())
    assert [r["commit"] for r in variant["runs"]] == [commit, commit]
    assert f"| {commit} | 4 |" in (out / "results" / "report.md").read_text()
    # a run made before runs recorded their commit says so
    old = tmp_path / "old-run"
    shutil.copytree(run_dir(out, "default", "0.0", 0), old)
    config = yaml.safe_load((old / "config.yaml").read_text())
    del config[RUN_INFO_KEY]
    (old / "config.yaml").write_text(yaml.safe_dump(config))
    report = write_report([old], tmp_path / "report").read_text()
    assert "| not recorded | 1 |" in report and commit not in report


def test_the_report_gives_each_variants_data_budget(grid: tuple[Path, Path, dict]) -> None:
    _, out, _ = grid
    variant = yaml.safe_load((out / "results" / "default" / "CartPole-v1" / "lr0.0" /
                              "variant.yaml").read_text())
    decisions = [int(rows(Path(r["run_dir"]) / "metrics.csv")[-1]["env_steps"]) for r in variant["runs"]]
    mean = sum(decisions) / len(decisions)
    report = (out / "results" / "report.md").read_text()
    # CartPole: no action repeat, so frames = decisions; batch 16; 20 training steps
    assert (f"| MuZero | CartPole-v1 | 2 | 20 | {mean:,.0f} | {mean:,.0f} | 16 | {mean / 20:.2f} |"
            in report), report[report.find("## Data budget"):]


def test_a_grid_run_in_parts_keeps_every_parts_runs_in_its_status_and_plan(
        grid: tuple[Path, Path, dict], tmp_path: Path) -> None:
    grid_file, out, _ = grid
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    # the runs' folders stay under `out` (run_dir is resolved from --out), so point them at the copy
    for name in ("status.csv", "experiment.yaml"):
        (copy / name).write_text((copy / name).read_text().replace(str(out), str(copy)))
    before = {r["run_dir"]: r["status"] for r in rows(copy / "status.csv")}
    assert len(before) == 4
    done = muzero("experiment", str(grid_file), "--out", str(copy), "--variants", "muzero",
                  "--seeds", "1", "--quiet", "--no-report")
    assert done.returncode == 0, done.stdout + done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1])["skipped"] == 1
    # the l^g + l^c rows, and MuZero's seed 1, are not this invocation's and are kept as they were
    assert {r["run_dir"]: r["status"] for r in rows(copy / "status.csv")} == before
    plan = yaml.safe_load((copy / "experiment.yaml").read_text())
    assert sorted(r["run_dir"] for r in plan["runs"]) == sorted(before)
    assert [i["variants"] for i in plan["invocations"]][-1] == "muzero"
    assert len(plan["invocations"]) >= 2
    # a damaged list of earlier runs is named, not silently replaced
    (copy / "experiment.yaml").write_text("runs: [unclosed\n")
    broken = muzero("experiment", str(grid_file), "--out", str(copy), "--quiet", "--no-report")
    assert broken.returncode != 0 and "experiment.yaml: not readable as YAML" in broken.stderr


@pytest.mark.slow  # a grid run three times
def test_rerun_skips_finished_runs_resumes_an_interrupted_one_and_survives_a_crash(
        grid: tuple[Path, Path, dict]) -> None:
    grid_file, out, _ = grid
    broken = run_dir(out, "hybrid", "1.0", 1)
    # as if stopped after its step-10 checkpoint
    for suffix in (".pt", ".npz"):
        (broken / "checkpoints" / f"step_20{suffix}").unlink()
    for name in ("eval.csv", "metrics.csv"):
        lines = (broken / name).read_text().splitlines()
        (broken / name).write_text("\n".join(lines[:-1]) + "\n")
    others = [run_dir(out, g, t, s) for g, t in (("default", "0.0"), ("hybrid", "1.0")) for s in (0, 1)]
    others.remove(broken)
    before = {d: (d / "train.log").stat().st_size for d in others}
    # the same grid plus a variant whose runs crash; with one job, seed 0's crash comes first
    crashing = grid_file.with_name("crashing.yaml")
    crash = "  - {name: crash, group: crash, set: {env_id: NoSuchEnv-v0}}\n"
    crashing.write_text(grid_file.read_text() + crash)

    done = muzero("experiment", str(crashing), "--out", str(out), "--jobs", "1", "--quiet")
    assert done.returncode == 1, done.stdout + done.stderr
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert (summary["skipped"], summary["finished"]) == (3, 1)
    assert summary["failed"] == ["crash/NoSuchEnv-v0/lr0.0 seed 0", "crash/NoSuchEnv-v0/lr0.0 seed 1"]
    assert "FAILED crash/NoSuchEnv-v0/lr0.0 seed 0" in done.stderr and "NoSuchEnv" in done.stderr
    assert "resumed at step 10" in (broken / "train.log").read_text()
    assert [int(r["training_step"]) for r in rows(broken / "eval.csv")] == [0, 10, 20]
    assert {d: (d / "train.log").stat().st_size for d in others} == before
    assert not (out / "results" / "crash").exists()

    again = muzero("experiment", str(grid_file), "--out", str(out), "--quiet")
    assert again.returncode == 0 and json.loads(again.stdout.strip().splitlines()[-1])["skipped"] == 4


def test_report_mean_and_std_match_a_hand_computation(tmp_path: Path) -> None:
    results = tmp_path / "results"
    folder = results / "default" / "CartPole-v1" / "lr0.0"
    write_curve(folder / "seed0.csv", {0: 10, 250: 20, 499: 1000, 500: 30, 750: 40, 1000: 50})
    write_curve(folder / "seed1.csv", {0: 0, 250: 100, 499: 1000, 500: 200, 750: 300, 1000: 400})
    write_curve(folder.parent / "lr0.0.csv", {0: 5, 250: 60, 499: 1000, 500: 115, 750: 170, 1000: 225})
    # a curve in the paper's own layout, without per-seed files
    write_curve(results / "hybrid" / "CartPole-v1" / "lr1.0.csv", {0: 1, 500: 2, 1000: 4})
    report = write_report(results, results, thresholds={"CartPole-v1": 35.0})

    pooled = [30, 40, 50, 200, 300, 400]  # training steps 500..1000 of both seeds
    mean = sum(pooled) / 6
    std = math.sqrt(sum((x - mean) ** 2 for x in pooled) / 5)  # ddof=1, as pandas and the paper
    assert (mean, round(std, 2)) == (170.0, 155.95)
    table = {r["variant"]: r for r in rows(results / "table.csv")}
    assert float(table["MuZero"]["mean"]) == pytest.approx(mean)
    assert float(table["MuZero"]["std"]) == pytest.approx(std)
    assert table["MuZero"]["values"] == "6" and table["MuZero"]["seeds"] == "2"
    assert float(table["MuZero"]["seed_mean_std"]) == pytest.approx(130.0 * math.sqrt(2))  # means 40, 300
    # two seeds: the bootstrap means are 40, 170 and 300 (1/4, 1/2, 1/4), so 95% spans [40, 300]
    interval = (float(table["MuZero"]["seed_mean_ci_low"]), float(table["MuZero"]["seed_mean_ci_high"]))
    assert interval == (40, 300)
    assert float(table["l^g + l^c"]["mean"]) == pytest.approx(3.0)
    assert "| MuZero | **170.00 ± 155.95** (2) [40.0, 300.0] |" in report.read_text()
    assert (results / "figures" / "hybrid.png").read_bytes()[:8] == PNG

    # learning speed: whole-curve means 1150/6 and 2000/6; the mark 35 first reached at 499 and 250
    speed = {r["variant"]: r for r in rows(results / "speed.csv")}
    seed_means = [1150 / 6, 2000 / 6]
    assert float(speed["MuZero"]["curve_mean"]) == pytest.approx(sum(seed_means) / 2)
    spread = abs(seed_means[1] - seed_means[0]) / math.sqrt(2)  # ddof=1
    assert float(speed["MuZero"]["curve_std"]) == pytest.approx(spread)
    assert float(speed["MuZero"]["median_first_step"]) == pytest.approx(374.5)
    assert (speed["MuZero"]["reached"], speed["l^g + l^c"]["reached"]) == ("2", "0")
    assert "| MuZero | 262.50 ± 100.17 | 374 (2/2) |" in report.read_text()
    assert "| l<sup>g</sup> + l<sup>c</sup> | 2.33 ± – | never (0/1) |" in report.read_text()

    # comparisons, by hand: final, [40, 300] against [3]: of the 3 splits, 3 itself (-167) and 300
    # (+278.5) are at least as far from 0: p = 2/3; whole run, [191.7, 333.3] against [2.33]: only
    # itself (-260.2): p = 1/3. Holm over the two: 1/3 * 2 = 2/3, then max(2/3, 2/3 * 1)
    compared = {r["metric"]: r for r in rows(results / "comparisons.csv")}
    assert float(compared["final"]["p"]) == pytest.approx(2 / 3)
    assert float(compared["whole run"]["p"]) == pytest.approx(1 / 3)
    assert [float(compared[m]["p_holm"]) for m in ("final", "whole run")] == pytest.approx([2 / 3, 2 / 3])
    verdict = "not established with 1 and 2 seeds (the smallest possible p is 0.667)"
    assert compared["final"]["verdict"] == verdict
    # by hand: 6 splits of [1, 2 | 3, 4]; only {3, 4} differs by >= the observed 2
    assert permutation_p_value([1.0, 2.0], [3.0, 4.0]) == pytest.approx(1 / 6)
    assert permutation_p_value([3.0, 4.0], [1.0, 2.0]) == pytest.approx(1.0)
    # C(24, 12) > 1000 splits: sampled
    assert permutation_p_value(list(range(12)), list(range(12, 24)), draws=1000) == pytest.approx(1 / 1001)
    assert 0.4 < permutation_p_value(list(range(12)), list(range(12)), draws=1000) < 0.7
    assert parse_thresholds(["LunarLander-v3=100"])["LunarLander-v3"] == 100.0
    with pytest.raises(ConfigError, match="ENV=REWARD"):
        parse_thresholds(["LunarLander-v3"])


def test_a_resumed_runs_repeated_step_keeps_its_last_value(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    path.write_text("training_step,reward\n0,9.0\n10,11.0\n20,12.0\n10,13.0\n")
    assert read_curve(path) == {0: 9.0, 10: 13.0, 20: 12.0}


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_diagnose_a_tiny_run(grid: tuple[Path, Path, dict], tmp_path: Path) -> None:
    _, out, _ = grid
    muzero_run = run_dir(out, "default", "0.0", 0)
    done = muzero("diagnose", str(muzero_run), "--samples", "200")
    assert done.returncode == 0, done.stderr
    diag = muzero_run / "diagnostics"
    table = rows(diag / "diagnostics.csv")
    assert [int(r["k"]) for r in table] == list(range(10))  # k = 0..3K, K = 3
    assert [int(r["trained"]) for r in table] == [1] * 4 + [0] * 6
    assert float(table[0]["consistency_l2"]) == 0.0 and float(table[0]["consistency_mse"]) == 0.0
    assert all(float(r["consistency_l2"]) > 0 for r in table[1:])
    assert all(float(r["value_mae"]) >= 0 for r in table) and table[0]["reward_mae"] == "nan"
    assert int(table[0]["count"]) == 200 >= int(table[-1]["count"]) > 0
    assert "## MuZero (1 run)" in (diag / "diagnostics.md").read_text()
    for name in ("consistency", "prediction", "reconstruction"):
        assert (diag / f"{name}.png").read_bytes()[:8] == PNG

    # several runs: averaged per label (the paper's name of the variant)
    both = [str(run_dir(out, g, t, s)) for g, t in (("default", "0.0"), ("hybrid", "1.0")) for s in (0, 1)]
    assert main(["diagnose", *both, "--out", str(tmp_path / "cmp"), "--samples", "100"]) == 0
    grouped = rows(tmp_path / "cmp" / "diagnostics.csv")
    assert {(r["label"], r["runs"]) for r in grouped} == {("MuZero", "2"), ("l^g + l^c", "2")}
    assert all(float(r["consistency_l2"]) == 0.0 for r in grouped if r["k"] == "0")
    # the comparisons, run by run: recomputed here from per_run.csv (two runs each: the smallest
    # two-sided p is 2/6, and Holm over the 4 tests)
    per_run = rows(tmp_path / "cmp" / "per_run.csv")
    def consistency_at_k(label: str) -> list[float]:
        return [float(r["consistency_l2"]) for r in per_run if r["label"] == label and r["k"] == "3"]
    p = permutation_p_value(consistency_at_k("MuZero"), consistency_at_k("l^g + l^c"), two_sided=True)
    text = (tmp_path / "cmp" / "diagnostics.md").read_text()
    assert "## Comparisons" in text and "corrected over the 4 tests" in text
    line = next(x for x in text.splitlines() if x.startswith("| l^g + l^c | consistency, k = 3 |"))
    assert line.split(" | ")[5] == f"{p:.3f}" and p >= 1 / 3


def test_diagnose_reuses_the_rows_of_a_run_whose_checkpoints_are_gone(
        grid: tuple[Path, Path, dict], tmp_path: Path) -> None:
    _, out, _ = grid
    runs = []
    for group, tag in (("default", "0.0"), ("hybrid", "1.0")):
        runs.append(tmp_path / group)
        shutil.copytree(run_dir(out, group, tag, 0), runs[-1])
    cmp = tmp_path / "cmp"
    args = ["diagnose", *map(str, runs), "--out", str(cmp), "--samples", "100"]
    assert main(args) == 0
    before = (cmp / "diagnostics.csv").read_text()
    per_run = rows(cmp / "per_run.csv")
    assert {r["step"] for r in per_run} == {"20"}

    shutil.rmtree(runs[0] / "checkpoints")  # as in a fresh checkout: checkpoints are not committed
    assert main(args) == 2  # without --reuse: the missing checkpoint is an error
    assert main([*args, "--reuse"]) == 0
    assert (cmp / "diagnostics.csv").read_text() == before
    assert rows(cmp / "per_run.csv") == per_run


def _committed_copy(out: Path, copy: Path) -> None:
    """The grid as a checkout holds it: no checkpoints, variant.yaml naming the copy's runs."""
    shutil.copytree(out, copy, ignore=shutil.ignore_patterns("checkpoints"))
    for meta in copy.glob("results*/*/*/lr*/variant.yaml"):
        meta.write_text(meta.read_text().replace(str(out), str(copy)))


def test_a_report_over_an_archived_grid_equals_the_report_before(grid: tuple[Path, Path, dict],
                                                                  tmp_path: Path) -> None:
    from muzero_research.experiments.archive import archive_grid, drop_seed_copies

    _, out, _ = grid
    copy = tmp_path / "grid"
    _committed_copy(out, copy)
    reports = {}
    for results in (copy / "results", copy / "results-reference"):
        reports[results] = write_report(results, tmp_path / "before" / results.name).read_text()
    archive_grid(copy)
    assert (copy / "runs.tar.xz").is_file() and not list(copy.rglob("metrics.csv"))
    for results, before in reports.items():
        deleted, kept = drop_seed_copies(results)
        # 2 variants x 2 seeds, then each variant's mean: the report computes it from the runs
        assert deleted == 4 + 2 and kept == [] and not list(results.rglob("seed*.csv"))
        assert not list(results.glob("*/*/lr*.csv"))
        after = write_report(results, tmp_path / "after" / results.name).read_text()
        assert after == before and "## Data budget" in after and "## Compute" in after


def test_experiment_on_an_archived_finished_grid_skips_its_runs(grid: tuple[Path, Path, dict],
                                                                tmp_path: Path) -> None:
    from muzero_research.experiments.archive import archive_grid, drop_seed_copies

    grid_file, out, _ = grid
    copy = tmp_path / "grid"
    _committed_copy(out, copy)
    variant = copy / "results" / "default" / "CartPole-v1" / "lr0.0" / "variant.yaml"
    before = yaml.safe_load(variant.read_text())
    archive_grid(copy)
    drop_seed_copies(copy / "results")
    again = muzero("experiment", str(grid_file), "--out", str(copy), "--quiet")
    assert again.returncode == 0, again.stdout + again.stderr
    summary = json.loads(again.stdout.strip().splitlines()[-1])
    assert (summary["skipped"], summary["finished"], summary["failed"]) == (4, 0, [])
    trained = [run_dir(copy, g, t, s) for g, t in (("default", "0.0"), ("hybrid", "1.0")) for s in (0, 1)]
    assert not any((d / "train.log").exists() for d in trained)  # nothing trained: logs still archived
    # the results it collects again read the archived eval_details.csv and metrics.csv
    assert yaml.safe_load(variant.read_text())["runs"] == before["runs"]
