"""The whole set of services as local processes on loopback, stopped together (what `muzero up`
runs; muzero_cli/up_command.py watches them).

Each service is the same `muzero serve NAME` command a container runs; logs go to DIR/logs/.
`stop()` ends actors first (they push their finished games) and replay last.

Redis: an explicit --redis-url must answer within a few seconds, or `muzero up` stops with the
URL named. Without one, the machine's Redis at the default URL is used when it answers, else a
redis-server of the run's own starts (AOF in DIR/redis/, loopback, a free port) and stops at the
end; a run resumed from the same folder finds its games in that AOF."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from muzero_core.config import load_config
from services.local_redis import LocalRedis, ping
from services.ports import free_port

log = logging.getLogger("muzero.up")

# actors first (they push their finished games to a replay that is still up), replay last (the
# learner's last priorities and reanalyze's last targets land); each group stops in parallel
STOP_ORDER = (("actor",), ("reanalyze", "evaluator", "learner"), ("replay",))
ESSENTIAL = ("replay", "learner")
# where `muzero up` looks for a running Redis before it starts its own
DEFAULT_REDIS_URL = os.environ.get("MUZERO_DEFAULT_REDIS_URL", "redis://127.0.0.1:6379/0")
REDIS_ANSWER_S = 3.0  # how long an explicit --redis-url gets to answer


class RedisNotAvailable(RuntimeError):
    """No Redis to use: the message names the URL and what to do."""


def choose_redis(redis_url: str | None, out: Path) -> tuple[str, LocalRedis | None]:
    """(the URL replay uses, the redis-server started for it or None)."""
    if redis_url is not None:
        problem = ping(redis_url, REDIS_ANSWER_S)
        if problem is not None:
            shown = redis_url.split("@")[-1]  # never log a password
            raise RedisNotAvailable(f"no Redis answers at {shown} ({problem}): start it, or leave out "
                                    "--redis-url and `muzero up` starts a redis-server of its own")
        return redis_url, None
    if ping(DEFAULT_REDIS_URL, 1.0) is None:
        log.info("using the Redis at %s", DEFAULT_REDIS_URL)
        return DEFAULT_REDIS_URL, None
    try:
        own = LocalRedis(out / "redis").start()
    except RuntimeError as exc:
        raise RedisNotAvailable(f"no Redis answers at {DEFAULT_REDIS_URL}, and {exc}") from exc
    log.info("no Redis at %s: started redis-server on 127.0.0.1:%d (append-only file in %s), "
             "stopped at the end", DEFAULT_REDIS_URL, own.port, own.directory)
    return own.url, own


@dataclass
class Launched:
    name: str
    kind: str
    process: subprocess.Popen
    grpc_port: int
    metrics_port: int
    log_path: Path


def service_command(kind: str, preset: str, overrides: list[str], grpc_port: int, metrics_port: int,
                    extra: list[str]) -> list[str]:
    command = [sys.executable, "-m", "muzero_cli.main", "serve", kind, "--preset", preset,
               "--grpc-port", str(grpc_port), "--metrics-port", str(metrics_port)]
    for item in overrides:
        command += ["--set", item]
    return command + extra


class LocalStack:
    """Starts replay, learner, evaluator, reanalyze and N actors; `stop()` ends them all."""

    def __init__(self, preset: str, actors: int, out: Path, redis_url: str, redis_prefix: str,
                 overrides: list[str], env: dict[str, str] | None = None) -> None:
        self.preset, self.actors, self.out = preset, actors, out
        self.overrides = overrides
        self.redis_url, self.redis_prefix = redis_url, redis_prefix
        self.env = {**os.environ, **(env or {})}
        # with reanalyze=false replay hands out nothing: no process to start for it
        self.with_reanalyze = load_config(preset, overrides).reanalyze
        self.launched: list[Launched] = []
        self.ports = {"replay": free_port(), "learner": free_port(), "evaluator": free_port()}

    def start(self) -> None:
        (self.out / "logs").mkdir(parents=True, exist_ok=True)
        replay = f"127.0.0.1:{self.ports['replay']}"
        learner = f"127.0.0.1:{self.ports['learner']}"
        links = ["--replay-address", replay, "--learner-address", learner]
        self._launch("replay", "replay", self.ports["replay"],
                     ["--redis-url", self.redis_url, "--redis-prefix", self.redis_prefix])
        self._launch("learner", "learner", self.ports["learner"],
                     links + ["--checkpoint-dir", str(self.out / "checkpoints"), "--out", str(self.out)])
        self._launch("evaluator", "evaluator", self.ports["evaluator"], links + ["--out", str(self.out)])
        if self.with_reanalyze:
            self._launch("reanalyze", "reanalyze", free_port(), links)
        for i in range(self.actors):
            self._launch(f"actor-{i}", "actor", free_port(), links + ["--actor-id", f"actor-{i}"])

    def _launch(self, name: str, kind: str, grpc_port: int, extra: list[str]) -> Launched:
        metrics_port = free_port()
        log_path = self.out / "logs" / f"{name}.log"
        command = service_command(kind, self.preset, self.overrides, grpc_port, metrics_port, extra)
        with open(log_path, "ab") as log_file:
            process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, env=self.env,
                                       start_new_session=True)
        launched = Launched(name, kind, process, grpc_port, metrics_port, log_path)
        self.launched.append(launched)
        log.info("%s: pid %d, gRPC 127.0.0.1:%d, metrics http://127.0.0.1:%d/metrics, log %s", name,
                 process.pid, grpc_port, metrics_port, log_path)
        return launched

    def find(self, name: str) -> Launched:
        return next(x for x in self.launched if x.name == name)

    def dead(self) -> list[Launched]:
        return [x for x in self.launched if x.process.poll() is not None]

    def stop(self, timeout: float = 20.0) -> None:
        for kinds in STOP_ORDER:
            group = [x for x in self.launched if x.kind in kinds and x.process.poll() is None]
            for x in group:
                x.process.send_signal(signal.SIGTERM)
            deadline = time.monotonic() + timeout
            for x in group:
                try:
                    x.process.wait(max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    log.warning("%s did not stop in %.0f s: killing it", x.name, timeout)
                    x.process.kill()
                    x.process.wait()
