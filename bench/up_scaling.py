"""Real actors through the whole system: `muzero up` with 1, 2, 4 ... actor processes, with and
without the rate limiter, and what the system then sustains: environment steps per second summed
over the actors, and learner steps per second, each from the services' own counters
(muzero_actor_env_steps_total, muzero_learner_steps_total) over a measured window after training
has started. Prints one JSON object.

    .venv/bin/python bench/up_scaling.py --actors 1,2,4 --ratios 0,1.5 --seconds 30

Every configuration gets a fresh run folder, its own key prefix in a redis-server of the
script's own (no append-only file), and is stopped with Ctrl-C's path (SIGINT) before the next.
On a small machine the actors, the learner and the replay share the cores: the figures say what
this machine sustains, not what each part would alone (see `muzero bench services` for that)."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from services.runtime.local_redis import LocalRedis
from services.runtime.system_view import SERVICES_FILE, ServiceState, collect, read_endpoints

START_TIMEOUT_S = 180.0
STOP_TIMEOUT_S = 90.0


def _totals(states: list[ServiceState]) -> tuple[float | None, float, int]:
    """(learner steps, env steps summed over the actors, actors that answered)."""
    learner = next((s.value("muzero_learner_steps_total") for s in states
                    if s.endpoint.kind == "learner"), None)
    actors = [v for s in states if s.endpoint.kind == "actor"
              and (v := s.value("muzero_actor_env_steps_total")) is not None]
    return learner, sum(actors), len(actors)


def _wait(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(1.0)
    raise TimeoutError(f"{what} not within {timeout:.0f} s")


def measure(actors: int, ratio: float, seconds: float, warmup: float, redis_url: str,
            folder: Path) -> dict:
    out = folder / f"actors{actors}-ratio{ratio}"
    command = [sys.executable, "-m", "muzero_cli.main", "up", "cartpole", "--actors", str(actors),
               "--out", str(out), "--redis-url", redis_url,
               "--redis-prefix", f"scaling-{actors}-{ratio}", "--quiet",
               "--set", "training_steps=100000000", "--set", f"train_steps_per_env_step={ratio}"]
    log_path = folder / f"{out.name}.log"
    with open(log_path, "wb") as log_file:
        process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT)
    try:
        endpoints = _wait(lambda: (out / SERVICES_FILE).is_file() and read_endpoints(out / SERVICES_FILE),
                          START_TIMEOUT_S, "services.json")
        _wait(lambda: (_totals(collect(endpoints))[0] or 0) > 0, START_TIMEOUT_S, "a first learner step")
        time.sleep(warmup)
        learner0, env0, _ = _totals(collect(endpoints))
        t0 = time.monotonic()
        time.sleep(seconds)
        learner1, env1, answered = _totals(collect(endpoints))
        elapsed = time.monotonic() - t0
    finally:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            process.send_signal(signal.SIGINT)
            process.wait(30)
    learner_rate = (learner1 - learner0) / elapsed if None not in (learner0, learner1) else None
    env_rate = (env1 - env0) / elapsed
    return {"actors": actors, "train_steps_per_env_step": ratio, "window_s": round(elapsed, 1),
            "actors_answering": answered, "env_steps_per_s": round(env_rate, 1),
            "learner_steps_per_s": round(learner_rate, 2) if learner_rate is not None else None,
            "learner_steps_per_env_step": (round(learner_rate / env_rate, 4)
                                           if learner_rate and env_rate else None),
            "exit_code": process.returncode}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--actors", default="1,2,4", help="actor process counts (default 1,2,4)")
    parser.add_argument("--ratios", default="0,1.5",
                        help="train_steps_per_env_step values: 0 = no rate limit (default 0,1.5)")
    parser.add_argument("--seconds", type=float, default=30.0, help="measured window per configuration")
    parser.add_argument("--warmup", type=float, default=10.0,
                        help="seconds after the first learner step before measuring")
    args = parser.parse_args()
    counts = [int(x) for x in args.actors.split(",")]
    ratios = [float(x) for x in args.ratios.split(",")]
    with tempfile.TemporaryDirectory(prefix="up-scaling-") as tmp:
        folder = Path(tmp)
        redis = LocalRedis(folder / "redis", appendonly=False).start()
        try:
            runs = []
            for ratio in ratios:
                for count in counts:
                    runs.append(measure(count, ratio, args.seconds, args.warmup, redis.url, folder))
                    print(json.dumps(runs[-1]), file=sys.stderr, flush=True)
        finally:
            redis.stop()
    print(json.dumps({"machine": {"cpus": os.cpu_count(), "load_average": os.getloadavg()},
                      "config": "cartpole preset (32 envs per actor, 50 simulations, batch 128)",
                      "runs": runs}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
