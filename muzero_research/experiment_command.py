"""`muzero experiment`: a grid of variants x seeds, each a `muzero train` subprocess.

Up to --jobs runs at once (each uses about two cores: the learner and the actor); a crash of one
run is reported and the others go on. Rerunning the command skips finished runs (eval.csv has
the final training step) and resumes interrupted ones from their newest checkpoint, so the grid
can be stopped (Ctrl-C) and continued. When the runs end, the seeds' eval.csv files are
collected into the paper's results layout (see experiments/layout.py) and `muzero report` runs.

    OUT/experiment.yaml                               the grid as resolved, each invocation
    OUT/status.csv                                    each run's state (all invocations)
    OUT/runs/<group>/<env>/lr<weight>/seed<S>/        one `muzero train` run (+ train.log)
    OUT/runs/<group>/<env>/lr<weight>/seed<S>.yaml    the config it was started with
    RESULTS/...                                       the paper's layout (default OUT/results)

A committed grid may be archived (OUT/runs.tar.xz, docs/results/ARCHIVES.md): its runs' bulk is
read from there (run_files); config.yaml and eval.csv stay in the run folders, so a finished run
is still recognised and skipped."""

from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import yaml

from muzero_cli.interrupts import stop_signals_interrupt
from muzero_cli.run_info import recorded_commit
from muzero_core import csv_rows
from muzero_core.config import REFERENCE_EVAL_CSV, ConfigError
from muzero_research.experiments import run_files
from muzero_research.experiments.grid import RunSpec, experiment_presets, read_grid, resolve_runs
from muzero_research.experiments.grid_progress import DONE, FAILED, RUNNING, GridProgress
from muzero_research.experiments.layout import read_curve, write_curve_set
from muzero_research.experiments.run_process import (
    checkpoint_step,
    child_env,
    prepare_fresh,
    steps_done,
    train_arguments,
)

LOG_NAME = "train.log"
PROJECT_IMAGE = "muzero-ssl:latest"  # muzero_cli.offline_images' tags, without importing it
REDIS_IMAGE = "muzero-offline/redis:bookworm"
POLL_S = 0.5
STOP_GRACE_S = 120.0


def default_jobs() -> int:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    return max(1, cores // 2)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("grid", help=f"an experiment preset ({', '.join(experiment_presets())}) "
                        "or a grid YAML file (format: muzero_research/experiments/paper-cartpole.yaml)")
    parser.add_argument("--jobs", type=int, default=default_jobs(),
                        help=f"runs at once (default {default_jobs()}: half the cores, as each run "
                        "uses two)")
    parser.add_argument("--out", help="runs and results (default runs/<grid name>)")
    parser.add_argument("--results", help="where the paper's results layout goes (default OUT/results)")
    parser.add_argument("--seeds", type=int, help="seeds 0..N-1 instead of the grid's seeds")
    parser.add_argument("--variants", help="comma-separated variant names: only these of the grid "
                        "(e.g. muzero,lg-lc)")
    parser.add_argument("--steps", type=int, help="training steps of every run (after pretraining)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="config override for every run (a variant's own keys still win)")
    parser.add_argument("--no-report", action="store_true", help="do not run `muzero report` at the end")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--status", action="store_true",
                        help="print each run's state (and, for a Swarm grid, its node and attempt) "
                        "and the summary, then exit: nothing is started")
    swarm = parser.add_argument_group(
        "on a Docker Swarm", "each run a Swarm service of one task of the project image on the workers, "
        "driven from the manager that DOCKER_HOST names; the finished runs' folders come back into "
        "OUT as the local mode writes them (deploy/README.md, 'Experiment grids on a Swarm')")
    swarm.add_argument("--swarm", action="store_true", help="run the grid's runs as Swarm jobs")
    swarm.add_argument("--parallel", type=int, default=4, help="jobs at once (default 4)")
    swarm.add_argument("--image", default=PROJECT_IMAGE,
                       help=f"the jobs' image: the learner's, with PyTorch (default {PROJECT_IMAGE})")
    swarm.add_argument("--redis-image", default=REDIS_IMAGE,
                       help=f"the grid's Redis, on a manager (default {REDIS_IMAGE}, from `muzero images`)")
    swarm.add_argument("--constraint", default="node.role == worker",
                       help="where the jobs may run (default: node.role == worker)")
    swarm.add_argument("--swarm-port", type=int, default=6479,
                       help="the port the grid's Redis is published on, on its node (default 6479)")
    swarm.add_argument("--swarm-address",
                       help="the address this machine reaches that node at (default: the node's own)")


# the state of one run on disk -------------------------------------------------------------------
def is_finished(spec: RunSpec) -> bool:
    eval_csv = spec.run_dir / "eval.csv"  # kept in the folder of an archived grid, read either way
    if run_files.exists(eval_csv) and spec.config.training_steps in read_curve(eval_csv):
        return True
    # the final checkpoint exists but its evaluation was lost: nothing is left to train
    return (checkpoint_step(spec.run_dir) or 0) >= spec.total_steps


def _config_differences(spec: RunSpec) -> list[str]:
    from muzero_cli.embedded_trainer import load_run_config

    stored = load_run_config(spec.run_dir).to_dict()
    wanted = spec.config.to_dict()
    return [f"{k}: {stored.get(k)!r} there, {v!r} here" for k, v in wanted.items()
            if k != "training_steps" and stored.get(k) != v]


def plan(spec: RunSpec) -> str:
    """'finished', 'resume' or 'fresh'; raises ConfigError if the run dir holds another config."""
    if not (spec.run_dir / "config.yaml").is_file():
        return "fresh"
    differences = _config_differences(spec)
    if differences:
        raise ConfigError(f"{spec.run_dir} holds a run with another config ({'; '.join(differences)}): "
                          "delete it or choose another --out")
    if is_finished(spec):
        return "finished"
    return "resume" if checkpoint_step(spec.run_dir) is not None else "fresh"


def train_command(spec: RunSpec, how: str) -> list[str]:
    return train_arguments(spec.run_dir.with_suffix(".yaml"), spec.run_dir, spec.config.training_steps, how)


# the scheduler -----------------------------------------------------------------------------------
@dataclass
class _Running:
    spec: RunSpec
    process: subprocess.Popen
    log: IO[bytes]
    started: float


@dataclass
class GridOutcome:
    finished: list[RunSpec] = field(default_factory=list)
    skipped: list[RunSpec] = field(default_factory=list)
    failed: list[tuple[RunSpec, str]] = field(default_factory=list)
    interrupted: bool = False


def _tail(path: Path, lines: int = 15) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return ""


def run_grid(specs: list[RunSpec], jobs: int, quiet: bool = False) -> GridOutcome:
    outcome = GridOutcome()
    pending: list[tuple[RunSpec, str]] = []
    progress = GridProgress([s.key for s in specs], sum(s.total_steps for s in specs), quiet)
    for spec in specs:
        how = plan(spec)
        if how == "finished":
            outcome.skipped.append(spec)
            progress.states[spec.key] = DONE
            progress.advance(spec.key, spec.total_steps)
        else:
            pending.append((spec, how))
            progress.advance(spec.key, (checkpoint_step(spec.run_dir) or 0) if how == "resume" else 0)
    if outcome.skipped:
        progress.say(f"{len(outcome.skipped)} of {len(specs)} runs already finished: skipped")
    running: list[_Running] = []
    env = child_env()
    try:
        while pending or running:
            while pending and len(running) < jobs:
                spec, how = pending.pop(0)
                if how == "fresh":
                    prepare_fresh(spec.run_dir, spec.config)
                log = open(spec.run_dir / LOG_NAME, "ab")
                process = subprocess.Popen(train_command(spec, how), stdout=log, stderr=subprocess.STDOUT,
                                           env=env, start_new_session=True)
                running.append(_Running(spec, process, log, time.monotonic()))
                resumed = f" from step {checkpoint_step(spec.run_dir)}" if how == "resume" else ""
                progress.change(spec.key, RUNNING, f"running {spec.key}{resumed}")
            time.sleep(POLL_S)
            for job in list(running):
                code = job.process.poll()
                progress.advance(job.spec.key, min(steps_done(job.spec.run_dir), job.spec.total_steps))
                if code is None:
                    continue
                running.remove(job)
                job.log.close()
                wall = time.monotonic() - job.started
                if code == 0 and is_finished(job.spec):
                    finish(outcome, progress, job.spec, wall)
                else:
                    log_path = job.spec.run_dir / LOG_NAME
                    fail(outcome, progress, job.spec, f"exit code {code}; log {log_path}",
                         f"FAILED {job.spec.key} (exit code {code}); the end of {log_path}:\n"
                         f"{_tail(log_path)}")
    except KeyboardInterrupt:
        outcome.interrupted = True
        progress.say(f"interrupted: stopping {len(running)} runs (each writes a checkpoint; "
                     "run the same command again to continue)")
        _stop(running)
    finally:
        progress.close()
    return outcome


def finish(outcome: GridOutcome, progress: GridProgress, spec: RunSpec, wall: float, where: str = "") -> None:
    """A run that ended with its final evaluation: counted, and said."""
    outcome.finished.append(spec)
    progress.advance(spec.key, spec.total_steps)
    reward = csv_rows.last_field(spec.run_dir / "eval.csv", "reward")
    progress.change(spec.key, DONE, f"finished {spec.key}{where}: final reward "
                    f"{float(reward or 'nan'):.1f} ({wall:.0f} s)")


def fail(outcome: GridOutcome, progress: GridProgress, spec: RunSpec, why: str, line: str) -> None:
    outcome.failed.append((spec, why))
    progress.change(spec.key, FAILED, line)


def _stop(running: list[_Running]) -> None:
    for job in running:
        if job.process.poll() is None:
            job.process.send_signal(signal.SIGINT)  # the trainer checkpoints on KeyboardInterrupt
    deadline = time.monotonic() + STOP_GRACE_S
    for job in running:
        try:
            job.process.wait(timeout=max(1.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            job.process.kill()
            job.process.wait()
        job.log.close()


# results -----------------------------------------------------------------------------------------
def _run_summary(spec: RunSpec) -> dict[str, Any]:
    wall = run_files.last_field(spec.run_dir / "eval_details.csv", "wall_s")  # archived or not
    env_steps = run_files.last_field(spec.run_dir / "metrics.csv", "env_steps")
    return {"seed": spec.seed, "run_dir": str(spec.run_dir),
            "wall_s": float(wall) if wall else None, "env_steps": int(env_steps) if env_steps else None,
            "commit": recorded_commit(spec.run_dir)}


def reference_results(results: Path) -> Path:
    """Where the reference protocol's curves (eval_reference.csv) go: beside `results`."""
    return results.with_name(results.name + "-reference")


def collect_results(specs: list[RunSpec], results: Path, curve_file: str = "eval.csv") -> list[Path]:
    """The finished seeds of every variant (their `curve_file`) into the paper's layout; returns
    the mean curves."""
    by_curve: dict[tuple[str, str, str], list[RunSpec]] = {}
    for spec in specs:
        by_curve.setdefault((spec.variant.group, spec.env, spec.variant.tag), []).append(spec)
    written = []
    for (group, env, tag), members in by_curve.items():
        finished = [s for s in members if is_finished(s) and run_files.exists(s.run_dir / curve_file)]
        if not finished:
            continue
        first = finished[0]
        seeds = {s.seed: read_curve(s.run_dir / curve_file) for s in finished}
        meta = {"name": first.variant.name, "label": first.variant.label, "group": group,
                "weight": tag, "env": env, "seeds": sorted(seeds),
                "protocol": "reference" if curve_file == REFERENCE_EVAL_CSV else "greedy",
                "seeds_planned": sorted(s.seed for s in members),
                "training_steps": first.config.training_steps,
                "pretrain_steps": first.config.pretrain_steps,
                "overrides": first.variant.overrides, "runs": [_run_summary(s) for s in finished]}
        written.append(write_curve_set(results, group, env, tag, seeds, meta))
    return written


def _merge_runs(earlier: list[dict[str, Any]], now: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """An earlier invocation's rows (keyed by run_dir) updated by this one's, new ones appended:
    a grid run in parts (`--variants muzero` after `--variants lg-lc`) keeps every part's runs."""
    merged = {str(row["run_dir"]): row for row in earlier}
    merged.update((str(row["run_dir"]), row) for row in now)
    return list(merged.values())


def _write_plan(out: Path, grid_source: str, specs: list[RunSpec], args: argparse.Namespace) -> None:
    """experiment.yaml: every invocation's arguments, and every run any of them planned."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "experiment.yaml"
    try:
        earlier = yaml.safe_load(path.read_text()) if path.is_file() else None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not readable as YAML ({exc}); it lists the runs of earlier "
                          "invocations of this grid: mend it, or remove it to start the list "
                          "again (the runs themselves are kept)") from exc
    earlier = earlier if isinstance(earlier, dict) else {}
    invocation = {"at": time.strftime("%Y-%m-%dT%H:%M:%S"), "seeds": args.seeds,
                  "variants": args.variants, "steps": args.steps, "set": list(args.set)}
    invocations = earlier.get("invocations")
    if invocations is None and "runs" in earlier:  # written before invocations were kept
        invocations = [{k: earlier.get(k) for k in ("seeds", "variants", "steps", "set")}]
    runs = [{"variant": s.variant.name, "label": s.variant.label, "seed": s.seed,
             "run_dir": str(s.run_dir)} for s in specs]
    data = {"grid": grid_source, "invocations": [*(invocations or []), invocation],
            "runs": _merge_runs(earlier.get("runs") or [], runs)}
    path.write_text(yaml.safe_dump(data, sort_keys=False))


STATUS_FIELDS = ["variant", "group", "env", "weight", "seed", "status", "run_dir"]


def _write_status(out: Path, specs: list[RunSpec], outcome: GridOutcome) -> None:
    """status.csv: this invocation's runs, and the rows earlier invocations wrote for other runs."""
    path = out / "status.csv"
    earlier: list[dict[str, Any]] = []
    if path.is_file():
        with open(path, newline="") as f:
            earlier = [row for row in csv.DictReader(f) if row.get("run_dir")]
    failed = {s.key: why for s, why in outcome.failed}
    now = [{"variant": s.variant.name, "group": s.variant.group, "env": s.env,
            "weight": s.variant.tag, "seed": s.seed,
            "status": ("failed: " + failed[s.key] if s.key in failed
                       else "finished" if is_finished(s) else "unfinished"),
            "run_dir": s.run_dir} for s in specs]
    csv_rows.write_rows(path, STATUS_FIELDS,
                        ([row.get(name, "") for name in STATUS_FIELDS] for row in _merge_runs(earlier, now)))


def run(args: argparse.Namespace) -> int:
    if args.jobs < 1:
        raise ConfigError("--jobs must be at least 1")
    if args.seeds is not None and args.seeds < 1:
        raise ConfigError("--seeds must be at least 1")
    grid, _ = read_grid(args.grid)
    out = Path(args.out) if args.out else Path("runs") / grid.name
    results = Path(args.results) if args.results else out / "results"
    specs = resolve_runs(grid, out / "runs", list(args.set), args.steps, args.seeds)
    if args.variants:
        wanted = [name.strip() for name in args.variants.split(",") if name.strip()]
        known = [v.name for v in grid.variants]
        unknown = [name for name in wanted if name not in known]
        if unknown:
            raise ConfigError(f"--variants: {', '.join(unknown)} not in grid {grid.name} "
                              f"(its variants: {', '.join(known)})")
        specs = [s for s in specs if s.variant.name in wanted]
    if args.status:
        return print_status(specs, out)
    _write_plan(out, args.grid, specs, args)
    # Ctrl-C and SIGTERM stop the grid the same way (each run gets a SIGINT and checkpoints)
    started = time.monotonic()
    with stop_signals_interrupt():
        if args.swarm:
            from muzero_research.experiments.swarm_grid import SwarmOptions, run_swarm_grid

            options = SwarmOptions(args.parallel, args.image, args.redis_image, args.constraint,
                                   args.swarm_port, args.swarm_address)
            outcome = run_swarm_grid(specs, out / "runs", out, options, args.quiet)
        else:
            outcome = run_grid(specs, args.jobs, args.quiet)
    _write_status(out, specs, outcome)
    reports, folders = [], [results]
    if collect_results(specs, reference_results(results), REFERENCE_EVAL_CSV):
        folders.append(reference_results(results))
    curves = collect_results(specs, results)
    if curves and not args.no_report and not outcome.interrupted:
        from muzero_research.report_command import write_report

        reports = [str(write_report(folder, folder)) for folder in folders]
    summary = {"runs": len(specs), "finished": len(outcome.finished), "skipped": len(outcome.skipped),
               "failed": [s.key for s, _ in outcome.failed], "interrupted": outcome.interrupted,
               "results": [str(folder) for folder in folders], "report": reports,
               "wall_s": round(time.monotonic() - started, 1)}
    _append_timing(out, args, summary)
    print(json.dumps(summary))
    if outcome.interrupted:
        return 130
    return 1 if outcome.failed else 0


def _append_timing(out: Path, args: argparse.Namespace, summary: dict[str, Any]) -> None:
    """One row per invocation: how long the grid took here (timings.csv in OUT)."""
    path = out / "timings.csv"
    new = not path.exists()
    with open(path, "a", newline="") as f:
        writer = csv_rows.writer(f)
        if new:
            writer.writerow(["finished_at", "grid", "jobs", "cores", "runs", "trained", "skipped",
                             "failed", "interrupted", "wall_s"])
        writer.writerow([time.strftime("%Y-%m-%dT%H:%M:%S"), args.grid, args.jobs, os.cpu_count(),
                         summary["runs"], summary["finished"], summary["skipped"],
                         len(summary["failed"]), summary["interrupted"], summary["wall_s"]])


def print_status(specs: list[RunSpec], out: Path) -> int:
    """Each run's state from its folder, and from the grid's Redis where a Swarm grid is going."""
    from muzero_research.experiments.swarm_grid import live_records

    records = live_records(specs, out)
    counts: dict[str, int] = {}
    for spec in specs:
        done = min(steps_done(spec.run_dir), spec.total_steps)
        record = records.get(spec.key)
        if is_finished(spec):
            state, detail = "done", ""
        elif record is not None and record.state in ("queued", "running"):
            state = record.state
            node = f" on {record.node}" if record.node else ""
            detail = f"{node}, attempt {record.attempt}, step {record.step} of {spec.total_steps}"
            if record.snapshot_step:
                detail += f", snapshot of step {record.snapshot_step} on the manager"
        elif (spec.run_dir / "config.yaml").is_file():
            state, detail = "unfinished", f", step {done} of {spec.total_steps}"
        else:
            state, detail = "queued", ""
        counts[state] = counts.get(state, 0) + 1
        print(f"{spec.key}: {state}{detail}")
    print(", ".join(f"{counts.get(s, 0)} {s}" for s in ("done", "running", "queued", "unfinished")))
    return 0
