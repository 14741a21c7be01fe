"""A Docker engine for the container tests, and the calls they make on it: Compose, the Docker
CLI, the stack's own Prometheus (through its published port on 127.0.0.1) and its Redis (through
`docker exec redis-cli`)."""

from __future__ import annotations

import functools
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.parse
import urllib.request
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

import pytest
from service_helpers import wait_for

from muzero_cli.compose_plugin import ComposePluginError, ensure_compose_plugin

REPO = Path(__file__).resolve().parents[1]
COMPOSE_FILE = REPO / "docker-compose.yml"
T = TypeVar("T")


class NoEngine(RuntimeError):
    """No Docker engine answers and none can be started here; the message says why."""


def docker(*args: str, check: bool = True, timeout: float = 120, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run(["docker", *args], capture_output=True, text=True, timeout=timeout, **kwargs)
    if check and result.returncode != 0:
        raise AssertionError(f"docker {' '.join(args)} failed ({result.returncode}): {result.stderr[-3000:]}")
    return result


def engine_answers() -> bool:
    if shutil.which("docker") is None:
        return False
    return docker("version", "--format", "{{.Server.Version}}", check=False, timeout=20).returncode == 0


def stop_process(process: subprocess.Popen, first: signal.Signals, grace_s: float = 60) -> None:
    """`first` (the signal that lets it clean up), then SIGKILL if it is still there after
    `grace_s`; nothing if it has ended already."""
    if process.poll() is not None:
        return
    process.send_signal(first)
    try:
        process.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=60)


@dataclass
class Engine:
    """The engine the tests use: one that already answered, or a dockerd they started (and stop)."""
    started: subprocess.Popen | None = None
    log_path: Path | None = None

    @classmethod
    def obtain(cls, log_dir: Path, wait_s: float = 60) -> Engine:
        if engine_answers():
            return cls()
        if shutil.which("docker") is None or shutil.which("dockerd") is None:
            raise NoEngine("no Docker engine answers and docker/dockerd are not installed "
                           "(apt-get install docker.io)")
        if os.geteuid() != 0:
            raise NoEngine("no Docker engine answers and starting dockerd needs root")
        log_path = log_dir / "dockerd.log"
        with open(log_path, "wb") as log:
            process = subprocess.Popen(["dockerd"], stdout=log, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, start_new_session=True)
        engine = cls(process, log_path)
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            if engine_answers():
                return engine
            if process.poll() is not None:
                break
            time.sleep(1)
        engine.stop()
        tail = log_path.read_text(errors="replace")[-1500:]
        raise NoEngine(f"dockerd did not answer within {wait_s:.0f} s:\n{tail}")

    def stop(self) -> None:
        if self.started is not None:
            stop_process(self.started, signal.SIGTERM)


@functools.cache
def docker_compose() -> list[str]:
    """`docker compose`, as a user types it: the set-up (`muzero images`) links the compose-go
    binary in as the CLI plugin where the engine's packages lack one."""
    try:
        ensure_compose_plugin()
    except ComposePluginError as exc:
        pytest.skip(str(exc))
    return ["docker", "compose"]


def compose_env(extra: dict[str, str]) -> dict[str, str]:
    """This environment without the stack's own variables (a developer's exports), plus `extra`."""
    base = {k: v for k, v in os.environ.items()
            if not k.startswith(("MUZERO_", "GRAFANA_", "PROMETHEUS_", "REDIS_", "COMPOSE_"))}
    return {**base, **extra}


@dataclass
class ComposeProject:
    name: str
    env: dict[str, str]
    files: list[Path] = field(default_factory=list)  # added to docker-compose.yml, in order

    def run(self, *args: str, check: bool = True, timeout: float = 300) -> subprocess.CompletedProcess:
        command = [*docker_compose(), "-p", self.name, "-f", str(COMPOSE_FILE)]
        for path in self.files:
            command += ["-f", str(path)]
        command += args
        result = subprocess.run(command, capture_output=True, text=True, env=self.env, timeout=timeout)
        if check and result.returncode != 0:
            raise AssertionError(f"compose {' '.join(args)} failed ({result.returncode}):\n"
                                 f"{result.stdout[-2000:]}\n{result.stderr[-3000:]}")
        return result

    def containers(self, service: str | None = None) -> list[str]:
        """Ids of the project's containers (of one service), running or not."""
        labels = [f"label=com.docker.compose.project={self.name}"]
        if service:
            labels.append(f"label=com.docker.compose.service={service}")
        args = ["ps", "-aq", "--no-trunc"]
        for label in labels:
            args += ["--filter", label]
        return docker(*args).stdout.split()


def inspect(ids: Sequence[str]) -> list[dict]:
    if not ids:
        return []
    return json.loads(docker("inspect", *ids).stdout)


def health(state: dict) -> str:
    return (state["State"].get("Health") or {}).get("Status", "none")


def container_ip(state: dict, network: str) -> set[str]:
    """The container's address on one network (the stack's own, where Prometheus looks)."""
    found = state["NetworkSettings"]["Networks"].get(network) or {}
    return {found["IPAddress"]} if found.get("IPAddress") else set()


def prometheus_query(port: int, expr: str, host: str = "127.0.0.1") -> list[dict]:
    url = f"http://{host}:{port}/api/v1/query?" + urllib.parse.urlencode({"query": expr})
    with urllib.request.urlopen(url, timeout=5) as reply:
        body = json.load(reply)
    assert body.get("status") == "success", body
    return body["data"]["result"]


def prometheus_value(port: int, expr: str, host: str = "127.0.0.1") -> float | None:
    """The single value of `expr`, or None while Prometheus has no sample (or is not up)."""
    try:
        result = prometheus_query(port, expr, host)
    except OSError:
        return None
    return float(result[0]["value"][1]) if result else None


def wait_until(predicate: Callable[[], T | None], timeout: float, what: str, interval: float = 3,
               problem: Callable[[], str] | None = None) -> T:
    """service_helpers.wait_for, polling every few seconds (containers change slowly)."""
    return wait_for(predicate, timeout, what, interval, problem)


def redis_cli(container: str, *args: str) -> str:
    return docker("exec", container, "redis-cli", *args, timeout=30).stdout.strip()


# the actor names of the games in Redis, counted: every game hash holds its actor's id
COUNT_GAMES_BY_ACTOR = """
local counts = {}
for _, id in ipairs(redis.call('LRANGE', KEYS[1] .. ':order', 0, -1)) do
  local actor = redis.call('HGET', KEYS[1] .. ':game:' .. id, 'actor_id')
  counts[actor] = (counts[actor] or 0) + 1
end
local flat = {}
for actor, n in pairs(counts) do table.insert(flat, actor); table.insert(flat, n) end
return flat
"""


def games_by_actor(redis_container: str, prefix: str) -> dict[str, int]:
    reply = redis_cli(redis_container, "EVAL", COUNT_GAMES_BY_ACTOR, "1", prefix).splitlines()
    return {reply[i]: int(reply[i + 1]) for i in range(0, len(reply) - 1, 2)}


def metric_in_container(container: str, port: int, name: str) -> float:
    """A metric's value read from the container's own /metrics, with the image's Python (so a
    container Prometheus has not scraped lately is still read as it is now)."""
    script = ("import sys, urllib.request; text = urllib.request.urlopen("
              f"'http://127.0.0.1:{port}/metrics', timeout=5).read().decode(); "
              f"print(sum(float(l.split()[-1]) for l in text.splitlines() if l.startswith('{name} ')))")
    return float(docker("exec", container, "python", "-c", script, timeout=30).stdout.strip())


IMAGE_VARIABLES = {"MUZERO_IMAGE", "MUZERO_SEARCH_IMAGE", "MUZERO_BASE_IMAGE", "REDIS_IMAGE",
                   "PROMETHEUS_IMAGE"}
# ~4-5 minutes on a fresh quiet machine; a bound, not a target: a loaded one took over 20
IMAGE_BUILD_TIMEOUT_S = 2700


@dataclass
class ImageBuild:
    """`muzero images`, the project's own command, building (or keeping) every image in a
    process of its own. The suite starts it as soon as the tests are collected, where an engine
    already answers, so that it builds while the process tests run (minutes of mostly one core
    and the disk); the container tests, run last, wait for it. Under xdist the controller owns
    it and a worker waits on its folder: the exit status, the log and the variables are files."""
    folder: Path
    process: subprocess.Popen | None = None  # None: another pytest process owns the build

    @property
    def env_file(self) -> Path:
        return self.folder / "images.env"

    @property
    def log_path(self) -> Path:
        return self.folder / "images.log"

    @property
    def status_file(self) -> Path:
        return self.folder / "exit-status"

    @classmethod
    def start(cls, folder: Path) -> ImageBuild:
        folder.mkdir(parents=True, exist_ok=True)
        build = cls(folder)
        # the debootstraps and the wheelhouse at nice 10, below the tests (the Dockerfile's steps
        # run in the engine's containers, at its priority); in pytest's process group, so that
        # whatever stops the suite's group stops the build too
        command = ["nice", "-n", "10", sys.executable, "-m", "muzero_cli.main", "images", "--env-file",
                   str(build.env_file)]
        with open(build.log_path, "wb") as log:
            build.process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                             stdin=subprocess.DEVNULL)
        threading.Thread(target=build._record_exit, daemon=True, name="muzero-images").start()
        return build

    @classmethod
    def started_in(cls, folder: Path) -> ImageBuild | None:
        """The build another pytest process started in `folder`, if it did."""
        build = cls(folder)
        return build if build.log_path.is_file() else None

    @classmethod
    def not_started(cls, folder: Path, why: str) -> None:
        """A build that could not start, as a waiting worker reads it: a log saying why, a status."""
        build = cls(folder)
        build.log_path.write_text(f"muzero images did not start: {why}\n")
        build.status_file.write_text("127")

    def _record_exit(self) -> None:
        assert self.process is not None
        code = self.process.wait()
        partial = self.status_file.with_suffix(".partial")
        partial.write_text(str(code))
        partial.rename(self.status_file)  # whole or absent for a reader

    def output(self) -> str:
        return self.log_path.read_text(errors="replace")

    def variables(self, timeout: float = IMAGE_BUILD_TIMEOUT_S) -> dict[str, str]:
        """Wait for the build (at most `timeout` from now); the image variables it wrote, each
        image on the engine."""
        waited = time.monotonic()
        while not self.status_file.is_file():
            if time.monotonic() - waited > timeout:
                self.stop()
                raise AssertionError(f"muzero images ran over {timeout:.0f} s more:\n"
                                     f"{self.output()[-3000:]}")
            time.sleep(1)
        code = int(self.status_file.read_text())
        output = self.output()
        if code != 0 and "need root" in output:
            pytest.skip(f"the offline images are not built and cannot be here: {output.strip()[-500:]}")
        assert code == 0, output[-3000:]
        print(f"containers: waited {time.monotonic() - waited:.0f} s for muzero images: {output[-1500:]}",
              flush=True)
        variables = dict(line.split("=", 1) for line in self.env_file.read_text().split())
        assert set(variables) == IMAGE_VARIABLES, variables
        for tag in variables.values():
            docker("image", "inspect", tag)
        return variables

    def stop(self) -> None:
        """Ctrl-C first, so that it removes its working folders (debootstrap's file systems),
        then SIGKILL if it is still there a minute later; a build of another process is its own."""
        if self.process is not None:
            stop_process(self.process, signal.SIGINT)
