"""Group commit: concurrent callers' items share round trips, each caller gets its own results,
the order of writes is the order of applications, and a failed write fails its callers only."""

from __future__ import annotations

import threading

import pytest
from service_helpers import wait_for

from services.replay.group_commit import GroupCommit


class Store:
    """Hands out growing ids, one round trip per write; `gather()`, if set, is what a round trip
    lasts until (a slow store: callers arriving meanwhile queue for the next write)."""

    def __init__(self, fail_on: str | None = None) -> None:
        self.next_id, self.batches, self.applied = 0, [], []
        self.fail_on = fail_on
        self.gather = None

    def write(self, items: list[str]) -> list[tuple[str, int]]:
        if self.gather is not None:
            wait_for(lambda: self.gather(items), 30, "the other callers to queue", interval=0.001)
        if self.fail_on in items:
            raise ConnectionError(f"lost the connection while writing {self.fail_on}")
        self.batches.append(list(items))
        out = []
        for item in items:
            self.next_id += 1
            out.append((item, self.next_id))
        return out

    def apply(self, items: list[str], results: list[tuple[str, int]]) -> None:
        self.applied.extend(i for _, i in results)


def test_concurrent_callers_share_round_trips_and_get_their_own_results() -> None:
    store = Store()
    commit = GroupCommit(store.write, store.apply, max_items=16)
    got: dict[str, int] = {}
    lock = threading.Lock()
    running = [24]  # callers not done yet
    errors: list[BaseException] = []

    def every_other_caller_queued(items: list[str]) -> bool:
        """The round trip lasts until each caller still running is in this write or queued."""
        with lock:
            return len(items) // 2 + len(commit.pending) >= running[0]

    store.gather = every_other_caller_queued

    def caller(k: int) -> None:
        try:
            for n in range(10):
                items = [f"{k}-{n}-a", f"{k}-{n}-b"]
                results = commit.submit(items)
                assert [item for item, _ in results] == items  # its own, in its order
                with lock:
                    got.update(results)
        except BaseException as exc:
            errors.append(exc)
        finally:
            with lock:
                running[0] -= 1

    threads = [threading.Thread(target=caller, args=(k,)) for k in range(24)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert not errors, errors
    assert len(got) == 24 * 10 * 2 and len(set(got.values())) == len(got)  # every item once
    assert store.applied == sorted(store.applied) == list(range(1, len(got) + 1))  # in write order
    assert commit.items_written == len(got)
    # batched: the callers that queued during a write are in the next one, up to max_items: all
    # writes are full but the first (its leader alone) and the last (what is left)
    sizes = [len(b) for b in store.batches]
    assert max(sizes) == 16 and sizes.count(16) >= len(sizes) - 3, sizes
    assert commit.writes == len(sizes) <= len(got) / 16 + 3, sizes


def test_a_failed_write_fails_its_callers_and_the_next_write_goes_on() -> None:
    store = Store(fail_on="bad")
    commit = GroupCommit(store.write, store.apply)
    with pytest.raises(ConnectionError, match="while writing bad"):
        commit.submit(["bad"])
    assert commit.submit(["good"]) == [("good", 1)]
    assert store.applied == [1] and not commit.writing


def test_an_exclusive_turn_waits_for_the_write_in_flight_and_holds_off_the_next() -> None:
    events: list[str] = []
    writing_first, release = threading.Event(), threading.Event()

    def write(items: list[str]) -> list[str]:
        events.append(f"write {items}")
        if items == ["first"]:
            writing_first.set()
            assert release.wait(30)
        return items

    def apply(items: list[str], results: list[str]) -> None:
        events.append(f"applied {items}")

    commit = GroupCommit(write, apply)

    def queued() -> list[tuple[tuple[str, ...], bool]]:
        return [(tuple(e.items), e.exclusive) for e in list(commit.pending)]

    first = threading.Thread(target=commit.submit, args=(["first"],))
    first.start()
    assert writing_first.wait(30)  # "first" is being written
    inside: list[object] = []

    def reload() -> None:
        with commit.exclusive():
            events.append("exclusive")
            # nobody else writes meanwhile: "later" is queued, not handed the lead
            inside.append((commit.writing, queued(), [e.woken.is_set() for e in commit.pending]))
            events.append("exclusive ends")

    turn = threading.Thread(target=reload)
    turn.start()
    wait_for(lambda: queued() == [((), True)], 30, "the exclusive turn to queue", interval=0.01)
    later = threading.Thread(target=commit.submit, args=(["later"],))
    later.start()
    wait_for(lambda: queued() == [((), True), (("later",), False)], 30, "'later' to queue behind it",
             interval=0.01)
    assert events == ["write ['first']"]  # both wait while "first" is in flight
    release.set()
    for t in (first, turn, later):
        t.join(30)
        assert not t.is_alive()
    assert inside == [(True, [(("later",), False)], [False])]
    assert events == ["write ['first']", "applied ['first']", "exclusive", "exclusive ends",
                      "write ['later']", "applied ['later']"]
    assert not commit.writing and commit.pending == []
