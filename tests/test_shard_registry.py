"""Issue 32 item 4: replay shards by slot leases in Redis (services/shards/shard_registry.py), with the
session's real redis-server: replicas started alike claim different slots, a restarted one takes
its own slot back (at once under its own name, after its lease expires under a new one), a
replica that lost its lease hears of it, and an actor's picker keeps an unacknowledged game on
its slot and follows the slot to its new address."""

from __future__ import annotations

import threading
import time
import uuid

import pytest

from services.shards.shard_registry import (
    MembershipView,
    ShardLease,
    ShardPicker,
    ShardRegistry,
    actor_ticket,
    client_registry,
    slot_prefix,
    ticket_slot,
)

TTL = 1.5  # seconds: short leases, so that expiry is quick to watch


@pytest.fixture
def prefix() -> str:
    return f"slots-{uuid.uuid4().hex[:8]}"


def registry(redis_server, prefix: str) -> ShardRegistry:
    return ShardRegistry(redis_server.url, prefix, ttl_s=TTL)


def test_slot_prefixes_keep_slot_zero_where_one_replay_kept_its_games() -> None:
    assert slot_prefix("muzero", 0) == "muzero"
    assert slot_prefix("muzero", 3) == "muzero-shard3"


def test_clients_use_the_registry_given_a_redis_url_and_one_replay_address(monkeypatch) -> None:
    monkeypatch.delenv("MUZERO_REDIS_URL", raising=False)
    assert not client_registry(["replay:50051"])  # `muzero up`'s clients, tests' processes
    monkeypatch.setenv("MUZERO_REDIS_URL", "redis://redis:6379/0")
    assert client_registry(["replay:50051"])  # the deploy files' services
    assert not client_registry(["127.0.0.1:1", "127.0.0.1:2"])  # an explicit layout stays


def test_replicas_started_together_claim_different_slots(redis_server, prefix) -> None:
    stop = threading.Event()
    got: dict[str, int | None] = {}

    def claim(name: str) -> None:
        lease = ShardLease(registry(redis_server, prefix), name, f"10.0.0.{len(name)}:50051")
        got[name] = lease.claim(stop)
        lease.keep(stop, lambda why: None)  # both stay held while the others claim

    threads = [threading.Thread(target=claim, args=(f"replica-{'x' * i}",)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(30)
    stop.set()
    assert sorted(got.values()) == [0, 1, 2]
    slots = registry(redis_server, prefix).slots()
    assert {s: r.holder for s, r in slots.items()} == {v: k for k, v in got.items()}


def test_a_restarted_replica_finds_its_slot_again(redis_server, prefix) -> None:
    stop, killed = threading.Event(), threading.Event()
    first = ShardLease(registry(redis_server, prefix), "host-a:50051", "10.0.0.1:50051")
    second = ShardLease(registry(redis_server, prefix), "host-b:50051", "10.0.0.2:50051")
    assert first.claim(stop) == 0
    first.keep(killed, lambda why: None)
    second_slot = second.claim(stop)  # watches slot 0 stay held, then opens slot 1
    assert second_slot == 1
    second.keep(stop, lambda why: None)
    killed.set()  # the first one is SIGKILLed: its lease is renewed no more
    # its own name, a new address, its lease still live: the same slot, at once
    again = ShardLease(registry(redis_server, prefix), "host-a:50051", "10.0.0.9:50051")
    started = time.monotonic()
    assert again.claim(stop) == 0
    assert time.monotonic() - started < TTL
    assert registry(redis_server, prefix).slots()[0].address == "10.0.0.9:50051"
    # a new name (another pod) while slot 0's lease is live: slot 0 once it expires, not a new one
    adopter = ShardLease(registry(redis_server, prefix), "host-c:50051", "10.0.0.3:50051")
    assert adopter.claim(stop) == 0
    stop.set()


def test_a_replica_that_lost_its_lease_hears_of_it(redis_server, prefix) -> None:
    stop, paused = threading.Event(), threading.Event()
    lease = ShardLease(registry(redis_server, prefix), "host-a:50051", "10.0.0.1:50051")
    assert lease.claim(stop) == 0
    time.sleep(TTL + 0.5)  # not renewed: as a process paused past its lease
    other = ShardLease(registry(redis_server, prefix), "host-b:50051", "10.0.0.2:50051")
    assert other.claim(paused) == 0
    other.keep(paused, lambda why: None)
    lost: list[str] = []
    lease.keep(stop, lost.append).join(10)
    stop.set()
    paused.set()
    assert len(lost) == 1 and "held by another replica" in lost[0]


class FakeMembership:
    def __init__(self) -> None:
        self.view = MembershipView(0, {}, frozenset())

    def set(self, live: dict[int, str], known: set[int]) -> None:
        self.view = MembershipView(self.view.version + 1, live, frozenset(known))


def test_an_actor_keeps_its_game_on_its_slot_and_follows_it() -> None:
    membership = FakeMembership()
    picker = ShardPicker(membership, "actor-7", 7, lambda address: f"stub->{address}", gone_after_s=0.5)
    assert picker.pick(in_flight=False) is None  # nothing live yet
    membership.set({0: "a:1", 1: "b:1"}, {0, 1})
    own = ticket_slot(7, [0, 1])
    other = 1 - own
    addresses = {0: "a:1", 1: "b:1"}
    assert picker.pick(in_flight=False) == f"stub->{addresses[own]}"
    membership.set({other: addresses[other]}, {0, 1})  # its shard restarts
    assert picker.pick(in_flight=True) == f"stub->{addresses[own]}"  # the game waits for it
    assert picker.pick(in_flight=False) == f"stub->{addresses[own]}"  # so does the next one
    membership.set({other: addresses[other], own: "new:2"}, {0, 1})  # back, elsewhere
    assert picker.pick(in_flight=True) == "stub->new:2"
    membership.set({other: addresses[other]}, {0, 1})
    picker.pick(in_flight=True)
    assert picker.left is None
    time.sleep(0.6)  # away past gone_after_s: gone, the actor moves
    assert picker.pick(in_flight=True) == f"stub->{addresses[other]}"
    assert picker.left == own  # the game in flight left `own`: the actor asks Redis first
    assert picker.pick(in_flight=True) == f"stub->{addresses[other]}" and picker.left is None


def test_redis_tells_whether_a_game_landed_in_a_slot_whose_replica_is_away(redis_server, prefix) -> None:
    shards = registry(redis_server, prefix)
    shards.client.hset(f"{slot_prefix(prefix, 1)}:keys", "landed-key", 7)
    assert shards.holds_game(1, "landed-key")
    assert not shards.holds_game(1, "other-key") and not shards.holds_game(0, "landed-key")


def test_actors_started_together_split_evenly_over_the_slots(redis_server, prefix) -> None:
    shards = registry(redis_server, prefix)
    tickets = [actor_ticket(shards, f"actor-{i}") for i in range(8)]
    assert len(set(tickets)) == 8
    for slots in ([0, 1], [0, 1, 2], [0, 2, 5]):  # live slots need not be contiguous
        counts = [sum(ticket_slot(t, slots) == s for t in tickets) for s in slots]
        assert max(counts) - min(counts) <= 1, (slots, counts)
    picks = [ticket_slot(t, [1, 0]) for t in tickets]
    assert picks == [ticket_slot(t, [0, 1]) for t in tickets]  # the order given does not matter


def test_an_actor_without_redis_still_gets_a_ticket(redis_server, prefix) -> None:
    away = ShardRegistry("redis://127.0.0.1:1", prefix)  # nothing listens on port 1
    assert actor_ticket(away, "actor-3") == actor_ticket(away, "actor-3")
    assert actor_ticket(away, "actor-3") != actor_ticket(away, "actor-4")
