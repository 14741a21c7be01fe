"""A process with live gRPC channels starts children as the launcher does (fork, a preexec_fn
for the parent-death signal, close_fds): none aborts between fork and exec. With grpcio's fork
support on, a couple in a hundred did (grpc/grpc issue 43055), in the suite a replay and an actor
that `muzero up`-like starters launched; importing `services` turns it off before grpc loads."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CHILDREN = 300

STARTER = f"""
import os, signal, subprocess, threading
from concurrent import futures
from services.runtime.parent_death import die_with_parent  # the package first, as every entry point
import grpc
from grpc_health.v1 import health, health_pb2, health_pb2_grpc

assert os.environ["GRPC_ENABLE_FORK_SUPPORT"] == "false", os.environ["GRPC_ENABLE_FORK_SUPPORT"]
server = grpc.server(futures.ThreadPoolExecutor(4))
health_pb2_grpc.add_HealthServicer_to_server(health.HealthServicer(), server)
port = server.add_insecure_port("127.0.0.1:0")
server.start()
stub = health_pb2_grpc.HealthStub(grpc.insecure_channel(f"127.0.0.1:{{port}}"))
done = threading.Event()

def calls():  # RPCs in flight while the main thread forks
    while not done.is_set():
        stub.Check(health_pb2.HealthCheckRequest())

threads = [threading.Thread(target=calls) for _ in range(3)]
for t in threads:
    t.start()
codes = [subprocess.Popen(["true"], preexec_fn=die_with_parent(signal.SIGTERM)).wait()
         for _ in range({CHILDREN})]
done.set()
for t in threads:
    t.join()
server.stop(None)
print(sum(code != 0 for code in codes))
"""


def test_children_started_beside_live_channels_never_abort() -> None:
    env = {k: v for k, v in os.environ.items() if k != "GRPC_ENABLE_FORK_SUPPORT"}
    found = subprocess.run([sys.executable, "-c", STARTER], cwd=REPO, env=env, capture_output=True,
                           text=True, timeout=240)
    assert found.returncode == 0, found.stderr[-3000:]
    assert found.stdout.split() == ["0"], f"children that failed: {found.stdout}{found.stderr[-2000:]}"
    assert "epoll_wait error" not in found.stderr, found.stderr[-2000:]
