"""Keeps a process's copy of the newest weights: long-polls the learner's Parameters service in a
thread, and keeps the last good weights while the learner is away."""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass

import grpc

from muzero_core.inference import InferenceWeights, weights_from_arrays
from muzero_core.network_shape import NetworkShape
from services.runtime.grpc_runtime import Backoff, refused_for_good
from services.runtime.health_board import HealthBoard, essential_thread
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import WireError, decode_weights

log = logging.getLogger("muzero.weights")

POLL_WAIT_S = 5.0
WAITING_LOG_S = 30.0  # while no weights have come, what the learner answers is logged this often
WAITING = "waiting_for_weights"  # the health problem while there are none to play with


@dataclass(frozen=True)
class Snapshot:
    version: int
    step: int
    training_step: int
    weights: InferenceWeights


class WeightsFollower:
    def __init__(self, channel: grpc.Channel, fingerprint: pb.ConfigFingerprint, shape: NetworkShape,
                 stop: threading.Event, errors=None, min_interval_s: float = 0.0,
                 board: HealthBoard | None = None) -> None:
        self.stub = pb_grpc.ParametersStub(channel)
        self.fingerprint = fingerprint
        self.shape = shape
        self.stop = stop
        self.errors = errors  # muzero_grpc_errors_total, for client-side failures
        self.min_interval_s = min_interval_s
        self.snapshot: Snapshot | None = None
        self.newest_version = 0  # the learner's newest, as last heard
        self.first = threading.Event()
        self.heard = "no answer from the learner yet"  # what it last said, while we wait
        self._layout = shape.parameter_layout()  # checked on every arrival, no torch needed
        self.board = board  # told when the learner refuses us or this thread dies
        self.thread = (essential_thread(board, "weights", self._run) if board is not None
                       else threading.Thread(target=self._run, name="weights", daemon=True))

    def start(self) -> WeightsFollower:
        self.thread.start()
        return self

    def _give_up(self, cause: str) -> None:
        if self.board is not None:
            self.board.fail(cause)  # NOT_SERVING, stop, non-zero exit
        else:
            log.error("%s", cause)
            self.stop.set()

    def wait_first(self) -> Snapshot | None:
        """Block until the first weights arrive (or stop); None if stopped first. Meanwhile the
        health says so (NOT_SERVING, reason waiting_for_weights, with what the learner answers)
        and the log says it when the answer changes and every WAITING_LOG_S: a learner that
        never publishes is seen."""
        since = time.monotonic()
        logged = since - WAITING_LOG_S  # at once, then every WAITING_LOG_S or when it changes
        logged_heard = None
        while not self.first.wait(1.0):
            if self.stop.is_set():
                return None
            heard = self.heard
            detail = f"no weights yet after {time.monotonic() - since:.0f} s: {heard}"
            if self.board is not None:
                self.board.report(WAITING, detail, degraded=True)
            if time.monotonic() - logged >= WAITING_LOG_S or heard != logged_heard:
                log.warning("waiting for the learner's first weights: %s", detail)
                logged, logged_heard = time.monotonic(), heard
        if self.board is not None:
            self.board.clear(WAITING)
        return self.snapshot

    def _run(self) -> None:
        backoff = Backoff(0.2, 5.0)
        while not self.stop.is_set():
            since = self.snapshot.version if self.snapshot else 0
            asked = time.monotonic()
            try:
                reply = self.stub.GetWeights(pb.GetWeightsRequest(
                    fingerprint=self.fingerprint, since_version=since, max_wait_s=POLL_WAIT_S),
                    timeout=POLL_WAIT_S + 10, wait_for_ready=True)
            except grpc.RpcError as exc:
                code = exc.code()
                if self.errors is not None:
                    self.errors.labels(side="client", method="/muzero.v1.Parameters/GetWeights",
                                       code=code.name).inc()
                if refused_for_good(exc):  # a wrong token or another run: waiting cannot help
                    self._give_up(f"the learner refuses us ({code.name}): {exc.details()}")
                    return
                log.warning("learner unavailable (%s); keeping weights version %d", code.name, since)
                self.heard = f"the learner is unreachable ({code.name})"
                backoff.wait(self.stop)
                continue
            self.newest_version = max(self.newest_version, reply.version)
            if not reply.updated:
                self.heard = (f"the learner answers version {reply.version}" +
                              (" (nothing published yet)" if reply.version == 0 else ""))
            if not reply.updated and time.monotonic() - asked < POLL_WAIT_S / 2:
                backoff.wait(self.stop)  # answered without waiting: the learner had no room to hold us
                continue
            if reply.updated:
                try:
                    state = decode_weights(reply.tensors, self._layout)
                except WireError as exc:
                    log.error("ignoring malformed weights version %d: %s", reply.version, exc)
                    backoff.wait(self.stop)  # asked again at once, it would answer the same
                    continue
                self.snapshot = Snapshot(reply.version, reply.step, reply.training_step,
                                         weights_from_arrays(self.shape, state))
                if not self.first.is_set():
                    log.info("first weights: version %d (training step %d)", reply.version,
                             reply.training_step)
                self.first.set()
                if self.min_interval_s:
                    self.stop.wait(self.min_interval_s)
            backoff.reset()  # a usable answer
