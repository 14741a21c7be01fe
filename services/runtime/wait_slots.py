"""A bound on the calls that may hold a gRPC worker thread while they wait (long polls for weights,
weight streams, inserts and samples held back by the rate limiter).

gRPC's Python server runs each call on a thread of a fixed pool until it returns: enough callers
waiting at once (40 weight followers, 40 rate-limited inserts) leave none for health checks and
quick calls. A call that finds no free slot answers at once instead of waiting (a poll answers
"nothing newer", a limited insert RESOURCE_EXHAUSTED), so part of the pool is always free."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator


class WaitSlots:
    def __init__(self, limit: int) -> None:
        self.limit = limit
        self._free = threading.BoundedSemaphore(limit)
        self._lock = threading.Lock()
        self.in_use = 0  # slots held now: the calls waiting (for a test or a gauge to watch)

    @classmethod
    def for_pool(cls, workers: int) -> WaitSlots:
        """A quarter of the pool (at least 2 threads) kept for calls that do not wait."""
        return cls(max(1, workers - max(2, workers // 4)))

    @contextlib.contextmanager
    def slot(self) -> Iterator[bool]:
        """True while this call holds a slot and may wait; False: answer without waiting."""
        held = self._free.acquire(blocking=False)
        if held:
            with self._lock:
                self.in_use += 1
        try:
            yield held
        finally:
            if held:
                with self._lock:
                    self.in_use -= 1
                self._free.release()


UNLIMITED = WaitSlots(1 << 30)  # for servicers run without a runtime (tests, the embedded trainer)
