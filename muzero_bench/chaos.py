"""Chaos runs: a `LocalStack` (real processes, real gRPC) and a redis-server of its own (AOF,
fsync on every write), a seeded schedule of SIGKILLs and freezes (SIGSTOP, SIGCONT 1-3 s later)
of a random service or Redis while the stack's restart policy (`LocalStack.supervise()`) brings
back what died; then the checks: every acknowledged game in Redis once, no orphan keys, learner
step and weights version never backwards, training progressed, everything SERVING at the end.

Shared by tests/test_chaos.py (a short run in the suite) and bench/chaos.py (the long one): both
call `ChaosRun(...).run()` and read its `ChaosReport` (figures for the JSON line, and failures,
each a sentence; none in a good run)."""

from __future__ import annotations

import json
import logging
import os
import random
import re
import signal
import subprocess
import threading
import time
import urllib.error
import urllib.request
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import redis

from muzero_core.config import load_config
from services.launcher import (
    ACTOR_SUMMARY,
    CRASH_LOOP_CRASHES,
    CRASH_WINDOW_S,
    CrashLoop,
    Launched,
    LocalStack,
)
from services.runtime.local_redis import LocalRedis, ping
from services.runtime.system_view import Endpoint, check_health, parse_metrics

log = logging.getLogger("muzero.chaos")

REDIS = "redis"
KILL, FREEZE = "kill", "freeze"
# what a fault picks from, each as likely as the others (an actor: then one of them)
CATEGORIES = ("replay", "learner", "evaluator", "reanalyze", "actor", REDIS)
# the suite's small CartPole config (tests/service_helpers.py TINY) with what a chaos run needs:
# a window no run fills (every stored game can be checked: none evicted) and frequent checkpoints
CHAOS_OVERRIDES = ["num_simulations=8", "num_envs=4", "batch_size=32", "unroll_steps=5", "td_steps=10",
                   "min_replay_positions=200", "eval_interval=40", "eval_episodes=2",
                   "max_episode_steps=100", "training_steps=10000000", "replay_buffer_size=1000000",
                   "checkpoint_interval=20"]
TICK_S = 0.1  # the run loop: supervision, SIGCONTs and faults happen on this beat
SAMPLE_S = 0.5  # the monitor's scrape interval
SCRAPE_TIMEOUT_S = 1.0

RESUMED = re.compile(r"resumed from checkpoint: step (\d+), weights version (\d+)")
CHECKPOINTED = re.compile(r"checkpoint \S+ \(step (\d+), version (\d+)\)")


@dataclass(frozen=True)
class Fault:
    at_s: float  # seconds after injection began
    target: str  # a service's name (actor-3, learner, ...) or "redis"
    action: str  # KILL or FREEZE
    freeze_s: float = 0.0  # FREEZE: seconds between SIGSTOP and SIGCONT


def fault_schedule(seed: int, seconds: float, targets: list[str], gap_s: tuple[float, float] = (3.0, 6.0),
                   freeze_s: tuple[float, float] = (1.0, 3.0),
                   categories: tuple[str, ...] = CATEGORIES) -> list[Fault]:
    """A seeded schedule: a fault every gap_s (uniform), half of them SIGKILLs, half freezes.
    Each kind of target (replay, learner, ..., an actor, Redis) is killed at least once when
    the run has room for it (the last faults are kills of those not killed yet). A target is
    killed at most CRASH_LOOP_CRASHES - 2 times within CRASH_WINDOW_S (a freeze instead), so
    that the run tests restarts, not the crash-loop give-up. (Faults never overlap: the run
    waits for a freeze to end before the next fault.)"""
    rng = random.Random(seed)
    actors = sorted(t for t in targets if t.startswith("actor"))
    kinds = [c for c in categories if (c == "actor" and actors) or c in targets]
    times = []
    at = rng.uniform(*gap_s)
    while at < seconds:
        times.append(round(at, 2))
        at += rng.uniform(*gap_s)
    unkilled = rng.sample(kinds, len(kinds))
    kills: dict[str, list[float]] = {}
    faults = []
    for i, at in enumerate(times):
        forced = bool(unkilled) and len(times) - i <= len(unkilled)
        action = KILL if forced or rng.random() < 0.5 else FREEZE
        category = unkilled[-1] if action == KILL and forced else rng.choice(kinds)
        target = rng.choice(actors) if category == "actor" else category
        recent = [t for t in kills.get(target, []) if at - t < CRASH_WINDOW_S]
        if action == KILL and len(recent) >= CRASH_LOOP_CRASHES - 2:
            action = FREEZE
        if action == KILL:
            kills.setdefault(target, []).append(at)
            if category in unkilled:
                unkilled.remove(category)
        pause = round(rng.uniform(*freeze_s), 2) if action == FREEZE else 0.0
        faults.append(Fault(at, target, action, pause))
    return faults


def _scrape(port: int) -> dict[str, float] | None:
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=SCRAPE_TIMEOUT_S) as reply:
            return parse_metrics(reply.read().decode())
    except (OSError, urllib.error.URLError, ValueError):
        return None


@dataclass(frozen=True)
class LearnerSample:
    t: float  # monotonic
    pid: int
    step: int
    version: int


class Monitor:
    """Scrapes the learner (training step, weights version) and the actors (games acknowledged)
    every SAMPLE_S in a thread of its own (a frozen service costs a scrape time-out, not a beat
    of the run loop). Each sample is kept with the pid that answered it: one read before and
    one after the scrape, and a sample whose pid changed meanwhile (a restart) is dropped."""

    def __init__(self, stack: LocalStack) -> None:
        self.stack = stack
        self.lock = threading.Lock()
        self.learner: list[LearnerSample] = []
        self.pushed: dict[tuple[str, int], int] = {}  # (actor, pid) -> most it said it pushed
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, name="chaos-monitor", daemon=True)

    def start(self) -> Monitor:
        self.thread.start()
        return self

    def close(self) -> None:
        self.stop.set()
        self.thread.join(10)

    def _run(self) -> None:
        while not self.stop.wait(SAMPLE_S):
            for x in self.stack.launched:
                if x.kind == "learner":
                    self.scrape_learner(x)
                elif x.kind == "actor":
                    self.scrape_actor(x)

    def _scrape_of(self, x: Launched) -> tuple[int, dict[str, float]] | None:
        pid = x.process.pid
        samples = _scrape(x.metrics_port)
        return None if samples is None or x.process.pid != pid else (pid, samples)

    def scrape_learner(self, x: Launched) -> None:
        got = self._scrape_of(x)
        if got is None or "muzero_learner_training_step" not in got[1]:
            return
        pid, samples = got
        with self.lock:
            self.learner.append(LearnerSample(
                time.monotonic(), pid, int(samples["muzero_learner_training_step"]),
                int(samples.get("muzero_learner_weights_version", 0))))

    def scrape_actor(self, x: Launched) -> None:
        got = self._scrape_of(x)
        if got is None or "muzero_actor_games_pushed_total" not in got[1]:
            return
        pid, samples = got
        with self.lock:
            key = (x.name, pid)
            # a counter: its largest value is its last, whatever order two scrapes returned in
            self.pushed[key] = max(self.pushed.get(key, 0), int(samples["muzero_actor_games_pushed_total"]))

    def last_learner(self) -> LearnerSample | None:
        with self.lock:
            return self.learner[-1] if self.learner else None


@dataclass
class ChaosSettings:
    seconds: float  # how long faults are injected
    actors: int = 4
    seed: int = 0
    gap_s: tuple[float, float] = (3.0, 6.0)
    freeze_s: tuple[float, float] = (1.0, 3.0)
    start_timeout_s: float = 180.0  # for every service to serve and the learner to train
    settle_timeout_s: float = 150.0  # after the last fault, for everything to serve again
    min_progress_steps: int = 40  # the learner's step at the end over its step when faults began


@dataclass
class ChaosReport:
    figures: dict = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)

    def json_line(self) -> str:
        return json.dumps({**self.figures, "failures": self.failures}, sort_keys=False)


@dataclass(frozen=True)
class StoreFigures:
    stored: int
    by_actor: dict[str, int]
    games_added_total: int
    duplicated: int  # extra copies of a game key
    orphans: list[str]  # each a sentence naming the key

    @property
    def orphan_keys(self) -> int:
        return len(self.orphans)


def check_store(client: redis.Redis, prefix: str) -> StoreFigures:
    """Redis' layout (services/replay/replay_store.py) read back whole: each game once, every index
    entry pointing at a whole game, no key left over from a half-done write or eviction."""
    order = [int(x) for x in client.lrange(f"{prefix}:order", 0, -1)]
    game_ids = {int(k.rsplit(b":", 1)[1]) for k in client.scan_iter(match=f"{prefix}:game:*", count=1000)}
    prio_ids = {int(k.rsplit(b":", 1)[1]) for k in client.scan_iter(match=f"{prefix}:prio:*", count=1000)}
    keys = {k.decode(): int(v) for k, v in client.hgetall(f"{prefix}:keys").items()}
    counters = {k.decode(): int(v) for k, v in client.hgetall(f"{prefix}:counters").items()}
    pipe = client.pipeline(transaction=False)
    ordered = sorted(game_ids)
    for gid in ordered:
        pipe.hmget(f"{prefix}:game:{gid}", "key", "actor_id", "length", "observations")
    fields = dict(zip(ordered, pipe.execute()))
    orphans = []
    if len(order) != len(set(order)):
        orphans.append(f"{prefix}:order lists {len(order) - len(set(order))} ids twice")
    listed = set(order)
    orphans += [f"{prefix}:order id {gid} has no {prefix}:game:{gid}" for gid in sorted(listed - game_ids)]
    orphans += [f"{prefix}:game:{gid} is not in {prefix}:order" for gid in sorted(game_ids - listed)]
    orphans += [f"{prefix}:prio:{gid} has no game" for gid in sorted(prio_ids - game_ids)]
    orphans += [f"{prefix}:game:{gid} has no {prefix}:prio:{gid}" for gid in sorted(game_ids - prio_ids)]
    by_key: Counter[str] = Counter()
    by_actor: Counter[str] = Counter()
    for gid, (key, actor, length, observations) in fields.items():
        if key is None or length is None or observations is None:  # a hash some write recreated
            orphans.append(f"{prefix}:game:{gid} is incomplete (no key, length or observations)")
            continue
        by_key[key.decode()] += 1
        by_actor[(actor or b"?").decode()] += 1
        if keys.get(key.decode()) != gid:
            orphans.append(f"{prefix}:game:{gid}'s key {key.decode()} is not indexed to it in {prefix}:keys")
    orphans += [f"{prefix}:keys entry {key} -> {gid}: no such game" for key, gid in keys.items()
                if gid not in game_ids]
    return StoreFigures(len(game_ids), dict(sorted(by_actor.items())), counters.get("games_added_total", 0),
                        sum(n - 1 for n in by_key.values()), orphans)


@dataclass(frozen=True)
class Acknowledged:
    """Games replay acknowledged to one actor name, over all its processes."""

    exact: int  # from the "actor summary:" lines of processes that stopped cleanly: exact counts
    lower_bound: int  # from the last scrape of processes SIGKILLed: what they had said by then
    starts: int
    killed_unsaid: int  # processes without a summary line

    @property
    def total(self) -> int:
        return self.exact + self.lower_bound


def acknowledged(x: Launched, monitor: Monitor) -> Acknowledged:
    """What one actor name had acknowledged. Exact where a process wrote its summary (after its
    pusher stopped: nothing is acknowledged after it). A SIGKILLed process writes none: its
    muzero_actor_games_pushed_total at the last scrape (taken right before the kill) is a lower
    bound, since games acknowledged after that scrape are not counted. So stored >= acknowledged
    is the test: a game Redis took whose acknowledgement died with the process is stored, and
    that is no loss (nobody was told it was safe)."""
    exact = lower = unsaid = 0
    for pid, text in x.logs_by_start():
        said = ACTOR_SUMMARY.findall(text)
        if said:
            exact += int(said[-1][1])
        else:
            unsaid += 1
            with monitor.lock:
                lower += monitor.pushed.get((x.name, pid), 0)
    return Acknowledged(exact, lower, len(x.starts), unsaid)


def check_learner(x: Launched, samples: list[LearnerSample]) -> tuple[dict, list[str]]:
    """What the learner guarantees across restarts, checked against its log and the samples:
    - weights versions only grow, and a restarted learner publishes above every version any
      earlier process published (it reserves versions on disk before publishing them);
    - a restarted learner resumes from its newest checkpoint, so its step never goes below a
      step it had checkpointed (the steps since that checkpoint are trained again: the step
      itself may go back, by less than checkpoint_interval plus the steps of one save)."""
    # a learner's /metrics answers while it loads its checkpoint, before it publishes: those
    # samples (version 0, "nothing published", as the Parameters service says it) say nothing
    # about published versions or resumed steps
    samples = [s for s in samples if s.version > 0]
    failures: list[str] = []
    checkpointed = 0  # highest step any earlier process logged a checkpoint of
    starts = []
    for pid, text in x.logs_by_start():
        resumed = RESUMED.search(text)
        resumed_step = int(resumed.group(1)) if resumed else None
        mine = [s for s in samples if s.pid == pid]
        if resumed_step is not None and resumed_step < checkpointed:
            failures.append(f"learner pid {pid} resumed at step {resumed_step}, below the checkpointed "
                            f"step {checkpointed}")
        if mine and min(s.step for s in mine) < checkpointed:
            failures.append(f"learner pid {pid} was seen at step {min(s.step for s in mine)}, below the "
                            f"checkpointed step {checkpointed}")
        steps = [s.step for s in mine]
        if steps != sorted(steps):
            failures.append(f"learner pid {pid}: its step went backwards while it ran")
        starts.append({"pid": pid, "resumed_step": resumed_step,
                       "first_step": steps[0] if steps else None, "last_step": steps[-1] if steps else None})
        checkpointed = max([checkpointed, *(int(m.group(1)) for m in CHECKPOINTED.finditer(text))])
    highest = 0
    last_pid = None
    for s in samples:  # in time order
        if s.pid != last_pid and last_pid is not None and s.version <= highest:
            failures.append(f"learner pid {s.pid} published weights version {s.version}, not above "
                            f"{highest} of an earlier process")
        elif s.version < highest and not any(f.startswith(f"learner pid {s.pid}: weights") for f in failures):
            failures.append(f"learner pid {s.pid}: weights version went from {highest} to {s.version}")
        highest = max(highest, s.version)
        last_pid = s.pid
    redone = sum(max(0, a["last_step"] - b["first_step"]) for a, b in zip(starts, starts[1:])
                 if a["last_step"] is not None and b["first_step"] is not None)
    return {"learner_starts": len(starts), "learner_steps_redone": redone,
            "highest_checkpointed_step": checkpointed, "weights_version_end": highest}, failures


def longest_stall(samples: list[LearnerSample], begin: float, end: float) -> float:
    """The longest time within [begin, end] without the learner's step growing: between two
    samples of one process where the second is higher (a learner that is down, frozen or
    loading is not growing; retraining the steps after its checkpoint once resumed is)."""
    last_advance = begin
    longest = 0.0
    previous: dict[int, int] = {}  # pid -> its last sampled step
    for s in samples:
        grew = s.step > previous.get(s.pid, s.step)
        previous[s.pid] = s.step
        if grew and begin <= s.t <= end:
            longest = max(longest, s.t - last_advance)
            last_advance = s.t
    return max(longest, end - last_advance)


def endpoints(stack: LocalStack) -> list[Endpoint]:
    return [Endpoint(x.name, x.kind, f"127.0.0.1:{x.grpc_port}", None) for x in stack.launched]


def not_serving(stack: LocalStack, redis_url: str) -> list[str]:
    """The services whose gRPC health is not SERVING (with what they say), and Redis if it does
    not answer; [] when all is well."""
    bad = []
    for e in endpoints(stack):
        health, problem = check_health(e.grpc_address or "", 2.0)
        if health != "SERVING":
            bad.append(f"{e.name}: {health}{f' ({problem})' if problem else ''}")
    if (problem := ping(redis_url, 2.0)) is not None:
        bad.append(f"redis: {problem}")
    return bad


class ChaosRun:
    """One chaos run in `out` (logs, checkpoints, Redis' AOF). `run()` always stops what it
    started, Redis included, before it returns."""

    def __init__(self, out: Path, settings: ChaosSettings, overrides: list[str] | None = None,
                 prefix: str = "chaos") -> None:
        self.out, self.settings, self.prefix = out, settings, prefix
        self.overrides = list(CHAOS_OVERRIDES if overrides is None else overrides)
        config = load_config("cartpole", self.overrides)
        if config.pretrain_steps:  # the checks compare training steps with checkpointed steps
            raise ValueError("a chaos run needs pretrain_steps=0")
        self.window = config.replay_buffer_size
        self.report = ChaosReport()
        self.injected: Counter[str] = Counter()  # "kill redis", "freeze actor", ...
        self.skipped = 0  # faults whose target was down (being restarted) when they were due
        self.frozen: list[tuple[float, int]] = []  # (when its SIGCONT is due, pid)

    def _fail(self, why: str) -> None:
        log.error("chaos: %s", why)
        self.report.failures.append(why)

    def _tick(self, stack: LocalStack) -> None:
        try:
            stack.supervise()
        except CrashLoop as exc:
            raise RuntimeError(f"the restart policy gave up: {exc}") from exc
        now = time.monotonic()
        for due in [f for f in self.frozen if f[0] <= now]:
            self.frozen.remove(due)
            try:
                os.kill(due[1], signal.SIGCONT)
            except ProcessLookupError:
                pass

    def _inject(self, fault: Fault, stack: LocalStack, redis_server: LocalRedis, monitor: Monitor) -> None:
        if fault.target == REDIS:
            process, x = redis_server.process, None
        else:
            x = stack.find(fault.target)
            process = x.process
        if process is None or process.poll() is not None:
            self.skipped += 1  # down already, its restart pending: a kill would do nothing
            return
        kind = REDIS if x is None else x.kind
        self.injected[f"{fault.action} {kind}"] += 1
        log.info("chaos: %s %s (pid %d)%s", fault.action, fault.target, process.pid,
                 f" for {fault.freeze_s:.1f} s" if fault.action == FREEZE else "")
        if fault.action == KILL:
            if x is not None and x.kind == "actor":
                monitor.scrape_actor(x)  # its count as close to the kill as can be
            process.send_signal(signal.SIGKILL)
        else:
            process.send_signal(signal.SIGSTOP)
            self.frozen.append((time.monotonic() + fault.freeze_s, process.pid))

    def _wait(self, stack: LocalStack, timeout: float, done: Callable[[], bool]) -> bool:
        """Ticks the run loop until `done()` is true (True) or `timeout` passes (a failure)."""
        deadline = time.monotonic() + timeout
        next_check = 0.0
        while time.monotonic() < deadline:
            self._tick(stack)
            if time.monotonic() >= next_check:
                if done():
                    return True
                next_check = time.monotonic() + 1.0
            time.sleep(TICK_S)
        return False

    def run(self) -> ChaosReport:
        s = self.settings
        started = time.monotonic()
        figures = self.report.figures
        self.out.mkdir(parents=True, exist_ok=True)
        # fsync always: a SIGKILLed Redis has lost no write it acknowledged
        self.redis = redis_server = LocalRedis(self.out / "redis", fsync="always")
        redis_server.start()
        self.stack = stack = LocalStack("cartpole", s.actors, self.out, redis_server.url, self.prefix,
                                        self.overrides, redis=redis_server)
        monitor = Monitor(stack)
        stop_started = None
        try:
            stack.start()
            monitor.start()

            def training() -> bool:
                last = monitor.last_learner()
                return not not_serving(stack, redis_server.url) and last is not None and last.step > 0

            if not self._wait(stack, s.start_timeout_s, training):
                self._fail(f"not serving and training {s.start_timeout_s:.0f} s after the start: "
                           f"{not_serving(stack, redis_server.url) or 'the learner is at step 0'}")
                return self.report
            figures["start_s"] = round(time.monotonic() - started, 1)
            targets = [x.name for x in stack.launched] + [REDIS]
            schedule = fault_schedule(s.seed, s.seconds, targets, s.gap_s, s.freeze_s)
            begin = time.monotonic()
            first = monitor.last_learner()
            step_begin = first.step if first else 0
            for fault in schedule:
                while time.monotonic() - begin < fault.at_s or self.frozen:
                    self._tick(stack)
                    time.sleep(TICK_S)
                self._inject(fault, stack, redis_server, monitor)
            while time.monotonic() - begin < s.seconds or self.frozen:
                self._tick(stack)
                time.sleep(TICK_S)
            chaos_end = time.monotonic()
            caught_up: dict[str, int] = {}

            def settled() -> bool:
                if not_serving(stack, redis_server.url):
                    return False
                last = monitor.last_learner()
                if last is None or last.step < step_begin + s.min_progress_steps:
                    return False
                # every actor plays with weights at least as new as the learner's when all
                # served again: a learner that reused a version would leave them behind
                target = caught_up.setdefault("version", last.version)
                for x in stack.launched:
                    if x.kind == "actor":
                        got = _scrape(x.metrics_port)
                        if got is None or got.get("muzero_actor_weights_version", 0) < target:
                            return False
                return True

            if not self._wait(stack, s.settle_timeout_s, settled):
                last = monitor.last_learner()
                self._fail(f"{s.settle_timeout_s:.0f} s after the last fault: not serving: "
                           f"{not_serving(stack, redis_server.url) or 'none'}; learner step "
                           f"{last.step if last else None} (wanted {step_begin + s.min_progress_steps}); "
                           f"actors on weights version >= {caught_up.get('version')}?")
            settle_end = time.monotonic()
            monitor.close()
            last = monitor.last_learner()
            learner_figures, failures = check_learner(stack.find("learner"), monitor.learner)
            for failure in failures:
                self._fail(failure)
            figures.update({
                "actors": s.actors, "seed": s.seed, "chaos_s": s.seconds,
                "faults": dict(sorted(self.injected.items())), "faults_injected": sum(self.injected.values()),
                "faults_skipped": self.skipped,
                "restarts": {name: c.restarts for name, c in sorted(stack.crashes.items()) if c.restarts},
                "settle_s": round(settle_end - chaos_end, 1),
                "longest_stall_s": round(longest_stall(monitor.learner, begin, settle_end), 1),
                "learner_step_begin": step_begin, "learner_step_end": last.step if last else None,
                **learner_figures})
            stop_started = time.monotonic()
        except RuntimeError as exc:  # the restart policy gave up
            self._fail(str(exc))
        finally:
            monitor.close()
            for _, pid in self.frozen:
                try:
                    os.kill(pid, signal.SIGCONT)
                except ProcessLookupError:
                    pass
            stack.stop()  # actors first: they push their last games, and summarise
            try:
                if stop_started is not None:
                    figures["stop_s"] = round(time.monotonic() - stop_started, 1)
                    self._check_games(stack, monitor, redis_server)
            finally:
                redis_server.stop()
                figures["wall_s"] = round(time.monotonic() - started, 1)
        return self.report

    def _check_games(self, stack: LocalStack, monitor: Monitor, redis_server: LocalRedis) -> None:
        client = redis_server.client()
        try:
            store = check_store(client, self.prefix)
        finally:
            client.close()
        acked = {x.name: acknowledged(x, monitor) for x in stack.launched if x.kind == "actor"}
        lost = {name: a.total - store.by_actor.get(name, 0) for name, a in acked.items()
                if a.total > store.by_actor.get(name, 0)}
        unexpected = sorted(set(store.by_actor) - set(acked))
        total = sum(a.total for a in acked.values())
        self.report.figures.update({
            "games_acknowledged": total, "games_acknowledged_exact": sum(a.exact for a in acked.values()),
            "actor_processes_killed": sum(a.killed_unsaid for a in acked.values()),
            "games_stored": store.stored, "games_added_total": store.games_added_total,
            "games_unaccounted": store.stored - total, "lost": sum(lost.values()),
            "duplicated": store.duplicated, "orphan_keys": store.orphan_keys})
        if lost:
            self._fail(f"acknowledged games missing from Redis, by actor: {lost}")
        if store.duplicated:
            self._fail(f"{store.duplicated} game keys stored more than once")
        if store.stored >= self.window:
            self._fail(f"the replay window ({self.window}) filled: evictions make the counts inexact")
        elif store.games_added_total != store.stored:  # nothing evicted: each game added once, kept
            self._fail(f"games_added_total {store.games_added_total} != {store.stored} stored games")
        if store.orphans:
            self._fail(f"{store.orphan_keys} orphan keys: {store.orphans[:10]}")
        if unexpected:
            self._fail(f"games from actors nobody started: {unexpected}")
        for x in stack.launched:
            if x.kind != "actor":
                continue
            said = ACTOR_SUMMARY.findall(x.logs_by_start()[-1][1])  # its last process, stopped by us
            if not said:
                self._fail(f"{x.name}'s last process wrote no summary when stopped")
            elif said[-1][2] != "0":
                self._fail(f"{x.name} gave up on {said[-1][2]} finished games at the end, with replay up")


# `muzero up` itself as a fault ----------------------------------------------------------------

UP = "up"  # `muzero up`: SIGKILLed (then started again at once on its folder) or frozen
UP_CATEGORIES = ("replay", "learner", "evaluator", "reanalyze", "actor", UP)
# a service's start line in `muzero up`'s log: "NAME: pid N, gRPC ..." or "NAME: pid N, restarted"
STARTED = re.compile(r"muzero\.up INFO (\S+): pid (\d+), (?:gRPC (\S+), metrics http://127\.0\.0\.1:(\d+)"
                     r"|restarted)")


@dataclass(frozen=True)
class Service:
    name: str
    pid: int
    grpc_address: str
    metrics_port: int


def services_of(up_log: str) -> dict[str, Service]:
    """The services a `muzero up` said it started, each with its newest pid."""
    found: dict[str, Service] = {}
    for m in STARTED.finditer(up_log):
        name, pid = m.group(1), int(m.group(2))
        if m.group(3):
            found[name] = Service(name, pid, m.group(3), int(m.group(4)))
        elif name in found:
            found[name] = Service(name, pid, found[name].grpc_address, found[name].metrics_port)
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/status") as f:
            return "State:\tZ" not in f.read()
    except FileNotFoundError:
        return False


class UpChaosRun:
    """`muzero up` as a process of its own (the run's own redis-server) under a seeded schedule of
    SIGKILLs and freezes of its services, which it restarts, and of `muzero up` itself: a killed
    `up` is started again at once on the same folder (its processes end with it, parent_death.py;
    the new one waits for them, folder_lock.py). Then: no process of any of them left, every game
    an actor acknowledged stored once, each added once (no id handed out twice), no orphan key.

    Acknowledged, per actor name: the summary its last process wrote when stopped in order, plus
    for each earlier process what it had said on /metrics at the last scrape (one right before
    each fault): a lower bound, as for ChaosRun's killed actors."""

    def __init__(self, out: Path, settings: ChaosSettings, command: list[str], env: dict[str, str],
                 cwd: Path, prefix: str) -> None:
        self.out, self.settings, self.command, self.env, self.cwd = out, settings, command, env, cwd
        self.prefix = prefix
        self.report = ChaosReport()
        self.ups: list[tuple[subprocess.Popen, Path]] = []
        self.pushed: dict[tuple[str, int], int] = {}  # (actor, pid) -> most it said it pushed
        self.injected: Counter[str] = Counter()
        self.frozen: list[tuple[float, int]] = []

    def _fail(self, why: str) -> None:
        log.error("chaos: %s", why)
        self.report.failures.append(why)

    def _start_up(self) -> None:
        stderr_path = self.out.parent / f"{self.out.name}-up{len(self.ups)}-stderr.txt"
        with open(stderr_path, "w") as stderr:
            process = subprocess.Popen(self.command, stderr=stderr, stdout=subprocess.DEVNULL, env=self.env,
                                       cwd=self.cwd)
        self.ups.append((process, stderr_path))

    @property
    def up(self) -> subprocess.Popen:
        return self.ups[-1][0]

    def services(self) -> dict[str, Service]:
        return services_of(self.ups[-1][1].read_text(errors="replace"))

    def scrape_actors(self) -> None:
        for s in self.services().values():
            if not s.name.startswith("actor"):
                continue
            got = _scrape(s.metrics_port)
            now = self.services().get(s.name)
            if got is None or now is None or now.pid != s.pid or "muzero_actor_games_pushed_total" not in got:
                continue  # restarted meanwhile: the figure may be the next process's
            key = (s.name, s.pid)
            self.pushed[key] = max(self.pushed.get(key, 0), int(got["muzero_actor_games_pushed_total"]))

    def learner_step(self) -> int:
        learner = self.services().get("learner")
        got = _scrape(learner.metrics_port) if learner else None
        return int(got.get("muzero_learner_training_step", -1)) if got else -1

    def not_serving(self) -> list[str]:
        found = self.services()
        bad = [] if found else ["no services yet"]
        for s in found.values():
            health, problem = check_health(s.grpc_address, 2.0)
            if health != "SERVING":
                bad.append(f"{s.name}: {health}{f' ({problem})' if problem else ''}")
        return bad

    def _release_frozen(self, all_of_them: bool = False) -> None:
        now = time.monotonic()
        for due in [f for f in self.frozen if all_of_them or f[0] <= now]:
            self.frozen.remove(due)
            try:
                os.kill(due[1], signal.SIGCONT)
            except ProcessLookupError:
                pass

    def _inject(self, fault: Fault) -> None:
        if fault.target == UP:
            pid, kind = self.up.pid, UP
        else:
            service = self.services().get(fault.target)
            if service is None or not _alive(service.pid):
                return  # down already, its restart pending
            pid, kind = service.pid, fault.target.split("-")[0]
        self.injected[f"{fault.action} {kind}"] += 1
        log.info("chaos: %s %s (pid %d)", fault.action, fault.target, pid)
        if fault.action == FREEZE:
            os.kill(pid, signal.SIGSTOP)
            self.frozen.append((time.monotonic() + fault.freeze_s, pid))
            return
        self.scrape_actors()  # their counts as close to the kill as can be
        os.kill(pid, signal.SIGKILL)
        if fault.target == UP:
            self.up.wait(10)
            self._start_up()  # at once: it waits for the killed one's processes to end

    def _wait(self, timeout: float, done: Callable[[], bool]) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self._release_frozen()
            if done():
                return True
            time.sleep(1.0)
        return False

    def run(self) -> ChaosReport:
        s = self.settings
        figures = self.report.figures
        self._start_up()
        try:
            if not self._wait(s.start_timeout_s, lambda: not self.not_serving() and self.learner_step() > 0):
                self._fail(f"not serving and training {s.start_timeout_s:.0f} s after the start: "
                           f"{self.not_serving()}")
                return self.report
            step_begin = self.learner_step()
            targets = [*self.services(), UP]
            schedule = fault_schedule(s.seed, s.seconds, targets, s.gap_s, s.freeze_s, UP_CATEGORIES)
            begin = time.monotonic()
            for fault in schedule:
                while time.monotonic() - begin < fault.at_s or self.frozen:
                    self._release_frozen()
                    self.scrape_actors()
                    time.sleep(TICK_S * 5)
                self._inject(fault)
            self._release_frozen(all_of_them=True)

            def settled() -> bool:  # serving, training on, every actor's current process pushing
                self.scrape_actors()
                actors = [x for x in self.services().values() if x.name.startswith("actor")]
                return (not self.not_serving() and self.learner_step() >= step_begin + s.min_progress_steps
                        and all(self.pushed.get((x.name, x.pid), 0) > 0 for x in actors))

            if not self._wait(s.settle_timeout_s, settled):
                self._fail(f"{s.settle_timeout_s:.0f} s after the last fault: not serving: "
                           f"{self.not_serving()}; learner step {self.learner_step()} (wanted "
                           f"{step_begin + s.min_progress_steps}), or an actor pushing nothing")
            figures.update({"chaos_s": s.seconds, "seed": s.seed,
                            "faults": dict(sorted(self.injected.items())), "up_starts": len(self.ups),
                            "learner_step_begin": step_begin, "learner_step_end": self.learner_step()})
        finally:
            self._release_frozen(all_of_them=True)
            if self.up.poll() is None:
                self.up.send_signal(signal.SIGINT)  # stops in order: actors say what they pushed
                try:
                    figures["up_exit"] = self.up.wait(180)
                except subprocess.TimeoutExpired:
                    self._fail("the last `muzero up` did not stop within 180 s of Ctrl-C")
                    self.up.kill()
            started = [int(pid) for _, path in self.ups
                       for pid in re.findall(r": pid (\d+),", path.read_text())]
            left = [pid for pid in started if _alive(pid)]
            if left:
                self._fail(f"processes of a `muzero up` still running after it ended: {left}")
                for pid in left:
                    os.kill(pid, signal.SIGKILL)
        if figures.get("up_exit") not in (0, None):
            self._fail(f"the last `muzero up` exited with {figures['up_exit']}")
        self._check_games()
        return self.report

    def _check_games(self) -> None:
        password_file = self.out / "redis" / "password"  # the run's own redis-server's
        password = password_file.read_text().strip() if password_file.exists() else None
        own = LocalRedis(self.out / "redis", password=password).start()
        try:
            client = own.client()
            store = check_store(client, self.prefix)
            client.close()
        finally:
            own.stop()
        last = {name: s.pid for name, s in self.services().items()}
        acked: Counter[str] = Counter()
        for (name, pid), n in self.pushed.items():
            if pid != last.get(name):
                acked[name] += n
        for name in [n for n in last if n.startswith("actor")]:
            said = ACTOR_SUMMARY.findall((self.out / "logs" / f"{name}.log").read_text(errors="replace"))
            if not said:
                self._fail(f"{name}'s last process wrote no summary when stopped")
                continue
            acked[name] += int(said[-1][1])
        lost = {name: n - store.by_actor.get(name, 0) for name, n in acked.items()
                if n > store.by_actor.get(name, 0)}
        self.report.figures.update({"games_acknowledged": sum(acked.values()), "games_stored": store.stored,
                                    "games_added_total": store.games_added_total, "lost": sum(lost.values()),
                                    "duplicated": store.duplicated, "orphan_keys": store.orphan_keys})
        if lost:
            self._fail(f"acknowledged games missing from Redis, by actor: {lost}")
        if store.duplicated:
            self._fail(f"{store.duplicated} game keys stored more than once")
        if store.games_added_total != store.stored:
            self._fail(f"games_added_total {store.games_added_total} != {store.stored} stored games "
                       "(an id handed out twice, or a game evicted)")
        if store.orphans:
            self._fail(f"{store.orphan_keys} orphan keys: {store.orphans[:10]}")
