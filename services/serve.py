"""`muzero serve NAME`: one service in this process until SIGTERM (or Ctrl-C)."""

from __future__ import annotations

import logging
import os
import signal
import threading
import time

from muzero_core.network_shape import NetworkShape
from muzero_core.self_play import env_spaces
from services.replay.priority_pool import SplitThreadPool
from services.replay.replay_service import ReplayServicer, fingerprint_record
from services.replay.replay_store import FingerprintMismatch, RedisReplayStore, StoreUnavailable
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Backoff, ServiceRuntime
from services.runtime.metrics import ReplayMetrics
from services.runtime.parent_death import EXIT_WITH_PARENT_ENV
from services.runtime.settings import ServiceSettings
from services.shards.shard_registry import claim_replay_slot
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint

log = logging.getLogger("muzero.serve")

GRPC_SERVICE_NAMES = {"replay": ["muzero.v1.Replay"], "learner": ["muzero.v1.Parameters"],
                      "evaluator": ["muzero.v1.Evaluation"], "actor": [], "reanalyze": []}
WORKERS = {"replay": 32, "learner": 32, "evaluator": 8, "actor": 4, "reanalyze": 4}
# What each service receives: replay takes games (up to --max-message-mb); the others only small
# requests (weights and curve requests, health), so an unauthenticated body costs them at most this
SMALL_REQUEST_BYTES = 1 << 20


# `muzero up`'s services (MUZERO_EXIT_WITH_PARENT=1, set by services/launcher.py) end with it: a
# thread notices when this process is reparented (its starter is gone, SIGKILLed say; the
# kernel's parent-death signal, parent_death.py, sends a SIGTERM at the same time), stops the
# service as on a SIGTERM and exits within ORPHAN_EXIT_S whatever is left to do: nobody is left
# to stop it, and a second `muzero up` on the folder waits for it (folder_lock.py). Polled, not
# only signalled: the signal follows the starter's threads, the first of which to end sends it
# while the process still lives.
ORPHAN_POLL_S = 0.5
ORPHAN_EXIT_S = 5.0


def service_class(kind: str) -> type:
    """The service's class, imported for that kind alone: only the learner loads torch, so an
    actor (of which there are many) starts in a third of the time and ~180 MB less memory."""
    if kind == "learner":
        from services.learner import LearnerService
        return LearnerService
    if kind == "actor":
        from services.actor import ActorService
        return ActorService
    if kind == "reanalyze":
        from services.reanalyze import ReanalyzeService
        return ReanalyzeService
    if kind == "evaluator":
        from services.evaluator import EvaluatorService
        return EvaluatorService
    raise ValueError(f"no service kind {kind!r}")

def _exit_with_parent(stop: threading.Event, parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(ORPHAN_POLL_S)
    log.warning("the process that started this one (pid %d) is gone: shutting down, exiting within %.0f s",
                parent, ORPHAN_EXIT_S)
    stop.set()
    time.sleep(ORPHAN_EXIT_S)
    log.error("%.0f s after its parent (pid %d) went: exiting now", ORPHAN_EXIT_S, parent)
    logging.shutdown()
    os._exit(1)


def _install_signal_handlers(stop: threading.Event) -> None:
    def handler(signum, frame) -> None:
        log.info("received %s: shutting down", signal.Signals(signum).name)
        stop.set()
    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, handler)
    if os.environ.get(EXIT_WITH_PARENT_ENV) == "1":
        threading.Thread(target=_exit_with_parent, args=(stop, os.getppid()), name="exit-with-parent",
                         daemon=True).start()


def _serve_replay(settings: ServiceSettings, runtime: ServiceRuntime, fingerprint, obs_dim: int,
                  actions: int) -> int:
    settings = claim_replay_slot(settings, runtime)  # this replica's shard (shard_registry.py)
    if settings is None:  # stopped while waiting for Redis or a slot
        return 0
    config = settings.config
    store = RedisReplayStore(settings.redis_url, settings.redis_prefix, config.replay_buffer_size,
                             obs_dim, actions)
    metrics = ReplayMetrics(runtime.registry)
    backoff = Backoff(0.2, 5.0)
    while (problem := store.ping()) is not None:  # wait for Redis rather than crash-loop
        metrics.redis_up.set(0)
        log.warning("waiting for Redis at %s: %s", settings.redis_url.split("@")[-1], problem)
        backoff.wait(runtime.stop_event)
        if runtime.stop_event.is_set():
            return 0
    servicer = ReplayServicer(config, fingerprint, store, metrics, board=runtime.board,
                              slots=runtime.wait_slots)
    while True:  # both write: a read-only replica, or a Redis that cannot persist, is waited for
        try:
            store.claim_fingerprint(fingerprint_record(fingerprint))
            servicer.rebuild()
            break
        except FingerprintMismatch as exc:
            log.error("%s", exc)
            return 2
        except StoreUnavailable as exc:
            log.warning("Redis cannot be used yet (%s): retrying", exc)
            backoff.wait(runtime.stop_event)
            if runtime.stop_event.is_set():
                return 0
    metrics.redis_up.set(1)
    pb_grpc.add_ReplayServicer_to_server(servicer, runtime.server)
    runtime.start(GRPC_SERVICE_NAMES["replay"])
    # health follows Redis: reachable and taking writes (not a replica, not MISCONF, not full),
    # still holding this run (its fingerprint), and the index matching it (ReplayServicer)
    while not runtime.stop_event.wait(2.0):
        servicer.check_redis()
    try:  # the counts of the last seconds, for the next replay on this prefix
        servicer.save_schedule()
    except StoreUnavailable as exc:
        log.warning("the schedule's counts of the last seconds are not saved: %s", exc)
    return 0


def serve(settings: ServiceSettings) -> int:
    config = settings.config
    obs_dim, actions = env_spaces(config)
    shape = NetworkShape.from_config(config, obs_dim, actions)
    fingerprint = make_fingerprint(config, obs_dim, actions)
    runtime = ServiceRuntime(settings.service, settings.bind, settings.grpc_port, settings.metrics_port,
                             settings.security, settings.max_message_bytes, workers=WORKERS[settings.service],
                             max_request_bytes=(settings.max_message_bytes if settings.service == "replay"
                                                else SMALL_REQUEST_BYTES),
                             # sampling first: the learner's calls never queue behind 64 pushes
                             executor=(SplitThreadPool(WORKERS["replay"], thread_name_prefix="replay-grpc")
                                       if settings.service == "replay" else None))
    _install_signal_handlers(runtime.stop_event)
    code = 0
    try:
        if settings.service == "replay":
            code = _serve_replay(settings, runtime, fingerprint, obs_dim, actions)
        else:
            service = service_class(settings.service)(ServiceContext(settings, runtime, fingerprint, shape))
            runtime.start(GRPC_SERVICE_NAMES[settings.service])
            service.run()
    finally:
        runtime.stop(grace=3.0)
        log.info("%s stopped", settings.service)
    if runtime.board.fatal:  # an essential thread died, or a peer refuses us for good
        log.error("%s exits with an error: %s", settings.service, runtime.board.fatal)
        code = 1
    return code
