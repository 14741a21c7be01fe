"""`muzero up`: every service as a local process on loopback (services/launcher.py starts them),
watched through their own /metrics and health checks, with the same run folder as `muzero train`.

While it runs: one progress bar (training step, evaluation reward, learner steps/s, env steps/s
over all actors, replay size, weights lag), one log line whenever a service's health changes,
`reward.png` redrawn after each evaluation, `services.json` for `muzero status --out DIR`.
A service that exits is restarted (services/launcher.py: same ports and log, exponential
backoff), the run's own redis-server too. It ends when the evaluator has scored the last training
step, on Ctrl-C, SIGTERM or SIGHUP (a closed terminal), or (exit code 1) when one service crashes
5 times within 60 s. Killed outright (SIGKILL), it takes its processes with it: each gets SIGTERM
from the kernel (services/runtime/parent_death.py) and exits within seconds.

One `muzero up` per folder: it locks OUT/up.lock and every process it starts holds the lock too,
so a second one on the folder waits for the last of them to end (a killed run's, seconds) and
refuses if it does not (exit 2). Its Redis prefix is claimed for the run (services/runtime/run_claim.py):
a prefix another run holds is refused (exit 2), never shared.
Actors stop first and push their finished games (bounded), and the last lines say what each
actor pushed, over all its starts, and what it dropped. The games in Redis are then saved
beside the newest checkpoint, so `muzero diagnose` reads the folder like a `muzero train` one."""

from __future__ import annotations

import logging
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import redis
from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from muzero_cli.replay_export import export_replay
from muzero_cli.reward_plot import plot_rewards
from muzero_cli.run_info import write_run_config
from muzero_core.config import MuZeroConfig, load_config
from services.launcher import (
    ACTOR_SUMMARY,
    CrashLoop,
    Launched,
    LocalStack,
    RedisNotAvailable,
    choose_redis,
)
from services.runtime.folder_lock import FolderLock, FolderLocked
from services.runtime.local_redis import LocalRedis
from services.runtime.run_claim import RunConflict, claim_prefixes, run_id_of
from services.runtime.system_view import (
    SERVICES_FILE,
    UNREACHABLE,
    Endpoint,
    ServiceState,
    SystemFigures,
    collect,
    figures,
    format_table,
    progress_postfix,
    write_endpoints,
)

log = logging.getLogger("muzero.up")

REFRESH_S = 2.0
RUN_LOCK = "up.lock"
# how long a second `muzero up` on a folder waits for the first's processes to end: a killed
# run's services exit within serve.ORPHAN_EXIT_S of their SIGTERM, its redis-server at once
RUN_LOCK_WAIT_S = 30.0
STARTUP_GRACE_S = 120.0  # a service not answering yet is only reported after this long


@dataclass(frozen=True)
class ActorSummary:
    name: str
    pushed: int  # -1: no start of it said (all killed before they could)
    unacknowledged: int  # finished, not acknowledged by replay within the drain time
    dropped_unfinished: int
    starts: int = 1  # processes of it this run started (restarts after crashes included)
    unsaid: int = 0  # of those, how many ended without a summary (killed): their games uncounted


def endpoint_of(x: Launched) -> Endpoint:
    return Endpoint(x.name, x.kind, f"127.0.0.1:{x.grpc_port}", f"http://127.0.0.1:{x.metrics_port}/metrics")


def actor_summaries(stack: LocalStack) -> list[ActorSummary]:
    """Each actor's summary lines, one per process this run started, added up (a restarted
    run's log holds the lines of earlier runs too: only this run's starts are read)."""
    found = []
    for x in stack.launched:
        if x.kind != "actor":
            continue
        said = [m[-1] for _, text in x.logs_by_start() if (m := ACTOR_SUMMARY.findall(text))]
        if not said:
            found.append(ActorSummary(x.name, -1, -1, -1, len(x.starts), len(x.starts)))
            continue
        totals = [sum(int(m[i]) for m in said) for i in (1, 2, 3)]
        found.append(ActorSummary(x.name, *totals, len(x.starts), len(x.starts) - len(said)))
    return found


class LiveView:
    """The progress bar and the health-change lines, from one `collect()` per refresh."""

    def __init__(self, config: MuZeroConfig, endpoints: list[Endpoint], out: Path, show: bool) -> None:
        self.config, self.endpoints, self.out = config, endpoints, out
        self.health: dict[str, str] = {}  # as last logged
        self.misses: dict[str, int] = {}  # checks in a row it did not answer
        self.started = time.monotonic()
        self.evaluated_step: float | None = None
        self.bar = tqdm(total=config.training_steps, disable=not show, unit="step", dynamic_ncols=True,
                        desc="training step")

    def _health_changes(self, states: list[ServiceState]) -> None:
        """One line when a service's health changes. Not answering counts once seen twice in a
        row (a busy service can miss one check), and not at all while a service starts."""
        starting = time.monotonic() - self.started < STARTUP_GRACE_S
        for s in states:
            name = s.endpoint.name
            if s.health == UNREACHABLE:
                self.misses[name] = self.misses.get(name, 0) + 1
                if (name not in self.health and starting) or self.misses[name] < 2:
                    continue
            else:
                self.misses[name] = 0
            if s.health != self.health.get(name):
                why = f" ({s.problem})" if s.problem and s.health != "SERVING" else ""
                log.info("%s: %s%s", name, s.health, why)
                self.health[name] = s.health

    def refresh(self) -> tuple[list[ServiceState], SystemFigures]:
        states = collect(self.endpoints, timeout=2.0)
        self._health_changes(states)
        f = figures(states)
        if f.training_step is not None:
            self.bar.n = int(f.training_step)  # a restarted learner resumes: n may only be set
        self.bar.set_postfix(progress_postfix(f), refresh=True)
        if f.evaluated_step is not None and f.evaluated_step != self.evaluated_step:
            self.evaluated_step = f.evaluated_step
            log.info("training step %d: evaluation reward %.1f", f.evaluated_step, f.reward)
            self.plot()
        return states, f

    def plot(self) -> None:
        if (self.out / "eval.csv").exists():
            plot_rewards(self.out / "eval.csv", self.out / "reward.png",
                         title=f"{self.config.env_id} (muzero up)")

    def close(self) -> None:
        self.bar.close()


def claim_run(stack: LocalStack, out: Path, own_redis: LocalRedis | None) -> None:
    """Claims the stack's prefixes in its Redis for this folder's run (RunConflict if another
    run holds one)."""
    client = redis.Redis.from_url(stack.redis_url, socket_connect_timeout=5, socket_timeout=5)
    try:
        claim_prefixes(client, [prefix for _, prefix in stack.shards()], run_id_of(out), out,
                       stack.redis_url.split("@")[-1], own_redis is not None)
    finally:
        client.close()


def run_up(preset: str, actors: int, out: Path, redis_url: str | None, redis_prefix: str,
           overrides: list[str], show_progress: bool = True, replay_shards: int = 1) -> int:
    config = load_config(preset, overrides)  # fail here, with the key named, not in five logs
    if replay_shards < 1:
        log.error("--replay-shards must be 1 or more, got %d", replay_shards)
        return 2
    lock = FolderLock(out / RUN_LOCK)
    try:  # held until this process and every one it starts (redis-server included) have ended
        lock.acquire(RUN_LOCK_WAIT_S, f"another `muzero up` on {out} (or a process it started)")
    except FolderLocked as exc:
        log.error("%s", exc)
        return 2
    assert lock.fd is not None
    try:
        redis_url, own_redis = choose_redis(redis_url, out, inherit_fds=(lock.fd,))
    except RedisNotAvailable as exc:
        log.error("%s", exc)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    write_run_config(config, out, resumed=(out / "checkpoints").is_dir())
    stack = LocalStack(preset, actors, out, redis_url, redis_prefix, overrides, redis=own_redis,
                       replay_shards=replay_shards, inherit_fds=(lock.fd,))
    try:
        claim_run(stack, out, own_redis)
    except (RunConflict, redis.RedisError) as exc:
        log.error("%s", exc)
        if own_redis is not None:
            own_redis.stop()
        return 2
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):  # SIGHUP: the terminal closed
        signal.signal(sig, lambda *_: stop.set())
    stack.start()
    endpoints = [endpoint_of(x) for x in stack.launched]
    write_endpoints(out / SERVICES_FILE, endpoints,
                    {"redis": redis_url.split("@")[-1],
                     "prefix": ",".join(prefix for _, prefix in stack.shards())})
    code = 0
    with logging_redirect_tqdm():
        view = LiveView(config, endpoints, out, show_progress)
        try:
            while not stop.wait(REFRESH_S):
                try:
                    stack.supervise()  # restarts what exited, with backoff
                except CrashLoop as exc:
                    log.error("%s: stopping the run", exc)
                    code = 1
                    break
                states, f = view.refresh()
                if f.evaluated_step is not None and f.evaluated_step >= config.training_steps:
                    log.info("the last training step is evaluated: done")
                    log.info("final picture:\n%s", format_table(states))
                    stop.set()
        finally:
            view.close()
            log.info("stopping all services (actors first: they push their finished games)")
            stack.stop()
            summaries = actor_summaries(stack)
            for s in summaries:
                if s.pushed < 0:
                    log.warning("%s: no summary in its log (killed before it could write one)", s.name)
                    continue
                log.info("%s pushed %d games; %d finished games unacknowledged, %d unfinished dropped",
                         s.name, s.pushed, s.unacknowledged, s.dropped_unfinished)
                if s.starts > 1:
                    log.info("%s: started %d times; %d of them killed before saying what they pushed "
                             "(their games are in Redis, not in these figures)", s.name, s.starts, s.unsaid)
            said = [s for s in summaries if s.pushed >= 0]
            log.info("actors: %d games pushed in all, %d finished games unacknowledged, %d unfinished "
                     "dropped", sum(s.pushed for s in said), sum(s.unacknowledged for s in said),
                     sum(s.dropped_unfinished for s in said))
            view.plot()
            try:
                export_replay(config, redis_url, [prefix for _, prefix in stack.shards()],
                              out / "checkpoints")
            except (ConnectionError, OSError, ValueError) as exc:
                log.warning("could not save replay's games for `muzero diagnose`: %s", exc)
            if own_redis is not None:
                own_redis.stop()
                log.info("stopped the run's redis-server (its games stay in %s)", own_redis.directory)
    return code
