"""The whole set of services as local processes on loopback, stopped together (what `muzero up`
runs; muzero_cli/up_command.py watches them).

Each service is the same `muzero serve NAME` command a container runs; logs go to DIR/logs/.
`stop()` ends actors first (they push their finished games) and replay last.

Redis: an explicit --redis-url must answer within a few seconds, or `muzero up` stops with the
URL named. Without one, a redis-server of the run's own starts (AOF in DIR/redis/, loopback, a
free port, a password of the run's own in DIR/redis/password) and stops at the end; a run resumed
from the same folder finds its games in that AOF. Whatever Redis answers at the machine's
default URL is never used unasked: it may be someone else's. Replay gets the URL (with its
password) in its environment, not on its command line.

Every child dies with the process that started it (parent_death.py: SIGTERM when it goes, even
by SIGKILL) and holds the descriptors in `inherit_fds` (`muzero up`'s run-folder lock).

Restarts, as an orchestrator would do them: `supervise()` (called from `muzero up`'s loop)
relaunches a service that exited while the stack was not stopping, with the same name, ports,
arguments and log file (appended to, after a line saying which start it is), after a backoff
that doubles with each crash of that service in the last CRASH_WINDOW_S; the run's own
redis-server likewise (same port, same append-only file). CRASH_LOOP_CRASHES exits of one
service within CRASH_WINDOW_S, or one exit with CONFIG_ERROR_EXIT, raise CrashLoop: restarting
it again would not help."""

from __future__ import annotations

import logging
import os
import re
import signal
import subprocess
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from muzero_core.config import load_config
from services.actor import SUMMARY_PREFIX
from services.runtime.local_redis import LocalRedis, ping
from services.runtime.parent_death import EXIT_WITH_PARENT_ENV, die_with_parent
from services.runtime.ports import free_port
from services.runtime.redis_password import run_password

log = logging.getLogger("muzero.up")

# actors first (they push their finished games to a replay that is still up), replay last (the
# learner's last priorities and reanalyze's last targets land); each group stops in parallel
STOP_ORDER = (("actor",), ("reanalyze", "evaluator", "learner"), ("replay",))
ESSENTIAL = ("replay", "learner")
REDIS_ANSWER_S = 3.0  # how long an explicit --redis-url gets to answer
REDIS_NAME = "redis"  # the run's own redis-server, as supervise() names it
# the restart policy: the first restart after RESTART_BACKOFF_S, doubling with each crash of the
# same service within CRASH_WINDOW_S (up to RESTART_BACKOFF_MAX_S); the CRASH_LOOP_CRASHES-th
# crash within that window stops the run
RESTART_BACKOFF_S = 0.5
RESTART_BACKOFF_MAX_S = 30.0
CRASH_WINDOW_S = 60.0
CRASH_LOOP_CRASHES = 5
# a service exiting with 2 said its configuration is wrong (a bad flag or value, another run's
# games under the prefix): restarting cannot mend that, and on a slow machine its restarts could
# be too far apart ever to count as a crash loop
CONFIG_ERROR_EXIT = 2
# an actor's last line (services/actor.py): what that process had acknowledged when it stopped
ACTOR_SUMMARY = re.compile(re.escape(SUMMARY_PREFIX)
                           + r"(\S+) pushed=(\d+) unacknowledged=(\d+) dropped_unfinished=(\d+)")


class RedisNotAvailable(RuntimeError):
    """No Redis to use: the message names the URL and what to do."""


class CrashLoop(RuntimeError):
    """A service crashed CRASH_LOOP_CRASHES times within CRASH_WINDOW_S, or exited with
    CONFIG_ERROR_EXIT: the message says which and where its log is."""


def choose_redis(redis_url: str | None, out: Path,
                 inherit_fds: tuple[int, ...] = ()) -> tuple[str, LocalRedis | None]:
    """(the URL replay uses, the redis-server started for it or None). Only that one is ours to
    restart: an explicit Redis belongs to its operator. `inherit_fds`: kept open by our
    redis-server too (the run folder's lock)."""
    if redis_url is not None:
        problem = ping(redis_url, REDIS_ANSWER_S)
        if problem is not None:
            shown = redis_url.split("@")[-1]  # never log a password
            raise RedisNotAvailable(f"no Redis answers at {shown} ({problem}): start it, or leave out "
                                    "--redis-url and `muzero up` starts a redis-server of its own")
        return redis_url, None
    directory = out / "redis"
    try:
        own = LocalRedis(directory, password=run_password(directory), inherit_fds=inherit_fds).start()
    except RuntimeError as exc:
        raise RedisNotAvailable(f"the run's own redis-server does not start: {exc} (or give --redis-url "
                                "of a Redis to use)") from exc
    log.info("started redis-server on 127.0.0.1:%d (the run's own: append-only file and password in %s), "
             "stopped at the end", own.port, own.directory)
    return own.url, own


@dataclass
class Launched:
    name: str
    kind: str
    process: subprocess.Popen
    grpc_port: int
    metrics_port: int
    log_path: Path
    extra: list[str] = field(default_factory=list)  # its own flags, given again on a restart
    # (pid, size of the log before that start), one per start: each start's own lines are
    # log[offset:next offset] (the previous process is dead before the next one starts)
    starts: list[tuple[int, int]] = field(default_factory=list)

    @property
    def restarts(self) -> int:
        return len(self.starts) - 1

    def logs_by_start(self) -> list[tuple[int, str]]:
        """(pid, what that process wrote) for each start by this stack, oldest first."""
        if not self.log_path.exists():
            return [(pid, "") for pid, _ in self.starts]
        data = self.log_path.read_bytes()
        ends = [offset for _, offset in self.starts[1:]] + [len(data)]
        return [(pid, data[offset:end].decode(errors="replace"))
                for (pid, offset), end in zip(self.starts, ends)]


@dataclass
class _Crashes:
    """One supervised process's recent exits and its pending restart."""

    times: deque[float] = field(default_factory=deque)  # monotonic times, within CRASH_WINDOW_S
    restart_at: float | None = None  # when the pending restart is due; None: none pending
    restarts: int = 0


def ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def restart_delay(crashes_in_window: int) -> float:
    return min(RESTART_BACKOFF_MAX_S, RESTART_BACKOFF_S * 2 ** max(0, crashes_in_window - 1))


def service_command(kind: str, preset: str, overrides: list[str], grpc_port: int, metrics_port: int,
                    extra: list[str]) -> list[str]:
    command = [sys.executable, "-m", "muzero_cli.main", "serve", kind, "--preset", preset,
               "--grpc-port", str(grpc_port), "--metrics-port", str(metrics_port)]
    for item in overrides:
        command += ["--set", item]
    return command + extra


class LocalStack:
    """Starts replay, learner, evaluator, reanalyze and N actors; `supervise()` restarts what
    died; `stop()` ends them all. `redis`: the run's own redis-server, supervised with them."""

    def __init__(self, preset: str, actors: int, out: Path, redis_url: str, redis_prefix: str,
                 overrides: list[str], env: dict[str, str] | None = None,
                 redis: LocalRedis | None = None, replay_shards: int = 1,
                 inherit_fds: tuple[int, ...] = ()) -> None:
        if replay_shards < 1:
            raise ValueError(f"replay shards must be 1 or more, got {replay_shards}")
        self.preset, self.actors, self.out = preset, actors, out
        self.replay_shards = replay_shards
        self.overrides = overrides
        self.redis_url, self.redis_prefix = redis_url, redis_prefix
        self.redis = redis
        self.inherit_fds = inherit_fds
        # each service exits once `muzero up` is gone (services/serve.py)
        self.env = {**os.environ, **(env or {}), EXIT_WITH_PARENT_ENV: "1"}
        # with reanalyze=false replay hands out nothing: no process to start for it
        self.with_reanalyze = load_config(preset, overrides).reanalyze
        self.launched: list[Launched] = []
        self.ports = {"learner": free_port(), "evaluator": free_port(),
                      **{name: free_port() for name, _ in self.shards()}}
        self.crashes: dict[str, _Crashes] = {}
        self.stopping = False

    def shards(self) -> list[tuple[str, str]]:
        """(name, Redis key prefix) of each replay shard: one "replay" under the run's prefix, or
        replay-0.. under prefix-shard0.."""
        if self.replay_shards == 1:
            return [("replay", self.redis_prefix)]
        return [(f"replay-{i}", f"{self.redis_prefix}-shard{i}") for i in range(self.replay_shards)]

    def start(self) -> None:
        (self.out / "logs").mkdir(parents=True, exist_ok=True)
        replay = ",".join(f"127.0.0.1:{self.ports[name]}" for name, _ in self.shards())
        learner = f"127.0.0.1:{self.ports['learner']}"
        links = ["--replay-address", replay, "--learner-address", learner]
        for name, prefix in self.shards():  # the URL (it may hold a password) in the environment
            self._launch(name, "replay", self.ports[name], ["--redis-prefix", prefix])
        self._launch("learner", "learner", self.ports["learner"],
                     links + ["--checkpoint-dir", str(self.out / "checkpoints"), "--out", str(self.out)])
        self._launch("evaluator", "evaluator", self.ports["evaluator"], links + ["--out", str(self.out)])
        if self.with_reanalyze:
            self._launch("reanalyze", "reanalyze", free_port(), links)
        shards = [f"127.0.0.1:{self.ports[name]}" for name, _ in self.shards()]
        for i in range(self.actors):  # dealt out in turn: every shard gets actors (a hash may not)
            own = ["--replay-address", shards[i % len(shards)], "--learner-address", learner]
            self._launch(f"actor-{i}", "actor", free_port(), own + ["--actor-id", f"actor-{i}"])

    def _spawn(self, kind: str, grpc_port: int, metrics_port: int, extra: list[str], log_path: Path,
               note: str | None) -> tuple[subprocess.Popen, int]:
        """(the process, the size of its log before it started), appending to the log."""
        command = service_command(kind, self.preset, self.overrides, grpc_port, metrics_port, extra)
        with open(log_path, "ab") as log_file:
            offset = log_file.tell()
            if note:  # so that a reader of the log sees where one process ends and the next begins
                log_file.write(f"--- muzero up: {note} ---\n".encode())
                log_file.flush()
            # a session of its own: Ctrl-C reaches `muzero up` alone, which stops them in order;
            # the parent-death signal ends it when `muzero up` goes without doing so (SIGKILL)
            env = {**self.env, "MUZERO_REDIS_URL": self.redis_url} if kind == "replay" else {
                # the others are given their replay addresses, and no Redis: not even a URL the
                # user's shell has (it would send them to the shard registry, shard_registry.py)
                k: v for k, v in self.env.items() if k != "MUZERO_REDIS_URL"}
            process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, env=env,
                                       start_new_session=True, pass_fds=self.inherit_fds,
                                       preexec_fn=die_with_parent(signal.SIGTERM))
        return process, offset

    def _launch(self, name: str, kind: str, grpc_port: int, extra: list[str]) -> Launched:
        metrics_port = free_port()
        log_path = self.out / "logs" / f"{name}.log"
        process, offset = self._spawn(kind, grpc_port, metrics_port, extra, log_path, None)
        launched = Launched(name, kind, process, grpc_port, metrics_port, log_path, list(extra),
                            [(process.pid, offset)])
        self.launched.append(launched)
        log.info("%s: pid %d, gRPC 127.0.0.1:%d, metrics http://127.0.0.1:%d/metrics, log %s", name,
                 process.pid, grpc_port, metrics_port, log_path)
        return launched

    def relaunch(self, x: Launched) -> None:
        """The same service again: same name, ports, arguments and log file."""
        note = (f"restart {x.restarts + 1} of {x.name} (the previous process exited with code "
                f"{x.process.returncode})")
        x.process, offset = self._spawn(x.kind, x.grpc_port, x.metrics_port, x.extra, x.log_path, note)
        x.starts.append((x.process.pid, offset))
        # the form of the first start's line ("NAME: pid N,"): readers of the log find both
        log.info("%s: pid %d, restarted (same ports, log appended to %s)", x.name, x.process.pid, x.log_path)

    def find(self, name: str) -> Launched:
        return next(x for x in self.launched if x.name == name)

    def dead(self) -> list[Launched]:
        return [x for x in self.launched if x.process.poll() is not None]

    def supervise(self, now: float | None = None) -> list[str]:
        """One round of the restart policy: notes each exit, restarts what is due. Returns the
        names restarted; raises CrashLoop when one service keeps crashing. Call it often (the
        restart delays are measured from the exit it first saw)."""
        if self.stopping:
            return []
        now = time.monotonic() if now is None else now
        restarted = []
        watched: list[tuple[str, int | None, Path]] = [
            (x.name, x.process.poll(), x.log_path) for x in self.launched]
        if self.redis is not None and self.redis.process is not None:
            watched.append((REDIS_NAME, self.redis.process.poll(), self.redis.directory / "redis.log"))
        for name, code, log_path in watched:
            if code is None:
                continue
            state = self.crashes.setdefault(name, _Crashes())
            if code == CONFIG_ERROR_EXIT and name != REDIS_NAME:
                raise CrashLoop(f"{name} exited with code {code}, a configuration error that a restart "
                                f"cannot mend: see {log_path}")
            if state.restart_at is None:  # an exit not seen before
                state.times.append(now)
                while state.times and now - state.times[0] > CRASH_WINDOW_S:
                    state.times.popleft()
                if len(state.times) >= CRASH_LOOP_CRASHES:
                    raise CrashLoop(f"{name} exited {len(state.times)} times within {CRASH_WINDOW_S:.0f} s "
                                    f"(last with code {code}): not restarting it again; see {log_path}")
                delay = restart_delay(len(state.times))
                state.restart_at = now + delay
                log.warning("%s exited with code %s: restarting in %.1f s (%s restart; log %s)", name, code,
                            delay, ordinal(state.restarts + 1), log_path)
            if now >= state.restart_at:
                state.restart_at = None
                state.restarts += 1
                if name == REDIS_NAME:
                    assert self.redis is not None
                    self.redis.launch()  # same port, same append-only file; replay waits for it
                    log.info("redis: pid %d, restarted on port %d", self.redis.process.pid, self.redis.port)
                else:
                    self.relaunch(self.find(name))
                restarted.append(name)
        return restarted

    def stop(self, timeout: float = 20.0) -> None:
        self.stopping = True  # no restart from here on
        if self.redis is not None and self.redis.exited:
            try:  # it died and its restart was not due yet: the actors' last games need it
                self.redis.start()
            except RuntimeError as exc:
                log.warning("the run's redis-server does not start again: %s", exc)
        for kinds in STOP_ORDER:
            group = [x for x in self.launched if x.kind in kinds and x.process.poll() is None]
            for x in group:
                x.process.send_signal(signal.SIGTERM)
                x.process.send_signal(signal.SIGCONT)  # a frozen process would never see the SIGTERM
            deadline = time.monotonic() + timeout
            for x in group:
                try:
                    x.process.wait(max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    log.warning("%s did not stop in %.0f s: killing it", x.name, timeout)
                    x.process.kill()
                    x.process.wait()
