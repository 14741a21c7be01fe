"""Group commit: what concurrent callers submit is written together.

A Redis round trip per game caps a replay at ~1 / RTT games per second, whatever the number of
actors, when each AddGames writes alone under the index lock. Here the first caller to find no
write in flight becomes the leader: it writes everything queued so far (its own items and every
waiting caller's, up to `max_items`) in one call, applies the results in the same order, wakes
exactly the callers it served, and hands the lead to the oldest caller still waiting. Nobody
else wakes (no thundering herd of 64 threads per write). Writes and applications never overlap
or reorder, so ids handed out by the store grow in the order the index sees them."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Generic, TypeVar

T = TypeVar("T")
R = TypeVar("R")


@dataclass
class _Entry(Generic[T, R]):
    items: Sequence[T]
    exclusive: bool = False  # a turn of its own, written with nobody (see `exclusive()`)
    woken: threading.Event = field(default_factory=threading.Event)  # done, or handed the lead
    done: bool = False
    results: list[R] = field(default_factory=list)
    error: BaseException | None = None


class GroupCommit(Generic[T, R]):
    def __init__(self, write: Callable[[list[T]], list[R]],
                 apply: Callable[[list[T], list[R]], None] | None = None, max_items: int = 256) -> None:
        """`write(items) -> one result per item` (one round trip for all); `apply(items, results)`
        runs right after it, before the next write (e.g. the in-memory index, under its lock)."""
        self.write, self.apply, self.max_items = write, apply, max_items
        self.lock = threading.Lock()
        self.pending: list[_Entry[T, R]] = []
        self.writing = False  # someone holds the lead
        self.writes = 0  # round trips made (items / writes = the batching achieved)
        self.items_written = 0

    def submit(self, items: Sequence[T]) -> list[R]:
        """This caller's items written (and applied), one result each; a failed write raises its
        exception in every caller whose items it held."""
        entry: _Entry[T, R] = _Entry(items)
        if self._lead_or_wait(entry):
            while True:
                with self.lock:
                    batch = self._take()
                self._write(batch)
                with self.lock:
                    if entry.done:
                        self._hand_off()
                        break
        if entry.error is not None:
            raise entry.error
        return entry.results

    @contextlib.contextmanager
    def exclusive(self) -> Iterator[None]:
        """No write in flight, and none starts, while the block runs (e.g. reloading the index
        that writes apply to). It waits its turn behind the callers queued before it."""
        entry: _Entry[T, R] = _Entry((), exclusive=True)
        self._lead_or_wait(entry)
        try:
            yield
        finally:
            with self.lock:
                self._hand_off()

    def _lead_or_wait(self, entry: _Entry[T, R]) -> bool:
        """True once this caller holds the lead; False when a leader has written its items."""
        with self.lock:
            if not self.writing:
                self.writing = True
                if not entry.exclusive:
                    self.pending.append(entry)
                return True
            self.pending.append(entry)
        entry.woken.wait()
        return not entry.done

    def _take(self) -> list[_Entry[T, R]]:
        """The queued callers the next write serves (lock held): oldest first, up to an exclusive
        turn or `max_items` (a caller with more gets a write of its own)."""
        batch, taken = [], 0
        while self.pending and not self.pending[0].exclusive and (
                not batch or taken + len(self.pending[0].items) <= self.max_items):
            e = self.pending.pop(0)
            batch.append(e)
            taken += len(e.items)
        return batch

    def _hand_off(self) -> None:
        """The lead to the oldest waiting caller (lock held), or nobody's."""
        if not self.pending:
            self.writing = False
            return
        successor = self.pending[0]
        if successor.exclusive:
            self.pending.pop(0)
        successor.woken.set()

    def _write(self, batch: list[_Entry[T, R]]) -> None:
        flat = [item for e in batch for item in e.items]
        error: BaseException | None = None
        results: list[R] = []
        try:
            results = self.write(flat)
            if len(results) != len(flat):
                raise RuntimeError(f"write returned {len(results)} results for {len(flat)} items")
            if self.apply is not None:
                self.apply(flat, results)
        except BaseException as exc:  # handed to every caller of this batch, raised there
            error = exc
        start = 0
        for e in batch:
            e.results = results[start:start + len(e.items)] if error is None else []
            e.error = error
            e.done = True
            start += len(e.items)
            e.woken.set()
        with self.lock:
            self.writes += 1
            self.items_written += len(flat) if error is None else 0
