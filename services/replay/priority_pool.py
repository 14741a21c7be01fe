"""A gRPC server's thread pool in which some methods never queue behind the others.

gRPC's Python server hands every call to one FIFO thread pool. With more actors pushing than
the replay has threads (64 against 32 in `muzero bench services`), every thread is held by an
AddGames (most of them parked in the group commit) and 32 more wait in the queue: a SampleBatch
waits for ~32 games to be written before a thread even starts it (32 / 1,000 games/s = 32 ms),
and the learner, which asks for one batch at a time, gets 1 / (that + its own call) batches a
second whatever the replay's speed (issue 32). Here the named methods (the learner's:
SampleBatch, UpdatePriorities) run on threads of their own, `first_workers` of them; everything
else on the shared ones, as before.

    server = grpc.server(SplitThreadPool(32, first_methods={"/muzero.v1.Replay/SampleBatch", ...}))
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Collection
from concurrent import futures

from services.wire import muzero_pb2 as pb

REPLAY_FIRST = frozenset({"/muzero.v1.Replay/SampleBatch", "/muzero.v1.Replay/UpdatePriorities"})
# A registered method's work item does not carry its name (grpc passes the name as the call's
# tag, not in call_details), but it carries the method's request deserializer: the request
# message class's FromString
_REQUEST_OF = {"/muzero.v1.Replay/SampleBatch": pb.SampleBatchRequest,
               "/muzero.v1.Replay/UpdatePriorities": pb.UpdatePrioritiesRequest}


def call_method(args: tuple, requests: dict[type, str] | None = None) -> str | None:
    """The gRPC method a server work item serves, where it can be told: by the rpc_event's
    call_details (generic handlers) or by the request class whose FromString is among the
    arguments (registered methods; `requests`: class -> method name)."""
    requests = requests if requests is not None else {v: k for k, v in _REQUEST_OF.items()}
    for arg in args:
        owner = getattr(arg, "__self__", None)
        if isinstance(owner, type) and owner in requests:
            return requests[owner]
        details = getattr(arg, "call_details", None)
        if details is not None and details.method:
            method = details.method
            return method.decode() if isinstance(method, bytes) else str(method)
    return None


class SplitThreadPool(futures.Executor):
    """`max_workers` threads for every call, plus `first_workers` that only the `first_methods`
    use (so those wait for a thread only when `first_workers` of them are already running)."""

    def __init__(self, max_workers: int, first_methods: Collection[str] = REPLAY_FIRST,
                 first_workers: int = 4, thread_name_prefix: str = "grpc") -> None:
        self.first_methods = frozenset(first_methods)
        self._requests = {v: k for k, v in _REQUEST_OF.items() if k in self.first_methods}
        self.shared = futures.ThreadPoolExecutor(max_workers, thread_name_prefix=thread_name_prefix)
        self.first = futures.ThreadPoolExecutor(first_workers,
                                                thread_name_prefix=f"{thread_name_prefix}-first")
        self._lock = threading.Lock()
        self.routed_first = 0  # calls of the first methods (tests, metrics)

    def submit(self, fn: Callable, /, *args, **kwargs) -> futures.Future:
        if call_method(args, self._requests) in self.first_methods:
            with self._lock:
                self.routed_first += 1
            return self.first.submit(fn, *args, **kwargs)
        return self.shared.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.shared.shutdown(wait, cancel_futures=cancel_futures)
        self.first.shutdown(wait, cancel_futures=cancel_futures)
