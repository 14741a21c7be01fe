"""Chaos: services and Redis SIGKILLed or frozen (SIGSTOP, SIGCONT 1-3 s later) every few
seconds under 4 actors while the launcher's restart policy brings back what died; then nothing
acknowledged is lost or stored twice, no key is orphaned, the learner's weights version and
checkpointed step never went back, training went on and everything serves again. Real
processes, real gRPC, a real redis-server (AOF, fsync always). The long version with 8 actors:
bench/chaos.py (the same muzero_bench/chaos.py).

The first tests here are fast: the restart policy's bookkeeping (with `sh` standing in for a
service), and the checks themselves fed broken data, so that a chaos run that passes means it."""

from __future__ import annotations

import logging
import os
import re
import signal
import subprocess
import time
import uuid
from pathlib import Path

import numpy as np
import pytest
import redis
from service_helpers import REPO, TINY, RedisServer, make_game, wait_for
from test_up import children_alive, stop_up, up_command

from muzero_bench.chaos import (
    CATEGORIES,
    KILL,
    REDIS,
    ChaosRun,
    ChaosSettings,
    LearnerSample,
    check_learner,
    check_store,
    fault_schedule,
    longest_stall,
)
from services import launcher
from services.launcher import CRASH_LOOP_CRASHES, CrashLoop, Launched, LocalStack
from services.replay.replay_store import RedisReplayStore
from services.runtime.local_redis import ping
from services.runtime.ports import free_port
from services.runtime.system_view import SERVICES_FILE, collect, read_endpoints

CHAOS_S = 60.0  # faults for this long; with start (~40 s), settling and stopping: ~3 min here
OVERRIDES = [*TINY, "replay_buffer_size=1000000", "checkpoint_interval=20"]  # nothing evicted


def crashing_stack(tmp_path: Path, monkeypatch, own_redis: RedisServer | None = None,
                   code: int = 3) -> LocalStack:
    """A stack whose one "actor" is `sh` exiting with `code` at once, every time it starts."""
    def command(kind: str, preset: str, overrides: list[str], grpc: int, metrics: int,
                extra: list[str]) -> list[str]:
        return ["sh", "-c", f"echo {grpc} {metrics}; exit {code}"]
    monkeypatch.setattr(launcher, "service_command", command)
    stack = LocalStack("cartpole", 0, tmp_path, "redis://unused", "p", [], redis=own_redis)
    (tmp_path / "logs").mkdir()
    stack._launch("actor-0", "actor", 4242, ["--actor-id", "actor-0"])
    return stack


def exited(x: Launched) -> None:
    x.process.wait(10)


def test_restart_policy_backs_off_per_crash_and_gives_up_on_a_crash_loop(tmp_path, monkeypatch,
                                                                         caplog) -> None:
    caplog.set_level(logging.INFO, logger="muzero.up")
    stack = crashing_stack(tmp_path, monkeypatch)
    x = stack.find("actor-0")
    t = 1000.0
    delays = []
    for _ in range(1, CRASH_LOOP_CRASHES):
        exited(x)
        assert stack.supervise(now=t) == []  # seen: the restart waits for its backoff
        delay = stack.crashes["actor-0"].restart_at - t
        delays.append(delay)
        assert stack.supervise(now=t + delay - 0.01) == []
        assert stack.supervise(now=t + delay) == ["actor-0"]
        t += delay + 1.0
    assert delays == [0.5, 1.0, 2.0, 4.0]  # doubling per crash within the window
    said = [r.getMessage() for r in caplog.records if "exited with code" in r.getMessage()]
    assert said[0].startswith("actor-0 exited with code 3: restarting in 0.5 s (1st restart")
    assert "(2nd restart" in said[1] and "(3rd restart" in said[2] and "(4th restart" in said[3]
    exited(x)  # the 5th start has said its line
    # the same log, appended to, a line per restart; the same ports every time
    text = x.log_path.read_text()
    echoed = [line for line in text.splitlines() if not line.startswith("---")]
    assert echoed == [f"4242 {x.metrics_port}"] * CRASH_LOOP_CRASHES
    assert "--- muzero up: restart 4 of actor-0 (the previous process exited with code 3) ---" in text
    assert len({pid for pid, _ in x.starts}) == CRASH_LOOP_CRASHES  # a process per start
    assert x.logs_by_start()[1][1].startswith("--- muzero up: restart 1 of actor-0")
    with pytest.raises(CrashLoop, match=rf"actor-0 exited {CRASH_LOOP_CRASHES} times within 60 s .*"
                                        rf"see {x.log_path}"):
        stack.supervise(now=t)


def test_crashes_outside_the_window_do_not_add_up(tmp_path, monkeypatch) -> None:
    stack = crashing_stack(tmp_path, monkeypatch)
    x = stack.find("actor-0")
    for i in range(2 * CRASH_LOOP_CRASHES):  # a crash every 61 s: never a loop, always 0.5 s
        t = 61.0 * i
        exited(x)
        stack.supervise(now=t)
        assert stack.crashes["actor-0"].restart_at == t + 0.5
        assert stack.supervise(now=t + 0.5) == ["actor-0"]
    stack.stop()
    assert stack.supervise(now=1e6) == []  # stopping: nothing comes back


def test_a_configuration_error_stops_the_run_at_once(tmp_path, monkeypatch) -> None:
    stack = crashing_stack(tmp_path, monkeypatch, code=2)  # what `muzero serve` exits with then
    exited(stack.find("actor-0"))
    with pytest.raises(CrashLoop, match="actor-0 exited with code 2, a configuration error"):
        stack.supervise()


def test_the_runs_own_redis_is_restarted_on_its_port_with_its_data(tmp_path, monkeypatch) -> None:
    own = RedisServer(tmp_path / "redis", appendonly=True).start()
    try:
        stack = crashing_stack(tmp_path, monkeypatch, own_redis=own)
        own.client().set("kept", "1")
        port = own.port
        own.process.send_signal(signal.SIGKILL)
        own.process.wait(10)
        now = time.monotonic()
        stack.supervise(now=now)
        assert "redis" in stack.supervise(now=now + 0.5)
        wait_for(lambda: ping(own.url, 1.0) is None, 20, "the restarted redis-server to answer")
        assert own.port == port and own.client().get("kept") == b"1"  # from its append-only file
    finally:
        own.stop()


def test_the_schedule_is_seeded_and_kills_every_kind_of_target() -> None:
    targets = ["replay", "learner", "evaluator", "reanalyze", *(f"actor-{i}" for i in range(4)), REDIS]
    schedule = fault_schedule(0, CHAOS_S, targets)
    assert schedule == fault_schedule(0, CHAOS_S, targets) != fault_schedule(1, CHAOS_S, targets)
    killed = {f.target.split("-")[0] for f in schedule if f.action == KILL}
    assert killed == set(CATEGORIES)
    assert all(3.0 <= b.at_s - a.at_s <= 6.0 for a, b in zip(schedule, schedule[1:]))
    assert all(1.0 <= f.freeze_s <= 3.0 for f in schedule if f.action != KILL)
    long = fault_schedule(0, 3600, targets, gap_s=(1.0, 1.5))  # dense: the crash-loop guard holds
    for f in long:
        recent = [g for g in long if g.target == f.target and g.action == KILL and 0 <= f.at_s - g.at_s < 60]
        assert len(recent) <= CRASH_LOOP_CRASHES - 2


def test_the_store_check_finds_duplicates_and_orphans(redis_server) -> None:
    prefix = f"chaos-check-{uuid.uuid4().hex[:8]}"
    store = RedisReplayStore(redis_server.url, prefix, 1000, 4, 2)
    rng = np.random.default_rng(0)
    try:
        store.add_games([(f"k{i}", make_game(5, float(i), rng), f"actor-{i % 2}", 1) for i in range(4)])
        store.add_games([("k0", make_game(5, 0.0, rng), "actor-0", 1)])  # a retry: not stored again
        clean = check_store(redis_server.client(), prefix)
        assert (clean.stored, clean.by_actor, clean.games_added_total) == (4, {"actor-0": 2, "actor-1": 2}, 4)
        assert clean.duplicated == 0 and clean.orphans == []
        client = redis_server.client()
        client.hset(f"{prefix}:game:50", mapping={"key": "k3", "length": 5, "observations": b"",
                                                  "actor_id": "a"})
        client.set(f"{prefix}:prio:50", b"")
        client.rpush(f"{prefix}:order", 50, 77)  # 77: indexed, no data
        client.set(f"{prefix}:prio:88", b"")  # a priority whose game is gone
        client.hset(f"{prefix}:game:3", "policies", b"")  # untouched game, fine
        client.hdel(f"{prefix}:game:2", "key")  # a game whose hash lost fields
        found = check_store(client, prefix)
        assert found.duplicated == 1  # k3 stored twice
        text = " | ".join(found.orphans)
        for expected in (f"{prefix}:order id 77 has no", f"{prefix}:prio:88 has no game",
                         f"{prefix}:game:2 is incomplete", f"{prefix}:game:50's key k3 is not indexed"):
            assert expected in text, text
    finally:
        store.clear()


def test_the_learner_check_finds_a_reused_version_and_a_resume_below_a_checkpoint(tmp_path) -> None:
    log = tmp_path / "learner.log"
    first = "no checkpoint in x: starting at step 0\ncheckpoint x/step_40.pt (step 40, version 41)\n"
    second = "--- restart ---\nresumed from checkpoint: step 20, weights version 30\n"
    log.write_text(first + second)
    x = Launched("learner", "learner", subprocess.Popen(["true"]), 1, 2, log, [],
                 [(100, 0), (200, len(first))])
    x.process.wait()
    samples = [LearnerSample(1.0, 100, 30, 31), LearnerSample(2.0, 100, 45, 46),
               LearnerSample(3.0, 200, 20, 46), LearnerSample(4.0, 200, 25, 50)]
    figures, failures = check_learner(x, samples)
    assert figures["learner_starts"] == 2 and figures["learner_steps_redone"] == 25
    text = " | ".join(failures)
    assert "pid 200 resumed at step 20, below the checkpointed step 40" in text
    assert "pid 200 published weights version 46, not above 46" in text
    good = [LearnerSample(1.0, 100, 30, 31), LearnerSample(2.0, 100, 45, 46),
            LearnerSample(3.0, 200, 40, 1047)]
    log.write_text(first + second.replace("step 20, weights version 30", "step 40, weights version 41"))
    assert check_learner(x, good)[1] == []
    assert longest_stall(good, 0.0, 5.0) == 3.0  # from 2.0 (its last growth; a resume is none) to 5.0


@pytest.mark.slow  # minutes of faults on a whole stack
def test_services_and_redis_killed_and_frozen_lose_nothing_and_recover(tmp_path) -> None:
    settings = ChaosSettings(seconds=CHAOS_S, actors=4, seed=0, min_progress_steps=100)
    run = ChaosRun(tmp_path, settings, OVERRIDES, prefix=f"chaos-{uuid.uuid4().hex[:8]}")
    report = run.run()
    print(report.json_line())  # the figures, one line
    assert not report.failures, report.json_line()
    f = report.figures
    assert f["lost"] == 0 and f["duplicated"] == 0 and f["orphan_keys"] == 0
    assert f["games_acknowledged"] > 0 and f["games_stored"] >= f["games_acknowledged"]
    # every kind was killed at least once (a kill is skipped only while its target is down,
    # that is after it was killed already), and the learner really restarted from a checkpoint
    for kind in ("replay", "learner", "evaluator", "reanalyze", "actor", REDIS):
        assert f["faults"].get(f"kill {kind}", 0) >= 1, f["faults"]
    assert f["learner_starts"] >= 2
    assert f["learner_step_end"] >= f["learner_step_begin"] + 100  # trained on, through it all
    # nothing left running: every service and the redis-server were stopped
    assert all(x.process.poll() is not None for x in run.stack.launched)
    assert run.redis.process.poll() is not None


@pytest.mark.slow  # minutes of faults on a whole stack
def test_up_restarts_a_killed_learner_and_its_own_redis_and_still_stops_on_ctrl_c(tmp_path) -> None:
    """`muzero up` itself: the learner and the run's own redis-server SIGKILLed, both come back
    (same ports), training goes on, and Ctrl-C still stops everything with exit code 0."""
    env = {**os.environ, "MUZERO_DEFAULT_REDIS_URL": f"redis://127.0.0.1:{free_port()}/0"}  # none there
    command = [part for part in up_command("unused", tmp_path, 100_000) if part != "unused"]
    command.remove("--redis-url")
    stderr_path = tmp_path.parent / f"{tmp_path.name}-stderr.txt"
    with open(stderr_path, "w") as stderr:
        process = subprocess.Popen(command, stderr=stderr, stdout=subprocess.DEVNULL, cwd=REPO, env=env)

    def said() -> str:
        return stderr_path.read_text(errors="replace")

    def learner_step() -> float:
        learner = next(e for e in read_endpoints(tmp_path / SERVICES_FILE) if e.kind == "learner")
        state = collect([learner], timeout=1.0)[0]
        if state.health != "SERVING":
            return -1.0
        return state.value("muzero_learner_training_step") or 0.0

    try:
        wait_for(lambda: (tmp_path / SERVICES_FILE).exists() and learner_step() >= 20, 180,
                 "the learner to train 20 steps", interval=1.0, problem=lambda: said()[-3000:])
        learner_pid = int(re.search(r"learner: pid (\d+),", said()).group(1))
        os.kill(learner_pid, signal.SIGKILL)
        redis_port = int(re.search(r"started redis-server on 127\.0\.0\.1:(\d+)", said()).group(1))
        password = (tmp_path / "redis" / "password").read_text().strip()  # the run's own

        def own_redis() -> redis.Redis:
            return redis.Redis(port=redis_port, password=password)
        redis_pid = int(own_redis().info("server")["process_id"])
        os.kill(redis_pid, signal.SIGKILL)
        wait_for(lambda: "learner exited with code -9: restarting in 0.5 s (1st restart" in said()
                 and "redis exited with code -9: restarting" in said(), 30, "both deaths noticed",
                 problem=lambda: said()[-3000:])
        wait_for(lambda: ping(f"redis://:{password}@127.0.0.1:{redis_port}/0", 1.0) is None, 30,
                 "Redis back on its port")
        assert int(own_redis().info("server")["process_id"]) != redis_pid
        before = learner_step()
        wait_for(lambda: learner_step() > max(before, 20), 180, "the restarted learner to train",
                 interval=1.0, problem=lambda: said()[-3000:])
        assert process.poll() is None  # the run goes on
    finally:
        stop_up(process, said, 90)
    text = said()
    assert process.returncode == 0, text[-3000:]
    assert re.search(r"learner: pid \d+, restarted \(same ports", text)
    assert children_alive(text) == []  # every pid it started, restarted ones included, stopped
    assert "stopped the run's redis-server" in text
    assert re.search(r"actors: \d+ games pushed in all, 0 finished games unacknowledged", text), text[-2000:]


@pytest.mark.slow  # minutes of faults on a whole stack
def test_up_itself_killed_and_restarted_among_service_faults_loses_nothing(tmp_path) -> None:
    """`muzero up` as one more fault: a seeded schedule kills and freezes its services (which it
    restarts) and `muzero up` itself, started again at once on the same folder after each kill
    (its processes end with it; the new one waits for them and resumes). Then no process is
    left, every acknowledged game is stored once and each was added once."""
    from test_up import NOWHERE, own_up_command

    from muzero_bench.chaos import UP, UpChaosRun

    command = own_up_command(tmp_path, 10_000_000, ["replay_buffer_size=1000000", "checkpoint_interval=20"])
    prefix = command[command.index("--redis-prefix") + 1]
    settings = ChaosSettings(seconds=60.0, actors=2, seed=19, gap_s=(4.0, 8.0), min_progress_steps=40,
                             start_timeout_s=240.0, settle_timeout_s=240.0)
    report = UpChaosRun(tmp_path, settings, command, NOWHERE, REPO, prefix).run()
    print(report.json_line())
    assert not report.failures, report.json_line()
    f = report.figures
    assert f["faults"].get(f"kill {UP}", 0) >= 1 and f["up_starts"] >= 2, f
    assert f["lost"] == 0 and f["duplicated"] == 0 and f["orphan_keys"] == 0
    assert f["games_acknowledged"] > 0 and f["games_stored"] >= f["games_acknowledged"]
