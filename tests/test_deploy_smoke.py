"""deploy/smoke.py without a Docker engine: its no-engine message, and with the Docker client,
the compose CLI and Prometheus mocked, the build, scale and teardown it asks for."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "deploy" / "smoke.py"

sys.path.insert(0, str(SMOKE.parent))
import smoke  # noqa: E402

sys.path.remove(str(SMOKE.parent))

COMPOSE = ["docker", "compose", "-p", "muzero-smoke", "-f", str(REPO / "docker-compose.yml")]


def test_without_an_engine_it_says_so_and_exits_non_zero(tmp_path) -> None:
    pytest.importorskip("docker", reason="the docker SDK is not installed (pip install docker==7.2.0)")
    socket_path = tmp_path / "no-engine.sock"
    result = subprocess.run([sys.executable, str(SMOKE)], capture_output=True, text=True, timeout=60,
                            env={**os.environ, "DOCKER_HOST": f"unix://{socket_path}"})
    assert result.returncode == 2
    assert f"smoke: cannot run: no Docker engine answers at unix://{socket_path}" in result.stderr
    assert "Traceback" not in result.stderr


def test_without_the_sdk_it_says_what_to_install(monkeypatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "docker", None)  # import docker raises ImportError
    assert smoke.main([]) == 2
    assert "the docker Python SDK is not installed (pip install docker)" in capsys.readouterr().err


# a mocked engine ---------------------------------------------------------------------------------------

@dataclass
class ExecResult:
    exit_code: int
    output: bytes


@dataclass
class FakeContainer:
    service: str
    world: FakeEngine
    status: str = "running"
    attrs: dict = field(default_factory=lambda: {"RestartCount": 0})

    def reload(self) -> None:
        if self.service in self.world.dead:
            self.status = "exited"

    def logs(self, tail: int) -> bytes:
        return b"Traceback: the evaluator fell over"

    def exec_run(self, command: list[str]) -> ExecResult:
        assert command == ["cat", "/data/out/eval.csv"]
        self.world.polls += 1
        rows = self.world.rows[: self.world.polls]
        return ExecResult(0, ("training_step,reward\n" + "".join(f"{s},{r}\n" for s, r in rows)).encode())


class FakeImages:
    def __init__(self) -> None:
        self.builds: list[dict] = []

    def build(self, **kwargs):
        self.builds.append(kwargs)
        return object(), iter(())


class FakeContainers:
    def __init__(self, world: FakeEngine) -> None:
        self.world = world
        self.filters: list[dict] = []

    def list(self, all: bool, filters: dict) -> list[FakeContainer]:
        self.filters.append(filters)
        labels = dict(label.split("=", 1) for label in filters["label"])
        assert labels["com.docker.compose.project"] == "muzero-smoke"
        if not self.world.up:
            return []
        return [FakeContainer(labels["com.docker.compose.service"], self.world)]


class FakeEngine:
    """The Docker SDK client, the compose CLI and Prometheus's API, as smoke.py sees them."""

    def __init__(self, rows: list[tuple[int, float]], dead: set[str] = frozenset()) -> None:
        self.rows = rows
        self.dead = set(dead)
        self.polls = 0
        self.up = False
        self.images = FakeImages()
        self.containers = FakeContainers(self)
        self.commands: list[list[str]] = []
        self.envs: list[dict] = []

    def run(self, command: list[str], **kwargs) -> subprocess.CompletedProcess:
        self.commands.append(command)
        self.envs.append(kwargs.get("env") or {})
        if command[-2:] == ["--scale", "actor=2"]:
            self.up = True
        if "down" in command:
            self.up = False
        return subprocess.CompletedProcess(command, 0, "Docker Compose version v2.40.3", "")

    def query(self, port: int, expr: str) -> list[dict]:
        trained = [r for r in self.rows[: self.polls] if r[0] > 0]
        if not trained:
            return []
        step, reward = trained[-1]
        value = {"muzero_evaluator_training_step": step, "muzero_evaluator_episode_reward": reward,
                 'count(up{job="actor"} == 1)': 2}[expr]
        return [{"metric": {}, "value": [0, str(value)]}]


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


@pytest.fixture(autouse=True)
def docker_on_path(monkeypatch):
    monkeypatch.setattr(smoke.shutil, "which", lambda name: f"/usr/bin/{name}")


def run_smoke(engine: FakeEngine, *args: str) -> int:
    clock = Clock()
    return smoke.main(["--timeout", "300", *args], client=engine, run=engine.run, query=engine.query,
                      sleep=clock.sleep, clock=clock)


def test_builds_scales_to_two_actors_waits_for_a_scraped_reward_and_tears_down(capsys) -> None:
    engine = FakeEngine(rows=[(0, 9.5), (40, 21.0), (80, 35.5)])
    assert run_smoke(engine) == 0
    (build,) = engine.images.builds
    assert build["path"] == str(REPO) and build["dockerfile"] == "deploy/Dockerfile"
    assert build["tag"] == "muzero-ssl:smoke"
    assert engine.commands == [["docker", "compose", "version"],
                               [*COMPOSE, "up", "-d", "--no-build", "--scale", "actor=2"],
                               [*COMPOSE, "down", "-v", "--remove-orphans"]]
    env = engine.envs[1]
    assert env["MUZERO_IMAGE"] == "muzero-ssl:smoke" and len(env["GRAFANA_ADMIN_PASSWORD"]) >= 16
    assert env["PROMETHEUS_PORT"] != env["GRAFANA_PORT"]
    assert "eval_interval=40" in env["MUZERO_SET"]
    out = capsys.readouterr().out
    assert "smoke: OK: the evaluator wrote reward 21.0 at training step 40" in out
    assert "Prometheus scraped training step 40 (reward 21.0) and 2 actors" in out


def test_a_failing_stack_is_reported_and_still_torn_down(capsys) -> None:
    engine = FakeEngine(rows=[(0, 9.5)], dead={"evaluator"})
    assert run_smoke(engine) == 1
    assert engine.commands[-1] == [*COMPOSE, "down", "-v", "--remove-orphans"]
    err = capsys.readouterr().err
    assert "smoke: FAILED: evaluator is exited" in err and "the evaluator fell over" in err


def test_no_reward_in_time_is_a_failure_and_still_torn_down(capsys) -> None:
    engine = FakeEngine(rows=[(0, 9.5)])  # evaluated before training only
    assert run_smoke(engine) == 1
    assert engine.commands[-1] == [*COMPOSE, "down", "-v", "--remove-orphans"]
    assert "no scraped reward after 300 s: eval.csv has 1 rows, none after training began" in \
        capsys.readouterr().err


def test_keep_leaves_the_stack_running(capsys) -> None:
    engine = FakeEngine(rows=[(0, 9.5), (40, 21.0)])
    assert run_smoke(engine, "--keep") == 0
    assert not [c for c in engine.commands if "down" in c]
    assert "--keep: the stack runs on" in capsys.readouterr().out


def test_falls_back_to_docker_compose_v1_name(monkeypatch) -> None:
    calls = []

    def run(command, **kwargs):
        calls.append(command)
        return subprocess.CompletedProcess(command, 1, "", "docker: 'compose' is not a docker command")
    assert smoke.compose_command(run) == ["docker-compose"]
    monkeypatch.setattr(smoke.shutil, "which", lambda name: None)
    with pytest.raises(smoke.NoEngine, match="neither `docker compose` nor `docker-compose`"):
        smoke.compose_command(run)
