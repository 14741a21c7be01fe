"""Group commit: what concurrent callers submit is written together.

A Redis round trip per game caps a replay at ~1 / RTT games per second, whatever the number of
actors, when each AddGames writes alone under the index lock. Here the first caller to find no
write in flight becomes the leader: it writes everything queued so far (its own items and every
waiting caller's, up to `max_items`) in one call, applies the results in the same order, and
hands the lead on; the others sleep until their share is done. Writes and applications never
overlap or reorder, so ids handed out by the store grow in the order the index sees them."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Generic, TypeVar

T = TypeVar("T")
R = TypeVar("R")


@dataclass
class _Entry(Generic[T, R]):
    items: Sequence[T]
    done: bool = False
    results: list[R] = field(default_factory=list)
    error: BaseException | None = None


class GroupCommit(Generic[T, R]):
    def __init__(self, write: Callable[[list[T]], list[R]],
                 apply: Callable[[list[T], list[R]], None] | None = None, max_items: int = 256) -> None:
        """`write(items) -> one result per item` (one round trip for all); `apply(items, results)`
        runs right after it, before the next write (e.g. the in-memory index, under its lock)."""
        self.write, self.apply, self.max_items = write, apply, max_items
        self.cond = threading.Condition()
        self.pending: list[_Entry[T, R]] = []
        self.writing = False
        self.writes = 0  # round trips made (items / writes = the batching achieved)
        self.items_written = 0

    def submit(self, items: Sequence[T]) -> list[R]:
        """This caller's items written (and applied), one result each; a failed write raises its
        exception in every caller whose items it held."""
        entry: _Entry[T, R] = _Entry(items)
        with self.cond:
            self.pending.append(entry)
        while True:
            with self.cond:
                while not entry.done and self.writing:
                    self.cond.wait()
                if entry.done:
                    break
                self.writing = True
                batch, taken = [], 0
                while self.pending and (not batch or taken + len(self.pending[0].items) <= self.max_items):
                    e = self.pending.pop(0)
                    batch.append(e)
                    taken += len(e.items)
            self._lead(batch)
        if entry.error is not None:
            raise entry.error
        return entry.results

    def _lead(self, batch: list[_Entry[T, R]]) -> None:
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
        with self.cond:
            start = 0
            for e in batch:
                e.results = results[start:start + len(e.items)] if error is None else []
                e.error = error
                e.done = True
                start += len(e.items)
            self.writes += 1
            self.items_written += len(flat) if error is None else 0
            self.writing = False
            self.cond.notify_all()
