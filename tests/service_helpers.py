"""Helpers for the service tests: a private redis-server, services as real processes, gRPC
health checks, /metrics scrapes, and an in-process replay server on real gRPC and real Redis."""

from __future__ import annotations

import contextlib
import subprocess
import sys
import time
import urllib.request
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import grpc
import numpy as np
from grpc_health.v1 import health_pb2, health_pb2_grpc
from prometheus_client.parser import text_string_to_metric_families

from muzero_core.config import MuZeroConfig, load_config
from muzero_core.game import GameRecord
from services.replay.replay_service import ReplayServicer, fingerprint_record
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import Security, ServiceRuntime, connect
from services.runtime.local_redis import LocalRedis
from services.runtime.metrics import ReplayMetrics
from services.runtime.ports import free_port
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_game
from services.wire.fingerprint import make_fingerprint

REPO = Path(__file__).resolve().parents[1]
# CartPole, small enough that every service starts and trains in seconds
TINY = ["num_simulations=8", "num_envs=4", "batch_size=32", "unroll_steps=5", "td_steps=10",
        "min_replay_positions=200", "eval_interval=40", "eval_episodes=2", "checkpoint_interval=40",
        "max_episode_steps=100", "training_steps=100000"]


def wait_for(predicate, timeout: float, what: str, interval: float = 0.2, problem=None):
    """`predicate()` once it is truthy; on time-out an AssertionError, with `problem()`'s text."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    detail = f"\n{problem()}" if problem else ""
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}{detail}")


class RedisServer(LocalRedis):
    """A redis-server of the test's own on a free port, optionally with an append-only file
    (fsync on every write, so that a killed server has lost nothing it acknowledged)."""

    def __init__(self, directory: Path, appendonly: bool = False, password: str | None = None) -> None:
        super().__init__(directory, appendonly=appendonly, password=password, fsync="always")


def health_status(port: int, security: Security | None = None, host: str = "127.0.0.1") -> int | None:
    """The gRPC health status of host:port (overall service), or None if unreachable."""
    channel = connect(f"{host}:{port}", security or Security(), 1 << 20)
    try:
        reply = health_pb2_grpc.HealthStub(channel).Check(health_pb2.HealthCheckRequest(service=""),
                                                          timeout=2)
        return reply.status
    except grpc.RpcError:
        return None
    finally:
        channel.close()


SERVING = health_pb2.HealthCheckResponse.SERVING


def scrape(port: int, host: str = "127.0.0.1") -> dict[str, list[tuple[dict[str, str], float]]]:
    """The samples of a /metrics page by sample name; a family declared without samples yet (a
    labelled counter nothing has incremented) appears under its declared name with none."""
    text = urllib.request.urlopen(f"http://{host}:{port}/metrics", timeout=5).read().decode()
    out: dict[str, list[tuple[dict[str, str], float]]] = {}
    for line in text.splitlines():
        if line.startswith("# TYPE "):
            name = line.split()[2]
            out.setdefault(name if name.endswith("_total") or " counter" not in line else f"{name}_total", [])
    for family in text_string_to_metric_families(text):
        for sample in family.samples:
            out.setdefault(sample.name, []).append((sample.labels, sample.value))
    return out


def metric(samples: dict, name: str, **labels: str) -> float:
    for sample_labels, value in samples.get(name, []):
        if all(sample_labels.get(k) == v for k, v in labels.items()):
            return value
    raise KeyError(f"{name}{labels} not in /metrics")


@dataclass
class ServiceProcess:
    kind: str
    process: subprocess.Popen
    grpc_port: int
    metrics_port: int
    log_path: Path
    host: str = "127.0.0.1"  # the address it serves on (a test host's, for the multi-host test)

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def wait_serving(self, timeout: float = 60, security: Security | None = None) -> None:
        def ready() -> bool:
            if self.process.poll() is not None:
                raise AssertionError(f"{self.kind} exited with {self.process.returncode}:\n"
                                     f"{self.log()[-3000:]}")
            return health_status(self.grpc_port, security) == SERVING
        wait_for(ready, timeout, f"{self.kind} to serve")

    def metrics(self) -> dict:
        return scrape(self.metrics_port, self.host)

    def terminate(self, timeout: float = 30) -> int:
        if self.process.poll() is None:
            self.process.terminate()
        return self.process.wait(timeout)

    def stop(self, timeout: float) -> int:
        """SIGTERM, and SIGKILL if it has not exited within `timeout`; its exit code."""
        try:
            return self.terminate(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.wait(10)

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(10)


def start_service(kind: str, directory: Path, *, redis_url: str = "", replay_port: int = 0,
                  learner_port: int = 0, overrides: list[str] | None = None, extra: list[str] | None = None,
                  grpc_port: int | None = None, name: str | None = None,
                  env: dict[str, str] | None = None, redis_prefix: str = "e2e") -> ServiceProcess:
    """`muzero serve KIND` as its own process, with the TINY config and the given links."""
    directory.mkdir(parents=True, exist_ok=True)
    grpc_port = grpc_port or free_port()
    metrics_port = free_port()
    command = [sys.executable, "-m", "muzero_cli.main", "serve", kind, "--preset", "cartpole",
               "--grpc-port", str(grpc_port), "--metrics-port", str(metrics_port),
               "--replay-address", f"127.0.0.1:{replay_port}",
               "--learner-address", f"127.0.0.1:{learner_port}",
               "--out", str(directory), "--checkpoint-dir", str(directory / "checkpoints")]
    if redis_url:
        command += ["--redis-url", redis_url, "--redis-prefix", redis_prefix]
    for item in [*TINY, *(overrides or [])]:
        command += ["--set", item]
    command += extra or []
    log_path = directory / f"{name or kind}.log"
    with open(log_path, "ab") as log_file:
        process = subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, cwd=REPO,
                                   env=env)
    return ServiceProcess(kind, process, grpc_port, metrics_port, log_path)


# in-process replay ------------------------------------------------------------------------------

NO_SECURITY = Security()


@dataclass
class ReplayUnderTest:
    stub: pb_grpc.ReplayStub
    servicer: ReplayServicer
    store: RedisReplayStore
    runtime: ServiceRuntime
    fingerprint: pb.ConfigFingerprint
    config: MuZeroConfig
    channel: grpc.Channel


@contextlib.contextmanager
def replay_server(redis_url: str, overrides: list[str] = (), security: Security = NO_SECURITY,
                  client_security: Security | None = None, max_message_bytes: int = 8 << 20,
                  insert_wait_s: float = 10.0, prefix: str | None = None,
                  as_served: bool = False) -> Iterator[ReplayUnderTest]:
    """A replay service on real gRPC over loopback and real Redis, on its own key prefix (cleared
    after) or on `prefix` (kept: a second server on it is a restarted replay). `as_served`: as
    `muzero serve replay` builds it, the fingerprint claimed and problems on the health board."""
    config = load_config("cartpole", list(overrides))
    fingerprint = make_fingerprint(config, 4, 2)
    keep = prefix is not None
    prefix = prefix or f"test-{uuid.uuid4().hex[:8]}"
    store = RedisReplayStore(redis_url, prefix, config.replay_buffer_size, 4, 2)
    if as_served:
        store.claim_fingerprint(fingerprint_record(fingerprint))
    runtime = ServiceRuntime("replay", "127.0.0.1", 0, None, security, max_message_bytes)
    servicer = ReplayServicer(config, fingerprint, store, ReplayMetrics(runtime.registry),
                              insert_wait_s=insert_wait_s, **({"board": runtime.board} if as_served else {}))
    servicer.rebuild()
    pb_grpc.add_ReplayServicer_to_server(servicer, runtime.server)
    runtime.start(["muzero.v1.Replay"])
    channel = connect(f"127.0.0.1:{runtime.port}", client_security or security, max_message_bytes * 4)
    try:
        yield ReplayUnderTest(pb_grpc.ReplayStub(channel), servicer, store, runtime, fingerprint, config,
                              channel)
    finally:
        channel.close()
        runtime.stop(0.5)
        if not keep:
            store.clear()


def make_game(length: int, tag: float, rng: np.random.Generator) -> GameRecord:
    """A CartPole-shaped game whose observations carry (tag, t) in their first two entries."""
    obs = rng.standard_normal((length + 1, 4)).astype(np.float32)
    obs[:, 0] = tag
    obs[:, 1] = np.arange(length + 1)
    return GameRecord(obs, rng.integers(0, 2, length), np.ones(length, np.float32),
                      rng.dirichlet([1, 1], length).astype(np.float32),
                      rng.uniform(0, 50, length).astype(np.float32), terminated=True)


def add_request(fingerprint: pb.ConfigFingerprint, games: list[tuple[str, GameRecord]]) -> pb.AddGamesRequest:
    return pb.AddGamesRequest(fingerprint=fingerprint,
                              games=[encode_game(g, key, actor_id="test") for key, g in games])
