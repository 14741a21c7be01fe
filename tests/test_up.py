"""`muzero up`: the whole set of local processes from one command, stopped together."""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import sys
import time
import uuid

from service_helpers import REPO, TINY, wait_for

from services.local_redis import LocalRedis
from services.ports import free_port


def up_command(redis_url: str, out, steps: int, extra: list[str] = ()) -> list[str]:
    command = [sys.executable, "-m", "muzero_cli.main", "up", "cartpole", "--actors", "2", "--out", str(out),
               "--redis-url", redis_url, "--redis-prefix", f"up-{uuid.uuid4().hex[:8]}"]
    for item in [*TINY[:-1], f"training_steps={steps}", *extra]:
        command += ["--set", item]
    return command


def children_alive(log_text: str) -> list[int]:
    alive = []
    for pid in map(int, re.findall(r": pid (\d+),", log_text)):
        try:
            with open(f"/proc/{pid}/status") as f:
                if "State:\tZ" not in f.read():
                    alive.append(pid)
        except FileNotFoundError:
            pass
    return alive


def test_up_runs_to_the_last_evaluated_step_and_stops_everything(redis_server, tmp_path) -> None:
    # reanalyze=false: no reanalysis in the distributed system either, so no process for it
    done = subprocess.run(up_command(redis_server.url, tmp_path, 80, ["reanalyze=false"]),
                          capture_output=True, text=True, timeout=300, cwd=REPO)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "the last training step is evaluated: done" in done.stderr
    with open(tmp_path / "eval.csv") as f:
        assert int(list(csv.DictReader(f))[-1]["training_step"]) == 80
    assert sorted(p.name for p in (tmp_path / "logs").iterdir()) == [
        "actor-0.log", "actor-1.log", "evaluator.log", "learner.log", "replay.log"]
    assert children_alive(done.stderr) == []


def test_ctrl_c_stops_every_service(redis_server, tmp_path) -> None:
    process = subprocess.Popen(up_command(redis_server.url, tmp_path, 100_000), stderr=subprocess.PIPE,
                               text=True, cwd=REPO)
    try:
        wait_for(lambda: (tmp_path / "eval.csv").exists() and
                 len((tmp_path / "eval.csv").read_text().splitlines()) >= 2, 120, "a first evaluation")
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, stderr[-3000:]
    assert "stopping all services" in stderr
    assert children_alive(stderr) == []
    assert "checkpoint" in (tmp_path / "logs" / "learner.log").read_text()


def test_up_without_a_redis_starts_its_own_and_finds_its_games_again(tmp_path) -> None:
    """No Redis where `muzero up` looks: it starts a redis-server of the run's own (AOF in the run
    folder), trains to the last step, stops it; run again on the same folder, the games are back."""
    nowhere = f"redis://127.0.0.1:{free_port()}/0"  # nothing listens there
    env = {**os.environ, "MUZERO_DEFAULT_REDIS_URL": nowhere}
    command = [part for part in up_command("unused", tmp_path, 80) if part != "unused"]
    command.remove("--redis-url")
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=REPO, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "started redis-server on 127.0.0.1:" in done.stderr
    assert "stopped the run's redis-server" in done.stderr
    assert children_alive(done.stderr) == []
    assert (tmp_path / "redis" / "redis.log").exists()
    own = LocalRedis(tmp_path / "redis").start()  # the same folder, as a resumed run starts it
    try:
        prefix = command[command.index("--redis-prefix") + 1]
        assert own.client().llen(f"{prefix}:order") > 0
    finally:
        own.stop()


def test_an_explicit_redis_url_that_does_not_answer_fails_fast(tmp_path) -> None:
    nowhere = f"redis://127.0.0.1:{free_port()}/0"
    started = time.monotonic()
    done = subprocess.run(up_command(nowhere, tmp_path, 80), capture_output=True, text=True, timeout=60,
                          cwd=REPO)
    assert done.returncode == 2
    assert time.monotonic() - started < 20
    assert f"no Redis answers at {nowhere.split('@')[-1]}" in done.stderr
    assert "leave out --redis-url" in done.stderr
    assert not (tmp_path / "logs").exists()  # no service was started
