"""What keeps a service from serving, so that its gRPC health tells the truth.

Each problem has a reason (a short name: redis_full, checkpoint_failed, ...) and a detail. While
any is set the overall health ("") is NOT_SERVING and muzero_health_problem{reason} is 1; a
degraded problem (the service still answers, e.g. a learner that cannot write checkpoints but
serves weights) leaves the named gRPC services SERVING, a blocking one takes them down too. A
fatal problem (an essential thread died, a peer refuses us for good) also stops the service,
which then exits non-zero with the cause logged."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

from grpc_health.v1 import health, health_pb2
from prometheus_client import CollectorRegistry, Gauge

log = logging.getLogger("muzero.health")

SERVING = health_pb2.HealthCheckResponse.SERVING
NOT_SERVING = health_pb2.HealthCheckResponse.NOT_SERVING


class HealthBoard:
    def __init__(self, health_servicer: health.HealthServicer, registry: CollectorRegistry,
                 stop: threading.Event) -> None:
        self.health = health_servicer
        self.stop = stop
        self.gauge = Gauge("muzero_health_problem", "1 while this problem makes health NOT_SERVING",
                           ["reason"], registry=registry)
        self.problems: dict[str, tuple[str, bool]] = {}  # reason -> (detail, degraded)
        self.fatal: str | None = None  # the first fatal cause
        self.service_names: list[str] | None = None  # set once the server serves
        self.lock = threading.Lock()

    def start(self, service_names: list[str]) -> None:
        with self.lock:
            self.service_names = list(service_names)
            self._apply()

    def report(self, reason: str, detail: str, degraded: bool = False) -> None:
        with self.lock:
            if self.problems.get(reason, ("",))[0] == detail:
                return
            new = reason not in self.problems
            self.problems[reason] = (detail, degraded)
            self._apply()
        self.gauge.labels(reason=reason).set(1)
        if new:
            log.error("NOT_SERVING (%s): %s", reason, detail)

    def clear(self, reason: str) -> None:
        with self.lock:
            if self.problems.pop(reason, None) is None:
                return
            self._apply()
        self.gauge.labels(reason=reason).set(0)
        log.warning("problem over (%s)%s", reason, "" if self.problems else ": SERVING again")

    def fail(self, cause: str) -> None:
        """The service cannot go on: NOT_SERVING, stop, and exit non-zero (see serve.py)."""
        with self.lock:
            if self.fatal is None:
                self.fatal = cause
        self.report("fatal", cause)
        self.stop.set()

    def _apply(self) -> None:
        if self.service_names is None:
            return
        blocked = any(not degraded for _, degraded in self.problems.values())
        self.health.set("", NOT_SERVING if self.problems else SERVING)
        for name in self.service_names:
            self.health.set(name, NOT_SERVING if blocked else SERVING)


def essential_thread(board: HealthBoard, name: str, target: Callable[[], None]) -> threading.Thread:
    """A daemon thread the service cannot work without: if anything escapes `target`, the cause is
    logged and the service fails (NOT_SERVING, stop, non-zero exit) rather than going on silently."""
    def run() -> None:
        try:
            target()
        except BaseException as exc:
            log.exception("thread '%s' died", name)
            board.fail(f"thread '{name}' died: {type(exc).__name__}: {exc}")
    return threading.Thread(target=run, name=name, daemon=True)
