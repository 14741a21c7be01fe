"""The `muzero` command."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from muzero_cli.interrupts import stop_signals_interrupt

DESCRIPTION = """MuZero with the self-supervised reconstruction (l^g) and consistency (l^c) losses.

The paper's variants are config keys: reconstruction_weight (w_g), consistency_weight (w_c) and
pretrain_steps. For example:
  muzero train cartpole --set reconstruction_weight=1 --set consistency_weight=1
"""


def _train(args: argparse.Namespace) -> int:
    from muzero_cli.embedded_trainer import EmbeddedTrainer, load_run_config
    from muzero_core.config import ConfigError, load_config

    if args.resume:
        run_dir = Path(args.resume)
        if not (run_dir / "config.yaml").is_file():
            raise ConfigError(f"--resume {run_dir}: no config.yaml there (not a run directory)")
        config = load_run_config(run_dir)
        changes = {"training_steps": args.steps} if args.steps else {}
        config = config.replace(**changes)
        trainer = EmbeddedTrainer(config, run_dir, resume=True, show_progress=not args.quiet)
    else:
        if not args.config:
            raise ConfigError("give a preset or a config file (or --resume DIR)")
        overrides = list(args.set)
        if args.steps is not None:
            overrides.append(f"training_steps={args.steps}")
        if args.seed is not None:
            overrides.append(f"seed={args.seed}")
        if args.deterministic:
            overrides.append("deterministic=true")
        config = load_config(args.config, overrides)
        out = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}-seed{config.seed}"
        if (out / "config.yaml").is_file():  # a fresh start would overwrite that run's curves
            raise ConfigError(f"{out} holds a run already (config.yaml): continue it with --resume {out}, "
                              "or give another --out")
        trainer = EmbeddedTrainer(config, out, show_progress=not args.quiet)
    with stop_signals_interrupt():  # the trainer checkpoints on KeyboardInterrupt
        summary = trainer.run()
    print(json.dumps(summary))
    return 0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {value}")
    return value


def _bench(args: argparse.Namespace) -> int:
    if args.what == "services":
        from muzero_bench.bench_services import ACTOR_COUNTS, run_services_bench

        counts = tuple(int(n) for n in args.actors.split(",")) if args.actors else ACTOR_COUNTS
        print(json.dumps(run_services_bench(quick=args.quick, actor_counts=counts, seconds=args.seconds,
                                            replay_shards=args.replay_shards,
                                            games_per_call=args.games_per_call,
                                            samplers=args.samplers), indent=1))
        return 0
    from muzero_bench.bench_command import run_benchmarks

    print(json.dumps(run_benchmarks(quick=args.quick), indent=1))
    return 0


def _serve(args: argparse.Namespace) -> int:
    from services.runtime.settings import settings_from_args
    from services.serve import serve

    return serve(settings_from_args(args))


def _up(args: argparse.Namespace) -> int:
    from muzero_cli.up_command import run_up

    return run_up(args.config, args.actors, Path(args.out), args.redis_url, args.redis_prefix,
                  list(args.set), show_progress=not args.quiet, replay_shards=args.replay_shards)


HEALTH_HELP = "ask a service's gRPC health check (for container probes)"
HEALTH_DESCRIPTION = "Exits 0 when the service at --address answers SERVING, 1 otherwise."


def _health(args: argparse.Namespace) -> int:
    from services.runtime.health_probe import probe

    return probe(args.address, args.service, args.timeout, args.tls_ca)


def add_health_arguments(health: argparse.ArgumentParser) -> None:
    health.add_argument("--address", default="127.0.0.1:50051", help="host:port of the service")
    health.add_argument("--service", default="", help="service name to ask about ('' = the server)")
    health.add_argument("--timeout", type=float, default=3.0, help="seconds to wait for an answer")
    health.add_argument("--tls-ca", default=None, help="PEM certificates to trust when the service uses TLS")
    health.set_defaults(func=_health)


def _health_only(argv: list[str]) -> int:
    """`muzero health` without the rest of the command's parser, whose subcommands import numpy,
    the config and the services' settings: every container runs this probe every 15 s, and it
    costs a third of the CPU this way (0.2 s against 0.6 s here)."""
    parser = argparse.ArgumentParser(prog="muzero health", description=HEALTH_DESCRIPTION)
    add_health_arguments(parser)
    return _health(parser.parse_args(argv))


def build_parser() -> argparse.ArgumentParser:
    from muzero_core.config import PRESETS

    parser = argparse.ArgumentParser(prog="muzero", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    train = sub.add_parser(
        "train", help="train in one process (embedded mode)",
        description="Self-play, reanalysis, training and greedy evaluation in one process. "
        "Writes config.yaml, eval.csv (training_step,reward), eval_details.csv, metrics.csv, "
        "reward.png and checkpoints/ into the output directory.")
    train.add_argument("config", nargs="?", help=f"a preset ({', '.join(PRESETS)}) or a YAML file")
    train.add_argument("--steps", type=int, help="training steps after pretraining "
                       "(config key training_steps)")
    train.add_argument("--seed", type=int, help="random seed (config key seed)")
    train.add_argument("--out", help="output directory (default runs/<preset>-seed<seed>)")
    train.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a config key; repeatable, values read as YAML (every key, "
                       "its section, default and meaning: `muzero config`)")
    train.add_argument("--resume", metavar="DIR", help="continue a stopped run from its last checkpoint")
    train.add_argument("--deterministic", action="store_true",
                       help="exact reruns: acting, reanalysis and learning in one thread in a "
                       "fixed order (config key deterministic); the same seed gives the same "
                       "eval.csv and metrics.csv, resumed or not; slower")
    train.add_argument("--quiet", action="store_true", help="no progress bar")
    train.set_defaults(func=_train)

    bench = sub.add_parser(
        "bench", help="time search, self-play, learner and batch building; or the services",
        description="`muzero bench`: one JSON object of the core's throughputs (one process). "
        "`muzero bench services`: the distributed path on loopback (its own redis-server, the real "
        "replay and learner services): replay ingest from 1-256 simulated actors while a sampler "
        "takes batches, SampleBatch latency, the learner fed by replay against in-process, weights "
        "latency to followers, Redis bytes per position.")
    bench.add_argument("what", nargs="?", choices=["core", "services"], default="core",
                       help="core (default) or services")
    bench.add_argument("--quick", action="store_true", help="shorter timings (for tests)")
    bench.add_argument("--actors", help="services: simulated actor counts, comma-separated "
                       "(default 1,8,64,256)")
    bench.add_argument("--seconds", type=float, help="services: seconds per ingest measurement (default 8)")
    bench.add_argument("--replay-shards", type=int, default=1,
                       help="services: replay processes (one Redis, a key prefix each); the simulated "
                       "actors are dealt out over them, the sampler and the learner sample across all")
    bench.add_argument("--games-per-call", type=_positive_int, default=1,
                       help="services: games in one AddGames of a simulated actor (default 1; an "
                       "actor sends the games waiting for the push together, up to 16)")
    bench.add_argument("--samplers", type=_positive_int, default=1,
                       help="services: learner-like samplers beside the actors, a process each "
                       "(default 1; a learner keeps batches in flight, so one client in series "
                       "measures its own round trips rather than what the replay serves)")
    bench.set_defaults(func=_bench)

    from services.runtime.settings import add_serve_arguments

    serve = sub.add_parser(
        "serve", help="run one service of the distributed system",
        description="Runs one service (replay, learner, actor, reanalyze, evaluator) until SIGTERM. "
        "Each exposes gRPC health checking and Prometheus /metrics. Every flag can also be given "
        "as a MUZERO_* environment variable (for containers).")
    add_serve_arguments(serve)
    serve.set_defaults(func=_serve)

    up = sub.add_parser(
        "up", help="start every service as local processes on loopback",
        description="Starts replay, learner, evaluator, reanalyze and N actors on this machine "
        "(each its own process, talking gRPC over loopback) and stops them all on Ctrl-C (actors "
        "first, pushing their finished games), or when the last training step has been evaluated. "
        "Shows a progress bar built from the services' /metrics and a line when a service's health "
        "changes. The --out folder gets what `muzero train` writes (config.yaml, eval.csv, "
        "reward.png, checkpoints/) plus logs/ and services.json (for `muzero status --out`).")
    up.add_argument("config", help=f"a preset ({', '.join(PRESETS)}) or a YAML file")
    up.add_argument("--actors", type=int, default=2, help="number of actor processes (default 2)")
    up.add_argument("--redis-url", default=None,
                    help="the Redis to use; it must answer within 3 s (default: a redis-server "
                    "started for the run, append-only file and password in OUT/redis/, found again "
                    "by a run resumed from the folder; a machine-wide Redis is used only when "
                    "named here)")
    up.add_argument("--redis-prefix", default="muzero", help="key prefix of this run in Redis")
    up.add_argument("--replay-shards", type=int, default=1,
                    help="replay processes (default 1): each actor pushes to one by its name's hash, "
                    "the learner samples across all in proportion to priority; shard i keeps its "
                    "games under PREFIX-shard<i> in the same Redis")
    up.add_argument("--out", default="runs/up", help="logs, checkpoints and eval.csv (default runs/up)")
    up.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    up.add_argument("--quiet", action="store_true", help="no progress bar (log lines only)")
    up.set_defaults(func=_up)

    add_health_arguments(sub.add_parser("health", help=HEALTH_HELP, description=HEALTH_DESCRIPTION))

    from muzero_cli import config_command, images_command, status_command

    # the research tooling lives apart (muzero_research/); these three commands reach it
    from muzero_research import diagnose_command, experiment_command, report_command

    status = sub.add_parser(
        "status", help="health and rates of every service of a running system, as a table",
        description=status_command.DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    status_command.add_arguments(status)
    status.set_defaults(func=status_command.run)

    experiment = sub.add_parser(
        "experiment", help="a grid of variants x seeds of `muzero train` runs, in parallel",
        description="Runs every variant x seed of a grid (a preset: paper-cartpole, "
        "paper-lunarlander, or a YAML file) as `muzero train` subprocesses, up to --jobs at once. "
        "Rerunning skips finished runs and resumes interrupted ones. Writes the paper's results "
        "layout (<variant>/<env>/lr<weight>.csv) and the report.")
    experiment_command.add_arguments(experiment)
    experiment.set_defaults(func=experiment_command.run)

    report = sub.add_parser(
        "report", help="the paper's table and figures from a results folder",
        description="Mean and std of total reward over the final 500 training steps across seeds "
        "(the paper's table) and its four figures with bands across seeds, in report.md.")
    report_command.add_arguments(report)
    report.set_defaults(func=report_command.run)

    diagnose = sub.add_parser(
        "diagnose", help="state consistency and prediction errors when unrolling past K",
        description="Unrolls trained runs' dynamics for k = 0..3K on their stored replay: state "
        "consistency, reward and value errors, reconstruction error; tables and plots.")
    diagnose_command.add_arguments(diagnose)
    diagnose.set_defaults(func=diagnose_command.run)

    images = sub.add_parser(
        "images", help="build every container image offline (Debian packages, a host wheelhouse)",
        description=images_command.DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    images_command.add_arguments(images)
    images.set_defaults(func=images_command.run)

    config = sub.add_parser(
        "config", help="every config key by section, with its value and what it does",
        description=config_command.DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    config_command.add_arguments(config)
    config.set_defaults(func=config_command.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["health"]:
        return _health_only(argv[1:])
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    from muzero_core.config import ConfigError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"muzero: error: {exc}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as exc:
        if exc.name != "torch":
            raise
        # the services' image (muzero-ssl-search) leaves PyTorch out: only training needs it
        what = f"{args.command} {args.service}" if args.command == "serve" else args.command
        print(f"muzero: error: `muzero {what}` needs PyTorch (torch==2.13.0), which is not installed "
              "here: run it from the learner's image (muzero-ssl, not muzero-ssl-search) or "
              "`pip install torch==2.13.0`",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # whatever was interrupted has said what it kept (a checkpoint, a status file): no traceback
        print("muzero: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
