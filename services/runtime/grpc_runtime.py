"""What every service shares: its gRPC server (token check, TLS, error counts, size limits),
gRPC health checking, the Prometheus endpoint, client channels, and backoff for retries."""

from __future__ import annotations

import collections
import hmac
import logging
import random
import threading
import time
from collections.abc import Callable, Iterator
from concurrent import futures
from dataclasses import dataclass
from pathlib import Path

import grpc
from grpc_health.v1 import health, health_pb2_grpc
from prometheus_client import CollectorRegistry, Counter, start_http_server

from services.runtime.health_board import HealthBoard
from services.runtime.wait_slots import WaitSlots

log = logging.getLogger("muzero.runtime")

LOOPBACK = {"127.0.0.1", "localhost", "::1", "[::1]"}
HEALTH_PREFIX = "/grpc.health.v1.Health/"


@dataclass(frozen=True)
class Security:
    """A shared token checked on every call, and TLS when certificate paths are given."""

    token: str | None = None
    tls_cert: Path | None = None  # server certificate (PEM)
    tls_key: Path | None = None  # server key (PEM)
    tls_ca: Path | None = None  # what clients trust (PEM); the server certificate if self-signed

    @property
    def tls(self) -> bool:
        return self.tls_cert is not None

    @property
    def protected(self) -> bool:
        return self.tls or bool(self.token)


def grpc_options(max_message_bytes: int) -> list[tuple[str, int]]:
    return [("grpc.max_receive_message_length", max_message_bytes),
            ("grpc.max_send_message_length", max_message_bytes)]


def transport_limit(max_message_bytes: int) -> int:
    """What the server's transport takes: a little over the limit, so that a request a little
    over it gets a message saying so (INVALID_ARGUMENT) rather than only gRPC's
    RESOURCE_EXHAUSTED; not twice it, since the bytes are held before the token is checked."""
    return max_message_bytes + min(max_message_bytes, 4 << 20)


# What a call's unread body may cost. With gRPC's bandwidth-delay probe on, an HTTP/2 stream's
# receive window grows towards the whole body even while nothing reads it (measured: 48
# connections of unauthenticated 60 MB calls took a server from 41 to 150 MB; with it off, to
# 46 MB). Off, a stream's window stays at HTTP/2's 64 KiB; on loopback a 32 MB call took as long
# (0.34 s against 0.40 s), over a network the window costs throughput on long round trips.
# Streams per connection are capped too (each may hold a window's worth).
MAX_STREAMS_PER_CONNECTION = 32
UNREAD_BODY_LIMITS = [("grpc.http2.bdp_probe", 0),
                      ("grpc.max_concurrent_streams", MAX_STREAMS_PER_CONNECTION)]
# Health needs no token, so its body is the one an unauthenticated caller can make a service
# read: one at a time (the transport's buffer and its bytes in Python: twice the transport
# limit), a check waiting at most HEALTH_WAIT_S for its turn (a probe's body is read in
# microseconds), and one over HEALTH_REQUEST_BYTES is never decoded.
HEALTH_READERS = 1
HEALTH_WAIT_S = 0.5
HEALTH_REQUEST_BYTES = 4096


def unauthenticated_bound(request_limit: int) -> int:
    """The most unauthenticated callers can make a service hold, in bytes, whatever the number
    of connections and calls: one health body at a time, kept by the transport, copied once
    into Python and retained by the allocator's per-thread arenas (measured 3.8x the body),
    plus buffers. Replay at --max-message-mb 64: 320 MiB; the others (1 MiB requests): 56 MiB."""
    return 4 * transport_limit(request_limit) + (48 << 20)

UNPARSED = object()  # what a refused call gets as its request (None would read as a parse failure)


def _unparsed(data: bytes) -> object:
    return UNPARSED


def _handler_like(handler: grpc.RpcMethodHandler, unary: Callable, stream: Callable, *,
                  unread: bool = False, deserializer: Callable | None = None) -> grpc.RpcMethodHandler:
    """A handler of the same kind as `handler` (unary or server-streaming answers), running
    `unary` or `stream` instead. With `unread` it answers before reading the request, or without
    ever reading it: gRPC's Python server reads a unary call's whole body (up to the transport
    limit) before any handler runs; served as request-streaming instead (the wire is the same for
    a unary caller), it reads a message only when the handler takes one from the request
    iterator, which `unary`/`stream` then get; with no `deserializer` it is never decoded."""
    serializer = handler.response_serializer
    if not unread:
        common = {"request_deserializer": handler.request_deserializer, "response_serializer": serializer}
        kinds = (grpc.unary_unary_rpc_method_handler, grpc.unary_stream_rpc_method_handler)
    else:
        common = {"request_deserializer": deserializer or _unparsed, "response_serializer": serializer}
        kinds = (grpc.stream_unary_rpc_method_handler, grpc.stream_stream_rpc_method_handler)
    if handler.unary_unary:
        return kinds[0](unary, **common)
    if handler.unary_stream:
        return kinds[1](stream, **common)
    raise NotImplementedError("only unary requests are served")


class _ServerInterceptor(grpc.ServerInterceptor):
    """Refuses calls without the token (UNAUTHENTICATED) and counts every non-OK code."""

    def __init__(self, token: str | None, errors: Counter, max_message_bytes: int) -> None:
        self.expected = f"Bearer {token}".encode() if token else None
        self.errors = errors
        self.max_message_bytes = max_message_bytes
        self.health_readers = threading.BoundedSemaphore(HEALTH_READERS)

    def _health(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        """Health's bodies are read HEALTH_READERS at a time; a check that does not get its turn
        within HEALTH_WAIT_S is refused before its body is read. Watch (not served) reads none."""
        def refuse(context, code: grpc.StatusCode, why: str) -> None:
            self.errors.labels(side="server", method=method, code=code.name).inc()
            context.abort(code, why)

        def decode(data: bytes):
            return None if len(data) > HEALTH_REQUEST_BYTES else handler.request_deserializer(data)

        def check(requests, context):
            if not self.health_readers.acquire(timeout=HEALTH_WAIT_S):
                refuse(context, grpc.StatusCode.RESOURCE_EXHAUSTED, "too many health checks at once: retry")
            try:
                request = next(requests, None)
            finally:
                self.health_readers.release()
            if request is None:
                refuse(context, grpc.StatusCode.INVALID_ARGUMENT,
                       f"no HealthCheckRequest of at most {HEALTH_REQUEST_BYTES} bytes sent")
            return handler.unary_unary(request, context)

        def watch(requests, context) -> Iterator:
            yield from handler.unary_stream(UNPARSED, context)
        return _handler_like(handler, check, watch, unread=True, deserializer=decode)

    def intercept_service(self, continuation, details):
        handler = continuation(details)
        if handler is None:
            return None
        method = details.method
        if method.startswith(HEALTH_PREFIX):
            return self._health(method, handler)
        if self.expected is not None:
            supplied = dict(details.invocation_metadata).get("authorization", "")
            if not hmac.compare_digest(supplied.encode(), self.expected):
                def deny(request, context):
                    self.errors.labels(side="server", method=method, code="UNAUTHENTICATED").inc()
                    context.abort(grpc.StatusCode.UNAUTHENTICATED,
                                  "missing or wrong token (metadata 'authorization: Bearer ...')")

                def deny_stream(request, context) -> Iterator:
                    deny(request, context)
                    yield from ()
                # refused before the body is read: an unauthenticated call costs the transport's
                # flow-control window (64 KiB, BDP_PROBE off), not the body it sends
                return _handler_like(handler, deny, deny_stream, unread=True)
        behavior = handler.unary_unary or handler.unary_stream

        def count(context) -> None:
            code = context.code()
            if code is not None and code != grpc.StatusCode.OK:
                name = code.name if isinstance(code, grpc.StatusCode) else str(code)
                self.errors.labels(side="server", method=method, code=name).inc()

        def check_size(request, context) -> None:
            size = request.ByteSize()
            if size > self.max_message_bytes:
                context.abort(grpc.StatusCode.INVALID_ARGUMENT,
                              f"request of {size} bytes is over the limit of {self.max_message_bytes}")

        def unary(request, context):
            try:
                check_size(request, context)
                return behavior(request, context)
            except Exception:
                if context.code() is None:  # an unexpected failure: gRPC answers UNKNOWN
                    self.errors.labels(side="server", method=method, code="UNKNOWN").inc()
                raise
            finally:
                count(context)

        def stream(request, context):
            try:
                check_size(request, context)
                yield from behavior(request, context)
            finally:
                count(context)
        return _handler_like(handler, unary, stream)


class CheckOnlyHealth(health.HealthServicer):
    """gRPC health without Watch: health needs no token (probes carry none), and each Watch
    stream would hold a worker thread for as long as its client likes, so a few unauthenticated
    streams could stall the service. Probes (muzero health, Kubernetes, Docker) use Check."""

    def Watch(self, request, context, send_response_callback=None):
        context.abort(grpc.StatusCode.UNIMPLEMENTED, "Health.Watch is not served: poll Health.Check")


def _warn_about_exposure(name: str, address: str, bind: str, security: Security) -> None:
    if bind in LOOPBACK:
        return
    if not security.protected:
        log.warning("%s listens on %s without TLS or a token: anyone who can reach this address "
                    "can call it (give --token-file or --tls-cert/--tls-key)", name, address)
    elif not security.token:
        log.warning("%s listens on %s with TLS but no token: the certificate is public, so anyone "
                    "who can reach this address can call it (give --token-file too)", name, address)
    elif not security.tls:
        log.warning("%s listens on %s with a token but without TLS: the token crosses the network "
                    "in plaintext, readable by anyone on the path (give --tls-cert/--tls-key)", name, address)


class ServiceRuntime:
    """One service's server side. Register servicers on `.server`, then `start()`."""

    def __init__(self, name: str, bind: str, grpc_port: int, metrics_port: int | None,
                 security: Security, max_message_bytes: int, registry: CollectorRegistry | None = None,
                 workers: int = 16, max_request_bytes: int | None = None,
                 executor: futures.Executor | None = None) -> None:
        """`max_message_bytes` bounds what it sends (batches, weights); `max_request_bytes`
        (default the same) what it receives: gRPC's Python server takes a request's whole body
        before any handler (the token check included) runs, so this is what one unauthenticated
        call can make it hold. `executor`: the server's thread pool (default `workers` threads
        in one FIFO pool; replay's keeps threads of its own for the learner's calls)."""
        self.name = name
        request_limit = max_message_bytes if max_request_bytes is None else max_request_bytes
        self.registry = registry or CollectorRegistry()
        self.grpc_errors = Counter("muzero_grpc_errors_total", "gRPC calls that ended with a non-OK code",
                                   ["side", "method", "code"], registry=self.registry)
        self.server = grpc.server(
            executor or futures.ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"{name}-grpc"),
            interceptors=[_ServerInterceptor(security.token, self.grpc_errors, request_limit)],
            # No SO_REUSEPORT (gRPC's default on Linux): a second server on a taken port would
            # bind too and silently get half of the first one's calls; here it fails to start.
            options=[("grpc.max_receive_message_length", transport_limit(request_limit)),
                     ("grpc.max_send_message_length", max_message_bytes), ("grpc.so_reuseport", 0),
                     *UNREAD_BODY_LIMITS])
        self.wait_slots = WaitSlots.for_pool(workers)  # calls that may wait while holding a thread
        self.health = CheckOnlyHealth()
        health_pb2_grpc.add_HealthServicer_to_server(self.health, self.server)
        self.stop_event = threading.Event()
        self.board = HealthBoard(self.health, self.registry, self.stop_event)
        address = f"{bind}:{grpc_port}"
        try:
            if security.tls:
                assert security.tls_key is not None
                creds = grpc.ssl_server_credentials([(security.tls_key.read_bytes(),
                                                      security.tls_cert.read_bytes())])
                self.port = self.server.add_secure_port(address, creds)
            else:
                self.port = self.server.add_insecure_port(address)
        except RuntimeError:  # grpcio raises where older releases returned 0
            self.port = 0
        if self.port == 0:
            raise OSError(f"{name}: cannot bind gRPC to {address} (is another process listening there?)")
        _warn_about_exposure(name, address, bind, security)
        self.metrics_port = None
        if metrics_port is not None:
            metrics_bind = bind if bind not in ("[::1]",) else "::1"
            server, _ = start_http_server(metrics_port, addr=metrics_bind, registry=self.registry)
            self._metrics_server = server
            self.metrics_port = server.server_port
        log.info("%s: gRPC on %s:%d%s, metrics on %s", name, bind, self.port,
                 " (TLS)" if security.tls else "", self.metrics_port)

    def start(self, service_names: list[str]) -> None:
        self.server.start()
        self.board.start(service_names)  # SERVING unless a problem is already reported

    def stop(self, grace: float = 5.0) -> None:
        self.health.enter_graceful_shutdown()
        self.server.stop(grace).wait()
        if getattr(self, "_metrics_server", None) is not None:
            self._metrics_server.shutdown()
            self._metrics_server.server_close()


class _Details(collections.namedtuple(
        "_Details", ("method", "timeout", "metadata", "credentials", "wait_for_ready", "compression")),
        grpc.ClientCallDetails):
    pass


class _TokenClientInterceptor(grpc.UnaryUnaryClientInterceptor, grpc.UnaryStreamClientInterceptor):
    """Adds `authorization: Bearer <token>` to every call."""

    def __init__(self, token: str) -> None:
        self.metadata = ("authorization", f"Bearer {token}")

    def _with_token(self, d):
        return _Details(d.method, d.timeout, [*(d.metadata or []), self.metadata], d.credentials,
                        d.wait_for_ready, d.compression)

    def intercept_unary_unary(self, continuation, details, request):
        return continuation(self._with_token(details), request)

    def intercept_unary_stream(self, continuation, details, request):
        return continuation(self._with_token(details), request)


def connect(target: str, security: Security, max_message_bytes: int) -> grpc.Channel:
    """A channel to `target`, with TLS and the token when the security settings have them."""
    options = grpc_options(max_message_bytes)
    host = target.rsplit(":", 1)[0]
    if security.token and not security.tls and host not in LOOPBACK:
        log.warning("the token goes to %s in plaintext (no TLS): anyone on the path can read it", target)
    if security.tls:
        ca = (security.tls_ca or security.tls_cert).read_bytes()
        channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(root_certificates=ca), options)
    else:
        channel = grpc.insecure_channel(target, options)
    if security.token:
        channel = grpc.intercept_channel(channel, _TokenClientInterceptor(security.token))
    return channel


REFUSALS = (grpc.StatusCode.UNAUTHENTICATED, grpc.StatusCode.FAILED_PRECONDITION)


def refused_for_good(exc: grpc.RpcError) -> bool:
    """A wrong token or another run's config: retrying cannot help, the process should exit."""
    return exc.code() in REFUSALS


class Backoff:
    """Exponential backoff with jitter, for retrying a peer that is away."""

    def __init__(self, initial: float = 0.1, maximum: float = 5.0) -> None:
        self.initial, self.maximum = initial, maximum
        self.delay = initial

    def wait(self, stop: threading.Event | None = None) -> None:
        pause = self.delay * (0.5 + random.random() / 2)
        if stop is not None:
            stop.wait(pause)
        else:
            time.sleep(pause)
        self.delay = min(self.delay * 2, self.maximum)

    def reset(self) -> None:
        self.delay = self.initial
