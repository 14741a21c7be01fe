"""`muzero diagnose RUN_DIR [RUN_DIR ...]`: unroll the trained model past K steps on the replay of
each run's newest checkpoint (the computation is muzero_core/diagnostics.py) and write
diagnostics.csv, diagnostics.md and three plots: consistency.png, prediction.png and
reconstruction.png; and the value and reward predictions where the stored games end, by how they
ended (muzero_core/endings.py), in endings.csv and diagnostics.md; there too, each run's data
budget (muzero_research/data_budget.py: decisions, frames, samples per update).

Runs with the same label (by default the paper's name of their variant,
e.g. all seeds of l^g + l^c) are averaged, with their std across runs."""

from __future__ import annotations

import argparse
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from muzero_core import csv_rows
from muzero_core.config import ConfigError, MuZeroConfig
from muzero_research.data_budget import run_budget

SAMPLES = 1000


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run directories of `muzero train`")
    parser.add_argument("--out", help="output folder (default RUN_DIR/diagnostics; needed for several runs)")
    parser.add_argument("--label", action="append", default=[],
                        help="a label per run, in order (default: the paper's name of its variant)")
    parser.add_argument("--samples", type=int, default=SAMPLES,
                        help=f"stored positions to unroll from, per run (default {SAMPLES})")
    parser.add_argument("--horizon", type=int, help="unroll steps (default 3K, K = the run's unroll_steps)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the position sample")
    parser.add_argument("--reuse", action="store_true",
                        help="a run without a checkpoint (checkpoints are not committed, so a fresh "
                        "checkout of a reproduction has none) keeps its rows from OUT/per_run.csv, "
                        "made earlier on the machine that trained it")


@dataclass
class RunDiagnostics:
    run_dir: Path
    label: str
    config: MuZeroConfig
    step: int
    rows: list[dict[str, float]]
    # predictions where episodes end (muzero_core/endings.py), by ending; none for a reused run
    endings: list[dict] = field(default_factory=list)


class NoCheckpoint(ConfigError):
    """A run directory without a checkpoint that holds its replay buffer."""


@dataclass
class EarlierRun:
    """One run's rows in an earlier per_run.csv."""

    label: str
    step: int | None  # None in files written before the step column
    rows: list[dict[str, float]]


def read_per_run(path: Path) -> dict[str, EarlierRun]:
    """The runs of an earlier per_run.csv by run directory, values as numbers."""
    if not path.is_file():
        return {}
    found: dict[str, EarlierRun] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            run_dir, label, step = row.pop("run_dir"), row.pop("label"), row.pop("step", None)
            values: dict = {k: float(v) for k, v in row.items()}
            values.update(k=int(values["k"]), count=int(values["count"]), trained=int(values["trained"]))
            earlier = found.setdefault(run_dir, EarlierRun(label, int(step) if step else None, []))
            earlier.rows.append(values)
    return found


def _reused_run(run_dir: Path, label: str | None, earlier: EarlierRun) -> RunDiagnostics:
    from muzero_cli.embedded_trainer import load_run_config

    config = load_run_config(run_dir)
    # without the step column: a finished run's last checkpoint
    step = earlier.step if earlier.step is not None else config.pretrain_steps + config.training_steps
    return RunDiagnostics(run_dir, label or earlier.label, config, step, earlier.rows)


def load_trained_run(run_dir: Path):
    """(config, learner state, replay arrays, acting network) of a run's newest checkpoint that
    holds its replay buffer; the one loader of `muzero diagnose` and the endings probe."""
    from muzero_cli.embedded_trainer import load_run_config
    from muzero_core.checkpoint import load_latest
    from muzero_core.learner import load_acting_network
    from muzero_core.networks import NetworkShape

    if not (run_dir / "config.yaml").is_file():
        raise ConfigError(f"{run_dir}: no config.yaml there (not a run directory)")
    config = load_run_config(run_dir)
    found = load_latest(run_dir / "checkpoints")
    if found is None or found[1] is None:
        raise NoCheckpoint(f"{run_dir}: no checkpoint with a stored replay buffer in checkpoints/")
    state, arrays = found
    shape = NetworkShape.from_config(config, arrays["obs"].shape[1], arrays["policy"].shape[1])
    return config, state, arrays, load_acting_network(state["learner"], shape)


def diagnose_run(run_dir: Path, label: str | None, samples: int, horizon: int | None,
                 seed: int) -> RunDiagnostics:
    from muzero_core.diagnostics import replay_for_horizon, sample_windows, unroll_errors
    from muzero_core.endings import ending_predictions
    from muzero_research.experiments.grid import paper_label

    config, state, arrays, network = load_trained_run(run_dir)
    replay = replay_for_horizon(arrays, config, horizon or 3 * config.unroll_steps)
    batch = sample_windows(replay, samples, seed)
    rows = unroll_errors(network, batch, config.unroll_steps, seed)
    endings = [row.as_dict() for row in ending_predictions(network, arrays, config)]
    return RunDiagnostics(run_dir, label or paper_label(config), config, int(state["learner"]["step"]),
                          rows, endings)


def _write_csv(path: Path, rows: list[dict], first: list[str]) -> None:
    keys = first + [k for k in rows[0] if k not in first]
    with open(path, "w", newline="") as f:
        writer = csv_rows.dict_writer(f, keys)
        writer.writeheader()
        writer.writerows(rows)


def _fmt(value: float, digits: int = 3) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def _markdown(groups: dict[str, list[dict]], runs: list[RunDiagnostics]) -> str:
    lines = ["# Diagnostics: unrolling the dynamics past K", "",
             "From the replay buffer of each run's newest checkpoint. Per k: mean over positions "
             "whose o_{t+k} exists; with several runs of one label, the mean over runs. Rows marked * "
             "lie beyond the K steps the model was trained to unroll.", "",
             "- consistency: ||s^k_t - h(o_{t+k})|| with s^k_t = g^k(h(o_t)) (spread: the distance "
             "between h of two unrelated observations, for scale)",
             "- reward / value: absolute error of r^k against the real reward u_{t+k-1} and of v^k "
             "against the n-step return z_{t+k} (in brackets: v from h(o_{t+k}) directly)",
             "- reconstruction: MSE of h^-1(s^k_t) against o_{t+k} (in brackets: of h^-1(h(o_{t+k})))",
             "", "| run | label | checkpoint step | K |", "| --- | --- | --- | --- |"]
    lines += [f"| {r.run_dir} | {r.label} | {r.step} | {r.config.unroll_steps} |" for r in runs]
    lines += _budget_lines(runs)
    for label, rows in groups.items():
        untrained = all(r.config.reconstruction_weight == 0 for r in runs if r.label == label)
        note = " (h^-1 untrained: w_g = 0)" if untrained else ""
        lines += ["", f"## {label} ({rows[0]['runs']} run{'s' if rows[0]['runs'] > 1 else ''})", "",
                  f"| k | positions | consistency | spread | reward error | value error | "
                  f"reconstruction{note} |", "| --- | --- | --- | --- | --- | --- | --- |"]
        for r in rows:
            k = f"{int(r['k'])}{'' if r['trained'] else '*'}"
            value = f"{_fmt(r['value_mae'], 2)} ({_fmt(r['value_mae_representation'], 2)})"
            recon = f"{_fmt(r['reconstruction_mse'], 4)} ({_fmt(r['reconstruction_mse_representation'], 4)})"
            lines.append(f"| {k} | {int(r['count'])} | {_fmt(r['consistency_l2'])} | "
                         f"{_fmt(r['state_spread_l2'])} | {_fmt(r['reward_mae'])} | {value} | {recon} |")
    lines += _comparison_lines(comparisons(runs))
    lines += _ending_lines(runs)
    return "\n".join(lines) + "\n"


def _budget_lines(runs: list[RunDiagnostics]) -> list[str]:
    """Per run, the data it learnt from (muzero_research/data_budget.py, as `muzero report`'s Data
    budget): decisions at its metrics.csv's last row, frames, samples per update."""
    lines = ["", "## Data budget", "",
             "What each run learnt from: decisions (the agent's environment steps, the last env_steps "
             "of its metrics.csv), frames (decisions x the action repeat) and samples per update (the "
             "batch size of its config.yaml).", "",
             "| run | label | decisions | frames | samples per update |", "| --- | --- | --- | --- | --- |"]
    for r in runs:
        budget = run_budget(r.run_dir)
        decisions = "no env_steps in a metrics.csv" if budget.decisions is None else f"{budget.decisions:,}"
        frames = "–" if budget.frames is None else f"{budget.frames:,}"
        batch = "–" if budget.samples_per_update is None else str(budget.samples_per_update)
        lines.append(f"| {r.run_dir} | {r.label} | {decisions} | {frames} | {batch} |")
    return lines


def _ending_lines(runs: list[RunDiagnostics]) -> list[str]:
    """Per label and ending: the predictions at o_T and o_{T-1} against their targets, means
    over the stored games of each run, then over the runs."""
    from muzero_core.endings import FIELDS

    if not any(r.endings for r in runs):
        return []
    lines = ["", "## Endings", "",
             "Every stored game of each run's replay, by how it ended. At o_T the value target is "
             "0 (the bootstrap for a game cut by the time limit); at o_{T-1} it is the last reward "
             "r_{T-1} (plus the discounted bootstrap); after a_{T-1}, in the model's own state "
             "g(h(o_{T-1}), a_{T-1}) that the search reads, the target is o_T's. Predicted / "
             "target, means over each run's games, then over its label's runs. Windows from "
             "o_{T-1}: how often a window starts there against uniform draws (N P, P its "
             "priority share of the replay), then what the importance weights leave of it "
             "((N P)^(1 - beta)); 1 = as often as any position. In brackets: the same head at "
             "o_{T-1} read as the mean of its distribution in the original space rather than "
             "h^-1 of its mean bin (muzero_core/support.py: support_mean); a run with "
             "support_space value reads its heads that way already, so there the two agree.",
             "",
             "| label | ending | runs | games | value at o_T | value at o_{T-1} | reward r_{T-1} | "
             "value after a_{T-1} (dynamics) | windows from o_{T-1}: drawn, weighted |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label in dict.fromkeys(r.label for r in runs):
        of_label = [r for r in runs if r.label == label and r.endings]
        for ending in dict.fromkeys(e["ending"] for r in of_label for e in r.endings):
            found = [e for r in of_label for e in r.endings if e["ending"] == ending]
            mean = {name: sum(e[name] for e in found) / len(found) for name in FIELDS}
            lines.append(f"| {label} | {ending} | {len(found)} | {sum(e['games'] for e in found)} | "
                         f"{mean['value_at_end']:.1f} / {mean['value_target_at_end']:.1f} | "
                         f"{mean['value_before']:.1f} ({mean['value_before_mean']:.1f}) / "
                         f"{mean['value_target_before']:.1f} | "
                         f"{mean['reward_before']:.1f} ({mean['reward_before_mean']:.1f}) / "
                         f"{mean['reward_target_before']:.1f} | "
                         f"{mean['value_after']:.1f} / {mean['value_target_at_end']:.1f} | "
                         f"{mean['starts_before']:.2f}x, {mean['weight_before']:.2f}x |")
    return lines


def comparisons(runs: list[RunDiagnostics]) -> list[dict]:
    """Each label against the first, run by run: consistency at k = K and at the last k, the value
    error at k = 0, and its growth from K to the last k; two-sided exact permutation tests of the
    runs' values, Holm's correction over all of them (the runs are the unit, as seeds are in the
    report). Empty with one label, or where a label has a single run."""
    from muzero_research.statistics import holm, permutation_p_value

    def at(run: RunDiagnostics, k: int, name: str) -> float:
        return next(float(r[name]) for r in run.rows if int(r["k"]) == k)

    labels = list(dict.fromkeys(r.label for r in runs))
    if len(labels) < 2:
        return []
    unroll = runs[0].config.unroll_steps
    last = min(max(int(r["k"]) for r in run.rows) for run in runs)
    metrics = {f"consistency, k = {unroll}": lambda r: at(r, unroll, "consistency_l2"),
               f"consistency, k = {last}": lambda r: at(r, last, "consistency_l2"),
               "value error, k = 0": lambda r: at(r, 0, "value_mae"),
               f"value error growth, k = {unroll} to {last}":
                   lambda r: at(r, last, "value_mae") - at(r, unroll, "value_mae")}
    base = [r for r in runs if r.label == labels[0]]
    found = []
    for label in labels[1:]:
        other = [r for r in runs if r.label == label]
        if len(base) < 2 or len(other) < 2:
            continue
        for metric, value in metrics.items():
            a, b = [value(r) for r in base], [value(r) for r in other]
            found.append({"label": label, "base": labels[0], "metric": metric,
                          "runs": f"{len(b)} vs {len(a)}", "value": sum(b) / len(b),
                          "base_value": sum(a) / len(a),
                          "p": permutation_p_value(a, b, two_sided=True)})
    for row, adjusted in zip(found, holm([row["p"] for row in found])):
        row["p_holm"] = adjusted
    return found


def _comparison_lines(found: list[dict]) -> list[str]:
    if not found:
        return []
    lines = ["", "## Comparisons", "",
             f"Run by run, each label against {found[0]['base']}: the mean over runs; p: two-sided exact "
             "permutation test of the runs' values; Holm: corrected over the "
             f"{len(found)} tests of this table.", "",
             "| label | metric | runs | label's mean | base's mean | p | p (Holm) |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['label']} | {r['metric']} | {r['runs']} | {_fmt(r['value'])} | "
              f"{_fmt(r['base_value'])} | {_fmt(r['p'])} | {_fmt(r['p_holm'])} |" for r in found]
    return lines


def _plot(out: Path, groups: dict[str, list[dict]], runs: list[RunDiagnostics]) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from muzero_research.experiments.grid import plot_label

    unrolls = sorted({r.config.unroll_steps for r in runs})
    colours = dict(zip(groups, plt.get_cmap("tab10").colors))
    trained_reconstruction = {r.label for r in runs if r.config.reconstruction_weight > 0}

    def line(ax, label: str, rows: list[dict], name: str, dashed: str | None = None) -> None:
        k = np.array([r["k"] for r in rows])
        mean = np.array([r[name] for r in rows], np.float64)
        std = np.array([r[f"{name}_std"] for r in rows], np.float64)
        ax.plot(k, mean, color=colours[label], marker=".", label=plot_label(label))
        if rows[0]["runs"] > 1:
            ax.fill_between(k, mean - std, mean + std, color=colours[label], alpha=0.15, lw=0)
        if dashed:
            ax.plot(k, [r[dashed] for r in rows], color=colours[label], ls="--", lw=0.9)

    def finish(ax, ylabel: str) -> None:
        for unroll in unrolls:
            ax.axvline(unroll, color="grey", ls=":", lw=1)
        ax.set_xlabel("k (unrolled dynamics steps; dotted: K)")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False, fontsize=8)

    panels = [
        ("consistency.png", [("consistency_l2", "state_spread_l2",
                              r"$\|g^k(h(o_t)) - h(o_{t+k})\|$ (dashed: spread)")]),
        ("prediction.png", [("reward_mae", None, r"reward error $|r^k - u_{t+k-1}|$"),
                            ("value_mae", "value_mae_representation",
                             r"value error $|v^k - z_{t+k}|$ (dashed: from $h(o_{t+k})$)")]),
        ("reconstruction.png", [("reconstruction_mse", "reconstruction_mse_representation",
                                 r"MSE of $h^{-1}(s^k)$ (dashed: $h^{-1}(h(o_{t+k}))$)")]),
    ]
    written = []
    for name, specs in panels:
        fig, axes = plt.subplots(1, len(specs), figsize=(5.5 * len(specs), 4), dpi=110, squeeze=False)
        for ax, (metric, dashed, ylabel) in zip(axes[0], specs):
            for label, rows in groups.items():
                if (metric.startswith("reconstruction") and trained_reconstruction
                        and label not in trained_reconstruction):
                    continue  # h^-1 is untrained without l^g: only shown when no run trained it
                line(ax, label, rows, metric, dashed)
            finish(ax, ylabel)
        fig.tight_layout()
        fig.savefig(out / name)
        plt.close(fig)
        written.append(out / name)
    return written


def run(args: argparse.Namespace) -> int:
    from muzero_core.diagnostics import average_rows

    run_dirs = [Path(r) for r in args.runs]
    if args.label and len(args.label) != len(run_dirs):
        raise ConfigError(f"--label: give one per run ({len(run_dirs)}), or none")
    if len(run_dirs) > 1 and not args.out:
        raise ConfigError("--out is needed with several runs")
    if args.samples < 1 or (args.horizon is not None and args.horizon < 1):
        raise ConfigError("--samples and --horizon must be at least 1")
    out = Path(args.out) if args.out else run_dirs[0] / "diagnostics"
    labels = args.label or [None] * len(run_dirs)
    earlier = read_per_run(out / "per_run.csv") if args.reuse else {}
    runs = []
    for run_dir, label in zip(run_dirs, labels):
        try:
            runs.append(diagnose_run(run_dir, label, args.samples, args.horizon, args.seed))
        except NoCheckpoint:
            if str(run_dir) not in earlier:
                raise
            print(f"{run_dir}: no checkpoint here, its rows come from {out / 'per_run.csv'}")
            runs.append(_reused_run(run_dir, label, earlier[str(run_dir)]))
    groups: dict[str, list[dict]] = {}
    for label in dict.fromkeys(r.label for r in runs):
        groups[label] = average_rows([r.rows for r in runs if r.label == label])
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(out / "diagnostics.csv", [{"label": lb, **row} for lb, rows in groups.items() for row in rows],
               ["label"])
    _write_csv(out / "per_run.csv", [{"run_dir": str(r.run_dir), "label": r.label, "step": r.step, **row}
                                     for r in runs for row in r.rows], ["run_dir", "label", "step"])
    endings = [{"run_dir": str(r.run_dir), "label": r.label, "step": r.step, **e}
               for r in runs for e in r.endings]
    if endings:
        _write_csv(out / "endings.csv", endings, ["run_dir", "label", "step"])
    (out / "diagnostics.md").write_text(_markdown(groups, runs))
    _plot(out, groups, runs)
    print(out / "diagnostics.md")
    return 0
