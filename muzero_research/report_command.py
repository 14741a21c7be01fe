"""`muzero report RESULTS_DIR`: the paper's table and four figures from a results layout.

The table: for each variant and environment, the mean and standard deviation of the evaluation
rewards at training steps >= (final step - 500) of every seed, pooled over the seeds (the paper
pooled its test rewards over training steps 9,500-10,000 of all runs the same way); the std with
ddof=1, pandas' default, as the paper's table script took it; beside it a seed-level 95% bootstrap
interval of the mean (each seed's mean over the window, resampled). Comparisons with MuZero: a
two-sided exact permutation test of the seeds' values, Holm's correction over every comparison
of the report, Cohen's d; "established" only where the corrected p is below 0.05. The figures:
MuZero against the reconstruction, consistency, hybrid and pretrained agents, each curve the mean
over seeds with a band of +-1 std across seeds (ddof=1). And, since an easy
environment saturates the final window (every variant at CartPole's 500), a learning-speed table:
each seed's mean reward over its whole curve (the area under it per evaluation) and the first
training step at which it reached a threshold reward. Last, the code: the git commit each run's
config.yaml names, with its count of runs. Writes report.md, table.csv, speed.csv,
comparisons.csv and figures/*.png into --out (default RESULTS_DIR).

Run folders (of `muzero train` or `muzero up`: config.yaml and eval.csv) can be given instead of a
results folder: each is one seed of the paper's variant its config is, so runs of one variant
pool as seeds."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from muzero_cli.run_info import RUN_INFO_KEY, commit_of, recorded_commit
from muzero_core import csv_rows
from muzero_core.config import ConfigError, MuZeroConfig, from_dict, read_yaml
from muzero_research.data_budget import run_budget
from muzero_research.experiments import run_files
from muzero_research.experiments.grid import markdown_label, paper_label, plot_label
from muzero_research.experiments.layout import Curve, CurveSet, find_curve_sets, read_curve, seed_statistics
from muzero_research.statistics import (
    bootstrap_interval,
    cohens_d,
    holm,
    permutation_p_value,
    sample_std,
    smallest_p_value,
)

WINDOW = 500

Key = tuple[str, str]  # (group, weight tag)
DEFAULT: Key = ("default", "0.0")
PAPER_ORDER: list[Key] = [DEFAULT, ("reconstruction", "0.5"), ("reconstruction", "1.0"),
                          ("consistency", "0.5"), ("consistency", "1.0"), ("hybrid", "0.5"),
                          ("hybrid", "1.0"), ("pretrained", "1.0")]
PAPER_LABELS = dict(zip(PAPER_ORDER, ["MuZero", "1/2 l^g", "l^g", "1/2 l^c", "l^c",
                                      "1/2 l^g + 1/2 l^c", "l^g + l^c", "l^g + l^c pre"]))
PAPER_COLOURS = dict(zip(PAPER_ORDER, [(0, 0, 0), (32, 32, 180), (128, 128, 255), (32, 128, 32),
                                       (0, 255, 0), (0, 128, 128), (0, 200, 200), (220, 80, 80)]))
# name, title, curves (as the paper's figures)
FIGURES: list[tuple[str, str, list[Key]]] = [
    ("reconstruction", "Reconstruction loss (l^g) against MuZero",
     [DEFAULT, ("reconstruction", "0.5"), ("reconstruction", "1.0")]),
    ("consistency", "Consistency loss (l^c) against MuZero",
     [DEFAULT, ("consistency", "0.5"), ("consistency", "1.0")]),
    ("hybrid", "Both losses (l^g + l^c) against MuZero",
     [DEFAULT, ("reconstruction", "1.0"), ("hybrid", "0.5"), ("hybrid", "1.0")]),
    ("pretrained", "Self-supervised pretraining (pre) against MuZero",
     [DEFAULT, ("hybrid", "1.0"), ("pretrained", "1.0")]),
]

# The learning-speed table's reward thresholds: gymnasium's "solved" reward for CartPole-v1, the
# mark the paper's text uses for LunarLander ("a mean total reward of 0 is reached in roughly half
# the amount of training steps").
THRESHOLDS = {"CartPole-v1": 475.0, "LunarLander-v2": 0.0, "LunarLander-v3": 0.0}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results", nargs="+", help="a results folder: <variant>/<env>/lr<weight>.csv "
                        "(with lr<weight>/seed<S>.csv per seed), as `muzero experiment` writes; or "
                        "run folders of `muzero train` / `muzero up` (config.yaml and eval.csv)")
    parser.add_argument("--out", help="where report.md, table.csv and figures/ go (default RESULTS, "
                        "or RUN_DIR/report for one run folder; needed for several)")
    parser.add_argument("--window", type=int, default=WINDOW,
                        help=f"the table pools rewards of the final N training steps (default {WINDOW})")
    parser.add_argument("--threshold", action="append", default=[], metavar="ENV=REWARD",
                        help="the learning-speed table's reward mark for an environment, e.g. "
                        "LunarLander-v3=100 (repeatable; defaults: " +
                        ", ".join(f"{k}={v:g}" for k, v in THRESHOLDS.items()) + ")")


@dataclass(frozen=True)
class FinalStats:
    mean: float
    std: float  # over every pooled value (ddof=1)
    values: int  # evaluations pooled
    seeds: int
    final_step: int
    seed_mean_std: float  # std of the seeds' own means (ddof=1)
    seed_means: list[float]
    interval: tuple[float, float]  # 95% bootstrap interval of the mean of the seeds' means


def final_window_stats(curves: list[Curve], window: int = WINDOW) -> FinalStats:
    """Pool each curve's rewards at training steps >= its final step - window."""
    pooled, seed_means, finals = [], [], []
    for curve in curves:
        if not curve:
            continue
        final = max(curve)
        values = [r for s, r in curve.items() if s >= final - window]
        pooled.extend(values)
        seed_means.append(float(np.mean(values)))
        finals.append(final)
    if not pooled:
        nan = float("nan")
        return FinalStats(nan, nan, 0, 0, 0, nan, [], (nan, nan))
    return FinalStats(float(np.mean(pooled)), sample_std(pooled), len(pooled), len(seed_means),
                      max(finals), sample_std(seed_means), seed_means, bootstrap_interval(seed_means))


@dataclass(frozen=True)
class SpeedStats:
    seed_means: list[float]  # each seed's mean reward over all its evaluations
    curve_mean: float  # their mean
    curve_std: float  # their std (ddof=1)
    threshold: float
    reached: int  # seeds whose curve reached the threshold
    seeds: int
    median_step: float  # median over the seeds that reached it of the first such step (nan: none)


def learning_speed(curves: list[Curve], threshold: float) -> SpeedStats:
    """How fast the seeds learned: their whole-curve mean, and when each first reached `threshold`."""
    curves = [c for c in curves if c]
    means = [float(np.mean(list(c.values()))) for c in curves]
    firsts = [s for s in (next((s for s, r in c.items() if r >= threshold), None) for c in curves)
              if s is not None]
    nan = float("nan")
    return SpeedStats(means, float(np.mean(means)) if means else nan, sample_std(means),
                      threshold, len(firsts), len(curves), float(np.median(firsts)) if firsts else nan)


def parse_thresholds(specs: list[str]) -> dict[str, float]:
    thresholds = dict(THRESHOLDS)
    for spec in specs:
        env, sep, value = spec.partition("=")
        try:
            if not sep or not env:
                raise ValueError
            thresholds[env] = float(value)
        except ValueError:
            raise ConfigError(f"--threshold {spec!r}: expected ENV=REWARD, e.g. LunarLander-v3=100") from None
    return thresholds


def is_run_folder(path: Path) -> bool:
    return (path / "config.yaml").is_file() and (path / "eval.csv").is_file()


def paper_key(config: MuZeroConfig) -> Key:
    """Where the paper's layout puts a config's variant: (group, weight tag)."""
    w_g, w_c = config.reconstruction_weight, config.consistency_weight
    if w_g == w_c:
        group = "default" if w_g == 0 else "pretrained" if config.pretrain_steps else "hybrid"
        return group, f"{w_g:.1f}"
    if w_c == 0:
        return "reconstruction", f"{w_g:.1f}"
    if w_g == 0:
        return "consistency", f"{w_c:.1f}"
    return f"g{w_g:g}-c{w_c:g}", "1.0"


def _run_wall(run_dir: Path) -> float | None:
    """The trainer's clock at its last evaluation (`muzero train` writes it; `muzero up` does not)."""
    wall = run_files.last_field(run_dir / "eval_details.csv", "wall_s")  # archived or not
    return float(wall) if wall else None


def curve_sets_of_runs(run_dirs: list[Path]) -> list[CurveSet]:
    """Run folders as the layout's curve sets: runs of one variant and environment are its seeds."""
    found: dict[tuple[str, str, str], CurveSet] = {}
    for run_dir in run_dirs:
        if not is_run_folder(run_dir):
            raise ConfigError(f"{run_dir}: neither a results folder nor a run folder (config.yaml and "
                              "eval.csv)")
        values = read_yaml(run_dir / "config.yaml")
        commit = commit_of(values.pop(RUN_INFO_KEY, None))
        config = from_dict(values)
        group, tag = paper_key(config)
        item = found.setdefault((group, config.env_id, tag), CurveSet(
            group, config.env_id, tag, run_dir / "eval.csv",
            meta={"label": paper_label(config), "runs": [], "training_steps": config.training_steps,
                  "pretrain_steps": config.pretrain_steps}))
        seed = config.seed
        while seed in item.seeds:  # two runs with one seed: both count
            seed += 1_000_000
        item.seeds[seed] = read_curve(run_dir / "eval.csv")
        item.meta["runs"].append({"seed": config.seed, "run_dir": str(run_dir), "wall_s": _run_wall(run_dir),
                                  "commit": commit})
    return list(found.values())


def _curves_of(item: CurveSet) -> list[Curve]:
    """The seeds' curves; a results folder with only the mean file counts as one curve."""
    return list(item.seeds.values()) or [read_curve(item.mean_path)]


def _label(item: CurveSet) -> str:
    return str(item.meta.get("label") or PAPER_LABELS.get((item.group, item.tag))
               or f"{item.group} {item.tag}")


def _order(key: Key) -> tuple[int, str, float | str]:
    if key in PAPER_ORDER:
        return (PAPER_ORDER.index(key), "", 0.0)
    try:
        return (len(PAPER_ORDER), key[0], float(key[1]))
    except ValueError:
        return (len(PAPER_ORDER), key[0], key[1])


def _env_order(env: str) -> tuple[int, str]:
    return (0 if env.startswith("CartPole") else 1 if env.startswith("LunarLander") else 2, env)


# figures -----------------------------------------------------------------------------------------
def _figure_plan(items: dict[tuple[str, str, str], CurveSet]) -> list[tuple[str, str, list[Key]]]:
    """The paper's four figures (with any other weights of their group), then one per other group.
    A figure is drawn only when its own group has runs: no pretraining figure without pre runs."""
    keys = {(g, t) for g, _, t in items}
    plans = []
    for name, title, curves in FIGURES:
        if not any(k[0] == name for k in keys):
            continue
        extra = sorted((k for k in keys if k[0] == name and k not in curves), key=_order)
        plans.append((name, title, curves + extra))
    paper_groups = {name for name, _, _ in FIGURES} | {DEFAULT[0]}
    for group in sorted({g for g, _ in keys} - paper_groups):
        curves = sorted((k for k in keys if k[0] == group), key=_order)
        plans.append((group, f"{group} against MuZero", [DEFAULT, *curves]))
    if not plans:  # MuZero alone (one run folder, say): its own curve
        plans.append(("curves", "Evaluation reward", sorted(keys, key=_order)))
    return plans


def _plot_figure(path: Path, title: str, curves: list[Key],
                 items: dict[tuple[str, str, str], CurveSet], envs: list[str]) -> bool:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [e for e in envs if any((k[0], e, k[1]) in items for k in curves)]
    if not panels:
        return False
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.2), dpi=110, squeeze=False)
    spare = iter(plt.get_cmap("tab10").colors)
    colours = {k: tuple(c / 255 for c in PAPER_COLOURS[k]) if k in PAPER_COLOURS else next(spare)
               for k in curves}
    for ax, env in zip(axes[0], panels):
        for key in curves:
            item = items.get((key[0], env, key[1]))
            if item is None:
                continue
            steps, mean, std = seed_statistics(_curves_of(item))
            seeds = len(item.seeds) or 1
            ax.plot(steps, mean, color=colours[key], lw=1.4,
                    label=f"{plot_label(_label(item))} ({seeds} seed{'s' if seeds > 1 else ''})")
            if seeds > 1:
                ax.fill_between(steps, mean - std, mean + std, color=colours[key], alpha=0.15, lw=0)
        ax.set_title(env)
        ax.set_xlabel("Training steps")
        ax.set_ylabel("Total reward")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower right", frameon=False, fontsize=8)
    fig.suptitle(plot_label(title) + " (mean over seeds, band: ±1 std)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return True


# the report --------------------------------------------------------------------------------------
def _cell(stats: FinalStats, best: bool) -> str:
    if stats.values == 0:
        return "–"
    std = "–" if math.isnan(stats.std) else f"{stats.std:.2f}"
    text = f"{stats.mean:.2f} ± {std}"
    low, high = stats.interval
    interval = "" if stats.seeds < 2 else f" [{low:.1f}, {high:.1f}]"
    return (f"**{text}**" if best else text) + f" ({stats.seeds}){interval}"


def _compute_rows(items: list[CurveSet]) -> list[str]:
    rows = []
    for item in items:
        walls = [r["wall_s"] for r in item.meta.get("runs", []) if r.get("wall_s") is not None]
        if not walls:
            continue
        steps = int(item.meta.get("training_steps", 0)) + int(item.meta.get("pretrain_steps", 0))
        rows.append(f"| {markdown_label(_label(item))} | {item.env} | {len(walls)} | {steps} | "
                    f"{np.mean(walls) / 60:.2f} | {np.sum(walls) / 3600:.2f} |")
    return rows


def _budget_rows(items: list[CurveSet]) -> list[str]:
    """The data each variant's runs had: decisions (the agent's environment steps), frames
    (decisions x action_repeat) and samples per update (the batch size), means over its runs."""
    rows = []
    for item in items:
        budgets = [run_budget(r.get("run_dir"), r.get("env_steps")) for r in item.meta.get("runs", [])]
        decisions = [d for d, _, _ in budgets if d is not None]
        if not decisions:
            continue
        frames = [f for _, f, _ in budgets if f is not None]
        batches = sorted({b for _, _, b in budgets if b is not None})
        steps = int(item.meta.get("training_steps", 0)) + int(item.meta.get("pretrain_steps", 0))
        per_step = f"{np.mean(decisions) / steps:.2f}" if steps else "–"
        rows.append(f"| {markdown_label(_label(item))} | {item.env} | {len(decisions)} | {steps} | "
                    f"{np.mean(decisions):,.0f} | {f'{np.mean(frames):,.0f}' if frames else '–'} | "
                    f"{', '.join(map(str, batches)) or '–'} | {per_step} |")
    return rows


def _run_commit(run: dict[str, Any]) -> str | None:
    """The run's commit: its variant.yaml entry, else its run folder's config.yaml (a results
    folder collected before grids copied it)."""
    if run.get("commit"):
        return str(run["commit"])
    run_dir = Path(str(run.get("run_dir", "")))
    return recorded_commit(run_dir) if run.get("run_dir") and run_dir.is_dir() else None


def _code_section(items: list[CurveSet]) -> list[str]:
    """Which code made the runs: each commit with its runs' count, so a table can be traced to it."""
    counts: dict[str, int] = {}
    for item in items:
        for run in item.meta.get("runs", []):
            commit = _run_commit(run) or "not recorded"
            counts[commit] = counts.get(commit, 0) + 1
    if not counts:
        return []
    lines = ["## Code", "", "The git commit each run's config.yaml names (`+uncommitted`: the source "
             "differed from it; not recorded: the run was made before runs recorded their commit).", "",
             "| commit | runs |", "| --- | --- |"]
    lines += [f"| {commit} | {n} |" for commit, n in sorted(counts.items(), key=lambda x: (-x[1], x[0]))]
    return [*lines, ""]


def _speed_section(items: dict[tuple[str, str, str], CurveSet], keys: list[Key], envs: list[str],
                   thresholds: dict[str, float], out: Path) -> list[str]:
    marked = [e for e in envs if e in thresholds]
    if not marked:
        return []
    speed = {(g, e, t): learning_speed(_curves_of(items[(g, e, t)]), thresholds[e])
             for g, t in keys for e in marked if (g, e, t) in items}
    with open(out / "speed.csv", "w", newline="") as f:
        writer = csv_rows.writer(f)
        writer.writerow(["variant", "group", "weight", "env", "curve_mean", "curve_std", "threshold",
                         "reached", "seeds", "median_first_step"])
        for (g, e, t), v in speed.items():
            writer.writerow([_label(items[(g, e, t)]), g, t, e, v.curve_mean, v.curve_std, v.threshold,
                             v.reached, v.seeds, v.median_step])
    lines = ["## Learning speed", "",
             "Mean reward over the whole run (each seed's mean over all its evaluations, then mean ± "
             "std across seeds), and the median over seeds of the first training step whose "
             "evaluation reached the mark (in brackets: seeds that reached it). The tests against "
             "MuZero are under Comparisons.", "",
             "| | " + " | ".join(f"{e}: whole-run mean | first step >= {thresholds[e]:g}"
                                 for e in marked) + " |", "| --- |" + " --- | --- |" * len(marked)]
    for g, t in keys:
        present = [e for e in marked if (g, e, t) in items]
        if not present:
            continue
        cells = []
        for e in marked:
            v = speed.get((g, e, t))
            if v is None:
                cells += ["–", "–"]
                continue
            first = "never" if v.reached == 0 else f"{v.median_step:.0f}"
            std = "–" if math.isnan(v.curve_std) else f"{v.curve_std:.2f}"
            cells += [f"{v.curve_mean:.2f} ± {std}", f"{first} ({v.reached}/{v.seeds})"]
        lines.append(f"| {markdown_label(_label(items[(g, present[0], t)]))} | " + " | ".join(cells) + " |")
    return lines + [""]


ALPHA = 0.05


def _comparisons_section(items: dict[tuple[str, str, str], CurveSet], keys: list[Key], envs: list[str],
                         stats: dict[tuple[str, str, str], FinalStats], out: Path) -> list[str]:
    """Every variant against MuZero on each environment, on two seed-level metrics: the mean over
    the final window and the mean over the whole run. Two-sided exact permutation tests, Holm's
    correction over all of them at once, Cohen's d."""
    rows = []
    for e in envs:
        base_key = (DEFAULT[0], e, DEFAULT[1])
        if base_key not in items:
            continue
        base = {"final": stats[base_key].seed_means,
                "whole run": learning_speed(_curves_of(items[base_key]), math.inf).seed_means}
        for g, t in keys:
            if (g, t) == DEFAULT or (g, e, t) not in items:
                continue
            other = {"final": stats[(g, e, t)].seed_means,
                     "whole run": learning_speed(_curves_of(items[(g, e, t)]), math.inf).seed_means}
            for metric in ("final", "whole run"):
                a, b = base[metric], other[metric]
                rows.append({"env": e, "variant": _label(items[(g, e, t)]), "metric": metric,
                             "seeds": len(b), "muzero_seeds": len(a), "mean": float(np.mean(b)),
                             "std": sample_std(b), "muzero_mean": float(np.mean(a)),
                             "muzero_std": sample_std(a),
                             "difference": float(np.mean(b) - np.mean(a)), "d": cohens_d(a, b),
                             "p": permutation_p_value(a, b, two_sided=True),
                             "smallest_p": smallest_p_value(len(a), len(b)) if a and b else float("nan")})
    if not rows:
        return []
    for row, adjusted in zip(rows, holm([r["p"] for r in rows]), strict=True):
        row["p_holm"] = adjusted
        if adjusted < ALPHA:
            row["verdict"] = "established"
        else:
            row["verdict"] = f"not established with {row['seeds']} and {row['muzero_seeds']} seeds"
            if row["smallest_p"] >= ALPHA:
                row["verdict"] += f" (the smallest possible p is {row['smallest_p']:.3g})"
    fields = list(rows[0])
    with open(out / "comparisons.csv", "w", newline="") as f:
        writer = csv_rows.dict_writer(f, fields)
        writer.writeheader()
        writer.writerows(rows)

    def num(x: float, digits: int = 2) -> str:
        return "–" if math.isnan(x) else f"{x:.{digits}f}"

    lines = ["## Comparisons with MuZero", "",
             "Each seed gives one number: its mean reward over the final window (final) or over all its "
             f"evaluations (whole run). Mean ± std over seeds (ddof=1); p: two-sided exact permutation "
             f"test of the seeds' numbers; Holm: corrected over the {len(rows)} tests of this table; d: "
             f"Cohen's d. A difference is established where the corrected p is below {ALPHA}.", "",
             "| env | variant | metric | seeds | variant | MuZero | difference | d | p | p (Holm) | |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['env']} | {markdown_label(r['variant'])} | {r['metric']} | {r['seeds']} vs "
                     f"{r['muzero_seeds']} | {num(r['mean'])} ± {num(r['std'])} | {num(r['muzero_mean'])} ± "
                     f"{num(r['muzero_std'])} | {r['difference']:+.2f} | {num(r['d'])} | {num(r['p'], 3)} | "
                     f"{num(r['p_holm'], 3)} | {r['verdict']} |")
    return lines + [""]


PROTOCOL_TEXT = {
    "greedy": "each evaluation is the mean of a few greedy episodes",
    "reference": "each evaluation is one test episode of the reference code's protocol: the "
                 "most-visited action with root noise on",
}


def _protocol_text(found: list[CurveSet]) -> str:
    protocols = {str(i.meta.get("protocol", "greedy")) for i in found}
    if len(protocols) > 1:
        raise ConfigError(f"the curves mix evaluation protocols ({', '.join(sorted(protocols))}): "
                          "report each protocol's results folder on its own")
    return PROTOCOL_TEXT[protocols.pop()]


def write_report(results: Path | list[Path], out: Path, window: int = WINDOW,
                 thresholds: dict[str, float] | None = None) -> Path:
    """From a results folder, or from run folders (a list)."""
    if isinstance(results, list):
        found = curve_sets_of_runs(results)
        results = results[0] if len(results) == 1 else Path(" ".join(map(str, results)))
    else:
        found = find_curve_sets(results)
    if not found:
        raise ConfigError(f"{results}: no <variant>/<env>/lr<weight>.csv files (is it a results folder?)")
    items = {(i.group, i.env, i.tag): i for i in found}
    envs = sorted({i.env for i in found}, key=_env_order)
    keys = sorted({(i.group, i.tag) for i in found}, key=_order)
    stats = {k: final_window_stats(_curves_of(i), window) for k, i in items.items()}
    out.mkdir(parents=True, exist_ok=True)

    with open(out / "table.csv", "w", newline="") as f:
        writer = csv_rows.writer(f)
        writer.writerow(["variant", "group", "weight", "env", "mean", "std", "values", "seeds",
                         "final_step", "seed_mean_std", "seed_mean_ci_low", "seed_mean_ci_high"])
        for g, t in keys:
            for env in envs:
                if (g, env, t) in items:
                    s = stats[(g, env, t)]
                    writer.writerow([_label(items[(g, env, t)]), g, t, env, s.mean, s.std, s.values,
                                     s.seeds, s.final_step, s.seed_mean_std, *s.interval])

    best = {}
    for env in envs:
        means = [(stats[k].mean, k) for k in stats if k[1] == env and not math.isnan(stats[k].mean)]
        best[env] = max(means)[1] if means else None
    lines = ["# Results", "",
             f"Made by `muzero report {results}` from the seeds' evaluation curves.", "",
             "## Table", "",
             f"Mean ± std of total reward over the final {window} training steps (every evaluation "
             f"at a training step >= final - {window} of every seed, pooled over the seeds; "
             f"{_protocol_text(found)}), std with ddof=1 as the paper's table "
             "script (pandas) takes it. In round brackets: seeds; in square brackets: the 95% bootstrap "
             "interval of the mean of the seeds' own means (seed-level; 10,000 resamples). Bold: the "
             "best mean per environment.", "",
             "| | " + " | ".join(envs) + " |", "| --- |" + " --- |" * len(envs)]
    for g, t in keys:
        label = next(_label(items[(g, e, t)]) for e in envs if (g, e, t) in items)
        cells = [_cell(stats[(g, e, t)], best[e] == (g, e, t)) if (g, e, t) in items else "–"
                 for e in envs]
        lines.append(f"| {markdown_label(label)} | " + " | ".join(cells) + " |")
    lines += ["", *_speed_section(items, keys, envs, THRESHOLDS if thresholds is None else thresholds, out),
              *_comparisons_section(items, keys, envs, stats, out), "## Figures", ""]
    for name, title, curves in _figure_plan(items):
        png = out / "figures" / f"{name}.png"
        if _plot_figure(png, title, curves, items, envs):
            lines += [f"![{markdown_label(title)}](figures/{name}.png)", ""]
    ordered = [items[(g, e, t)] for g, t in keys for e in envs if (g, e, t) in items]
    compute = _compute_rows(ordered)
    if compute:
        lines += ["## Compute", "", "Wall time of each run (its trainer's clock, resumes included) on the "
                  "machine that made it; runs in parallel overlap, so the grid's elapsed time is less "
                  "than the sum.", "",
                  "| variant | env | runs | steps per run | minutes per run | hours in all |",
                  "| --- | --- | --- | --- | --- | --- |", *compute, ""]
    budget = _budget_rows(ordered)
    if budget:
        lines += ["## Data budget", "", "What each run learnt from, means over a variant's runs: "
                  "decisions (the agent's environment steps), frames (decisions x the action "
                  "repeat), samples per update (the batch size) and decisions per training step.", "",
                  "| variant | env | runs | training steps | decisions | frames | samples per update "
                  "| decisions per training step |", "| --- | --- | --- | --- | --- | --- | --- | --- |",
                  *budget, ""]
    lines += _code_section(ordered)
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def run(args: argparse.Namespace) -> int:
    folders = [Path(r) for r in args.results]
    thresholds = parse_thresholds(args.threshold)
    if len(folders) == 1 and not is_run_folder(folders[0]):
        path = write_report(folders[0], Path(args.out) if args.out else folders[0], args.window, thresholds)
    else:
        if args.out is None and len(folders) > 1:
            raise ConfigError("several run folders: say where the report goes with --out")
        out = Path(args.out) if args.out else folders[0] / "report"
        path = write_report(folders, out, args.window, thresholds)
    print(path)
    return 0
