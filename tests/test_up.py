"""`muzero up`: the whole set of local processes from one command, stopped together."""

from __future__ import annotations

import csv
import re
import signal
import subprocess
import sys
import uuid

from service_helpers import REPO, TINY, wait_for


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
