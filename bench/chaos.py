"""The long chaos run: every few seconds a random service or Redis is SIGKILLed or frozen
(SIGSTOP, then SIGCONT 1-3 s later) while the launcher's restart policy brings back what died;
at the end, the checks of tests/test_chaos.py (muzero_bench/chaos.py, shared): every acknowledged
game in Redis exactly once, no orphan keys, weights version and checkpointed step never back,
training progressed, everything SERVING again.

    nice -n 10 flock /tmp/muzero_heavy.lock .venv/bin/python bench/chaos.py --minutes 10 --actors 8

Prints one JSON object (faults by kind, games acknowledged/stored/lost/duplicated, orphan keys,
longest stall, learner steps, wall) and exits 1 when a check failed (listed under "failures").
Logs, checkpoints and Redis' append-only file stay in --out."""

from __future__ import annotations

import argparse
import logging
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run as a script from anywhere

from muzero_bench.chaos import CHAOS_OVERRIDES, ChaosRun, ChaosSettings  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0,
                        help="how long faults are injected (default 10)")
    parser.add_argument("--actors", type=int, default=8, help="actor processes (default 8)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the fault schedule (default 0)")
    parser.add_argument("--out", type=Path, default=None,
                        help="run folder (logs, checkpoints, Redis' AOF); default: a temporary one, removed")
    parser.add_argument("--gap", type=float, nargs=2, default=(3.0, 6.0), metavar=("MIN", "MAX"),
                        help="seconds between faults, uniform (default 3 6)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="config override on top of the chaos config (repeatable)")
    parser.add_argument("--quiet", action="store_true", help="only the JSON line")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    out = args.out or Path(tempfile.mkdtemp(prefix="muzero-chaos-"))
    if args.out is not None and (out / "checkpoints").exists():
        parser.error(f"{out} holds an earlier run (checkpoints/): give an empty or new --out")
    settings = ChaosSettings(seconds=args.minutes * 60, actors=args.actors, seed=args.seed,
                             gap_s=tuple(args.gap))
    try:
        report = ChaosRun(out, settings, [*CHAOS_OVERRIDES, *args.set]).run()
    finally:
        if args.out is None:
            shutil.rmtree(out, ignore_errors=True)
    print(report.json_line(), flush=True)
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
