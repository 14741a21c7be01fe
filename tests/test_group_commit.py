"""Group commit: concurrent callers' items share round trips, each caller gets its own results,
the order of writes is the order of applications, and a failed write fails its callers only."""

from __future__ import annotations

import threading
import time

import pytest

from services.group_commit import GroupCommit


class Store:
    """Hands out growing ids, one round trip (a sleep) per write."""

    def __init__(self, fail_on: str | None = None) -> None:
        self.next_id, self.batches, self.applied = 0, [], []
        self.fail_on = fail_on

    def write(self, items: list[str]) -> list[tuple[str, int]]:
        time.sleep(0.005)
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

    def caller(k: int) -> None:
        for n in range(10):
            items = [f"{k}-{n}-a", f"{k}-{n}-b"]
            results = commit.submit(items)
            assert [item for item, _ in results] == items  # its own, in its order
            with lock:
                got.update(results)

    threads = [threading.Thread(target=caller, args=(k,)) for k in range(24)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert len(got) == 24 * 10 * 2 and len(set(got.values())) == len(got)  # every item once
    assert store.applied == sorted(store.applied) == list(range(1, len(got) + 1))  # in write order
    assert commit.items_written == len(got)
    assert commit.writes <= len(got) / 4, commit.writes  # batched: far fewer round trips than items
    assert max(len(b) for b in store.batches) <= 16


def test_a_failed_write_fails_its_callers_and_the_next_write_goes_on() -> None:
    store = Store(fail_on="bad")
    commit = GroupCommit(store.write, store.apply)
    with pytest.raises(ConnectionError, match="while writing bad"):
        commit.submit(["bad"])
    assert commit.submit(["good"]) == [("good", 1)]
    assert store.applied == [1] and not commit.writing


def test_an_exclusive_turn_waits_for_the_write_in_flight_and_holds_off_the_next() -> None:
    events: list[str] = []
    release = threading.Event()

    def write(items: list[str]) -> list[str]:
        events.append(f"write {items}")
        if items == ["first"]:
            release.wait(10)
        return items

    commit = GroupCommit(write)
    first = threading.Thread(target=commit.submit, args=(["first"],))
    first.start()
    time.sleep(0.05)  # "first" is being written

    def reload() -> None:
        with commit.exclusive():
            events.append("exclusive")
            time.sleep(0.05)

    turn = threading.Thread(target=reload)
    turn.start()
    time.sleep(0.05)
    later = threading.Thread(target=commit.submit, args=(["later"],))
    later.start()
    time.sleep(0.05)
    release.set()
    for t in (first, turn, later):
        t.join(10)
    assert events == ["write ['first']", "exclusive", "write ['later']"]
    assert not commit.writing and commit.pending == []
