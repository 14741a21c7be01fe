"""Replay shards where users deploy them (`docker compose up --scale replay=2`, Swarm replicas,
a Kubernetes Deployment's replicas): identical replicas find their shard, and their clients find
the shards, through a registry in the run's Redis.

Every replay claims a slot (the hook in serve.py); one replay alone, or each of `muzero up
--replay-shards N` (a prefix of its own each), holds slot 0 of its prefix, which changes nothing
for it. Clients use the registry when their environment has MUZERO_REDIS_URL and they are given
one replay address (the deploy files give every service the URL; `muzero up` gives its clients
explicit addresses and no URL): `client_registry()`.

- A slot is a shard's identity: slot I keeps its games under PREFIX-shardI (slot 0 under PREFIX
  itself, so a one-replica stack keeps the keys it always had). A replica holds its slot by a
  lease, `PREFIX:shard-slot:I` = {holder, address, serving} with a TTL of LEASE_TTL_S, renewed every
  RENEW_S; `PREFIX:shard-slot:I:last` keeps the last record without a TTL and `PREFIX:shard-slots`
  the set of slots ever claimed (a slot's data outlives its holder, so the set only grows).
- The holder is a stable instance id: the host name and the gRPC port (a container's host name
  survives its restarts; two local processes differ by port), or MUZERO_SHARD_INSTANCE. A
  replica takes, in order: a slot it holds or last held (at once, whatever address it now has),
  the lowest slot whose lease has expired, or -- only after watching every slot stay held for a
  TTL and a half, so that a replica restarted under a new name adopts its predecessor's slot rather
  than opening an empty one -- a new slot. Every take is one Lua script (free, or already ours),
  so two replicas started together never share a slot.
- The lease is not a write fence: a replica that finds its slot held by someone else (it was
  paused or cut off from Redis past the TTL and another adopted it) stops at once, fatally, and
  is restarted by its orchestrator to claim afresh.
- Clients (the learner's sampler, actors) read the live slots every POLL_S in a background
  thread (`ShardMembership`) and keep the last view while Redis is away. A slot's address can
  change between views (a shard moved); a known slot without a live lease, or whose replica is
  still rebuilding its index (not yet serving: clients would only back off from it), is away.

The advertised address is MUZERO_ADVERTISE_HOST, or the local address of the route to Redis
(what every peer on the stack's network reaches this replica at), with the bound gRPC port."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import socket
import threading
import time
import urllib.parse
from collections.abc import Callable
from dataclasses import dataclass

import redis

log = logging.getLogger("muzero.shard_registry")

INSTANCE_ENV = "MUZERO_SHARD_INSTANCE"
ADVERTISE_ENV = "MUZERO_ADVERTISE_HOST"
LEASE_TTL_S = 10.0
RENEW_S = 2.0
POLL_S = 2.0
# a new slot only after every known one stayed held this many TTLs: a dead holder's lease is
# gone within one; the rest is margin for the reads in between
WATCH_TTLS = 1.5
MAX_SLOTS = 16  # clients size their per-shard state by it (one priority queue and sender each)

# take the lease when it is free or ours; remember the record and the slot
_TAKE = """
local current = redis.call('GET', KEYS[1])
if current and cjson.decode(current)['holder'] ~= ARGV[1] then return 0 end
redis.call('SET', KEYS[1], ARGV[2], 'PX', ARGV[3])
redis.call('SET', KEYS[2], ARGV[2])
redis.call('SADD', KEYS[3], ARGV[4])
return 1
"""


def client_registry(replay_addresses: list[str]) -> bool:
    """Whether a client finds the replay shards in the registry: MUZERO_REDIS_URL is in its
    environment and it is given one replay address (a list is an explicit layout)."""
    return bool(os.environ.get("MUZERO_REDIS_URL")) and len(replay_addresses) == 1


def slot_prefix(prefix: str, slot: int) -> str:
    """Where slot `slot` keeps its games."""
    return prefix if slot == 0 else f"{prefix}-shard{slot}"


@dataclass(frozen=True)
class SlotRecord:
    slot: int
    holder: str
    address: str  # host:port of its gRPC server
    live: bool  # its lease has not expired
    serving: bool  # its replica's gRPC server has started


class SlotsFull(Exception):
    """Every slot up to MAX_SLOTS is held."""


class ShardRegistry:
    def __init__(self, redis_url: str, prefix: str, ttl_s: float = LEASE_TTL_S) -> None:
        self.url = redis_url
        self.prefix = prefix
        self.ttl_s = ttl_s
        self.client = redis.Redis.from_url(redis_url, socket_timeout=5, socket_connect_timeout=5)
        self._take = self.client.register_script(_TAKE)

    def _lease_key(self, slot: int) -> str:
        return f"{self.prefix}:shard-slot:{slot}"

    @property
    def _slots_key(self) -> str:
        return f"{self.prefix}:shard-slots"

    def slots(self) -> dict[int, SlotRecord]:
        """Every slot ever claimed, live or not (raises redis.RedisError while Redis is away)."""
        known = sorted(int(s) for s in self.client.smembers(self._slots_key))
        if not known:
            return {}
        keys = [k for s in known for k in (self._lease_key(s), self._lease_key(s) + ":last")]
        values = self.client.mget(keys)
        out = {}
        for i, slot in enumerate(known):
            lease, last = values[2 * i], values[2 * i + 1]
            record = json.loads(lease or last or b'{"holder": "", "address": ""}')
            out[slot] = SlotRecord(slot, record["holder"], record["address"], lease is not None,
                                   bool(record.get("serving", True)))
        return out

    def holds_game(self, slot: int, game_key: str) -> bool:
        """Whether slot `slot`'s games in Redis include `game_key` (read from Redis itself, so it
        answers while the slot's replica is away; raises redis.RedisError while Redis is)."""
        return bool(self.client.hexists(f"{slot_prefix(self.prefix, slot)}:keys", game_key))

    def take(self, slot: int, holder: str, address: str, serving: bool = True) -> bool:
        """The lease of `slot` for `holder` (free, or already its own): taken or renewed."""
        if not 0 <= slot < MAX_SLOTS:
            raise SlotsFull(f"replay shard slot {slot}: slots are 0..{MAX_SLOTS - 1}")
        record = json.dumps({"holder": holder, "address": address, "serving": serving})
        key = self._lease_key(slot)
        return bool(self._take(keys=[key, key + ":last", self._slots_key],
                               args=[holder, record, int(self.ttl_s * 1000), slot]))

    def claim(self, holder: str, address: str, stop: threading.Event, serving: bool = True) -> int | None:
        """A slot for this replica (see the module's doc), or None if `stop` was set first."""
        watched_since: float | None = None  # every known slot held since then
        while not stop.is_set():
            slots = self.slots()
            mine = [s for s, r in slots.items() if r.holder == holder]
            free = sorted(s for s, r in slots.items() if not r.live)
            for slot in mine + free:
                if self.take(slot, holder, address, serving):
                    return slot
            if slots and watched_since is None:
                watched_since = time.monotonic()
                log.info("every replay shard slot (%s) is held: watching them for %.0f s before "
                         "opening a new one (a restarted shard's lease expires meanwhile)",
                         ", ".join(map(str, sorted(slots))), WATCH_TTLS * self.ttl_s)
            if not slots or time.monotonic() - watched_since >= WATCH_TTLS * self.ttl_s:
                new = next(s for s in range(len(slots) + 1) if s not in slots)
                if new >= MAX_SLOTS:
                    raise SlotsFull(f"all {MAX_SLOTS} replay shard slots are held: no room for "
                                    f"{holder} (more replicas than slots?)")
                if self.take(new, holder, address, serving):
                    return new
                continue  # another replica took it first: look again
            stop.wait(min(RENEW_S, self.ttl_s / 4))
        return None


def instance_id(grpc_port: int) -> str:
    return os.environ.get(INSTANCE_ENV) or f"{socket.gethostname()}:{grpc_port}"


def advertised_host(redis_url: str, bind: str) -> str:
    """The address peers reach this process at: given, the bound one, or the route to Redis'."""
    if os.environ.get(ADVERTISE_ENV):
        return os.environ[ADVERTISE_ENV]
    if bind not in ("0.0.0.0", "::", "[::]", ""):
        return bind
    parsed = urllib.parse.urlparse(redis_url)
    host, port = parsed.hostname or "127.0.0.1", parsed.port or 6379
    try:
        family, _, _, _, sockaddr = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)[0]
        with socket.socket(family, socket.SOCK_DGRAM) as probe:
            probe.connect(sockaddr)  # no packet is sent: the kernel only picks the route
            local = probe.getsockname()[0]
    except OSError as exc:
        raise OSError(f"cannot tell the address peers reach this replica at (route to Redis "
                      f"{host}:{port}: {exc}); set {ADVERTISE_ENV}") from exc
    return f"[{local}]" if ":" in local else local


class ShardLease:
    """This replica's slot, renewed in a background thread for as long as the process runs."""

    def __init__(self, registry: ShardRegistry, holder: str, address: str,
                 serving: Callable[[], bool] = lambda: True) -> None:
        """serving: whether the replica serves yet (published with each renewal)."""
        self.registry = registry
        self.holder = holder
        self.address = address
        self.serving = serving
        self.slot: int | None = None

    def claim(self, stop: threading.Event) -> int | None:
        waited = False
        while not stop.is_set():
            try:
                self.slot = self.registry.claim(self.holder, self.address, stop, self.serving())
                return self.slot
            except redis.RedisError as exc:  # wait for Redis rather than crash-loop
                if not waited:
                    log.warning("waiting for Redis to claim a replay shard slot: %s", exc)
                    waited = True
                stop.wait(1.0)
        return None

    def keep(self, stop: threading.Event, lost: Callable[[str], None]) -> threading.Thread:
        """Renews the lease every RENEW_S until `stop`; `lost(why)` once another holds it."""
        def renew() -> None:
            unreachable = False
            every = min(RENEW_S, self.registry.ttl_s / 3)
            published, last = self.serving(), time.monotonic()
            while not stop.wait(0.1):
                serving = self.serving()
                # at once when the replica starts serving: clients take it in from then on
                if serving == published and time.monotonic() - last < every:
                    continue
                last = time.monotonic()
                try:
                    held = self.registry.take(self.slot, self.holder, self.address, serving)
                except redis.RedisError as exc:
                    if not unreachable:
                        log.warning("cannot renew replay shard slot %d's lease (%s): retrying",
                                    self.slot, exc)
                        unreachable = True
                    continue
                unreachable, published = False, serving
                if not held:
                    lost(f"replay shard slot {self.slot} is held by another replica now (this one "
                         f"could not renew its lease within {self.registry.ttl_s:.0f} s): stopping "
                         "so that two replicas never write one shard")
                    return
        thread = threading.Thread(target=renew, name="shard-lease", daemon=True)
        thread.start()
        return thread


def claim_replay_slot(settings, runtime):
    """serve.py's hook, before the replay opens its store: the settings with this replica's
    shard prefix (None if stopped while waiting for Redis or a slot). The lease is renewed until
    the process stops; losing it is fatal."""
    from prometheus_client import Gauge

    registry = ShardRegistry(settings.redis_url, settings.redis_prefix)
    address = f"{advertised_host(settings.redis_url, settings.bind)}:{runtime.port}"
    lease = ShardLease(registry, instance_id(runtime.port), address,
                       serving=lambda: runtime.board.service_names is not None)  # set by start()
    slot = lease.claim(runtime.stop_event)
    if slot is None:
        return None
    lease.keep(runtime.stop_event, runtime.board.fail)
    Gauge("muzero_replay_shard_slot", "the replay shard slot this replica holds (registry mode)",
          registry=runtime.registry).set(slot)
    log.info("replay shard slot %d (holder %s, at %s): games under %s", slot, lease.holder, address,
             slot_prefix(settings.redis_prefix, slot))
    return dataclasses.replace(settings, redis_prefix=slot_prefix(settings.redis_prefix, slot))


# clients --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MembershipView:
    version: int  # grows whenever live or known changes
    live: dict[int, str]  # slot -> address, leases not expired, replicas serving
    known: frozenset[int]  # every slot ever claimed


class ShardMembership:
    """The registry's slots as last read, polled every POLL_S in a daemon thread."""

    def __init__(self, registry: ShardRegistry, poll_s: float = POLL_S) -> None:
        self.registry = registry
        self.poll_s = poll_s
        self.view = MembershipView(0, {}, frozenset())
        self.changed = threading.Condition()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._warned = False

    def poll(self) -> MembershipView:
        """Reads the registry now (keeping the last view while Redis is away)."""
        try:
            slots = self.registry.slots()
        except redis.RedisError as exc:
            if not self._warned:
                log.warning("cannot read the replay shard registry (%s): keeping the last view", exc)
                self._warned = True
            return self.view
        self._warned = False
        live = {s: r.address for s, r in slots.items() if r.live and r.serving}
        known = frozenset(slots)
        with self.changed:
            if live != self.view.live or known != self.view.known:
                self.view = MembershipView(self.view.version + 1, live, known)
                self.changed.notify_all()
            return self.view

    def start(self) -> ShardMembership:
        if self._thread is None:
            self.poll()
            self._thread = threading.Thread(target=self._run, name="shard-membership", daemon=True)
            self._thread.start()
        return self

    def _run(self) -> None:
        while not self._stop.wait(self.poll_s):
            self.poll()

    def close(self) -> None:
        self._stop.set()

    def wait_change(self, version: int, timeout: float) -> MembershipView:
        with self.changed:
            self.changed.wait_for(lambda: self.view.version != version, timeout)
            return self.view


def membership_from_environment(
        addresses: list[str]) -> tuple[ShardMembership, Callable[[str], object]] | None:
    """Where `client_registry(addresses)`: the membership (started) and a function making a
    Replay stub for an address, with the security the environment gives this service (the
    learner's batch source has no settings to hand; its container has them all as MUZERO_*)."""
    if not client_registry(addresses):
        return None
    import argparse

    from services.runtime.grpc_runtime import connect
    from services.runtime.settings import add_serve_arguments, settings_from_args
    from services.wire import muzero_pb2_grpc as pb_grpc

    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    settings = settings_from_args(parser.parse_args(["learner"]))
    membership = ShardMembership(ShardRegistry(settings.redis_url, settings.redis_prefix)).start()

    def stub(address: str):
        return pb_grpc.ReplayStub(connect(address, settings.security, settings.max_message_bytes))
    return membership, stub


def actor_ticket(registry: ShardRegistry, identity: str) -> int:
    """This actor's number among the stack's actors (`PREFIX:actor-tickets`, one INCR), which
    spreads actors evenly over the slots; while Redis is away, a hash of its id instead."""
    try:
        return int(registry.client.incr(f"{registry.prefix}:actor-tickets"))
    except redis.RedisError as exc:
        log.warning("actor %s: no ticket from Redis (%s): a hash of its id spreads it instead",
                    identity, exc)
        return int.from_bytes(hashlib.blake2b(identity.encode(), digest_size=8).digest(), "little")


def ticket_slot(ticket: int, slots: list[int]) -> int:
    """The slot of the actor holding `ticket` among `slots`: consecutive tickets go round the
    slots, so N actors started together are never more than one apart per slot (a hash of the
    ids left 8 actors all on one of 2 slots in 1 stack of 128, and 4 rarely split 2/2). A slot
    joining or leaving moves more actors than a hash would; a move costs nothing (a game not yet
    acknowledged stays with its slot, ShardPicker)."""
    ordered = sorted(slots)
    return ordered[ticket % len(ordered)]


GONE_AFTER_S = 60.0  # the default of config shard_gone_after_s: a slot without a live lease this long is gone


class ShardPicker:
    """The slot an actor pushes to: the one its ticket gives among the live slots and its own
    (ticket_slot), kept while its slot is away (a restart) up to GONE_AFTER_S, following the
    slot to its new address. A game not yet acknowledged stays with its slot until then: it is
    deduplicated by game key there, so a retry that had in fact landed is not stored twice."""

    def __init__(self, membership: ShardMembership, identity: str, ticket: int,
                 stub_for: Callable[[str], object], gone_after_s: float = GONE_AFTER_S) -> None:
        self.membership = membership
        self.identity = identity
        self.ticket = ticket
        self.stub_for = stub_for
        self.gone_after_s = gone_after_s
        self.slot: int | None = None
        self.address: str | None = None
        self.stub: object | None = None
        self.away_since: float | None = None
        self.left: int | None = None  # the gone slot the game in flight has just left

    def pick(self, in_flight: bool) -> object | None:
        """The stub to push to now (None: no slot is live yet); `in_flight`: for a retry. When a
        retry leaves its gone slot, `left` names that slot: the game may have landed there
        unacknowledged, which the caller asks Redis before sending it elsewhere."""
        self.left = None
        live = self.membership.view.live
        now = time.monotonic()
        if self.slot is not None:
            if self.slot in live:
                self.away_since = None
            elif self.away_since is None:
                self.away_since = now
        gone = self.slot is None or (self.away_since is not None
                                     and now - self.away_since >= self.gone_after_s)
        if in_flight and not gone:
            slot = self.slot
        else:
            candidates = set(live) | (set() if gone else {self.slot})
            if not candidates:
                return None
            slot = ticket_slot(self.ticket, list(candidates))
        if slot != self.slot:
            if in_flight and self.slot is not None:
                self.left = self.slot
            if self.slot is not None:
                why = f"shard {self.slot} is gone" if gone else f"shard {slot} joined"
                log.warning("actor %s: %s: games to replay shard %d from now on", self.identity, why, slot)
            self.slot, self.away_since = slot, None
        address = live.get(slot, self.address)
        if address != self.address:
            log.info("actor %s: games to replay shard %d at %s", self.identity, slot, address)
            self.address, self.stub = address, self.stub_for(address)
        return self.stub
