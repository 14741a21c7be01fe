"""Replay split into shards: several replay processes (each with its own Redis key prefix or its
own Redis), so that ingest scales past what one process takes.

- An actor pushes every game to one shard, chosen by a stable hash of its actor id
  (`shard_assignment.py`; or the one address it is given: `muzero up` deals its actors out in
  turn): a retried push goes where the first one went, so a game's key is deduplicated by the
  shard that holds it.
- The learner samples across the shards with prioritised sampling kept correct over all of them:
  each of the B rows of a batch goes to shard i with probability P_i / sum(P) (P_i: the shard's
  sum of priority^alpha, as it last reported it), each shard draws its rows in proportion to its
  own priorities, so a position j is drawn with probability p_j / sum(P), as from one replay; the
  importance weights are recomputed over every shard from the sampled priorities and the
  shards' totals. A shard held back by its rate limiter is left out of that batch (its rows are
  drawn from the others in proportion to their totals) and asked again at the next.
- A shard that fails or does not answer within SHARD_DEADLINE_S (a frozen or overloaded process:
  a healthy one answers in milliseconds, nobody waits for its rate limiter) is excluded: first for
  RETRY_AWAY_S, doubling at each failure in a row up to MAX_AWAY_S. When an exclusion ends it is
  probed with a GetStats in the background and readmitted only once that answers, so a frozen
  shard costs the batch in flight one deadline per outage and nothing after; a shard that answers
  probes but not batches costs one deadline per exclusion: once its exclusion has grown to
  MAX_AWAY_S, deadline / MAX_AWAY_S of the time (1.7 % at the 1 s floor; the deadline grows with
  the shard's own slowest recent answers, `deadline()`). `on_away` hears the set of excluded shards,
  by address, whenever it changes (the learner's health names them).
- Priority updates go back to the shard each row came from (position ids are per shard).

One shard is the plain case: the whole batch from one replay, the same weights it computes.

Membership can change (`shard_registry.py`: replicas of one service, each holding a slot,
found in the registry by a learner given one replay address and MUZERO_REDIS_URL): the shards
are then the registry's slots, numbered by slot (the list of stubs is grown in place to
MAX_SLOTS, so that whoever sizes per-shard state by it, the batch source's priority queues and
senders, has room for every slot). A slot that joins is asked its totals before it gets rows;
one that moves (a new address: a restarted replica) gets a new stub and its totals asked again;
one whose lease expired (or whose replica is starting) is away ("no replica serves it") and
gives no rows until a replica serves it again. Priorities go to a slot's stub of the moment:
those of rows drawn before it moved reach the restarted replica, which leaves them out (its
rebuilt index numbers rows in a new epoch, so an old id matches no position)."""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import grpc
import numpy as np

from muzero_core.replay_buffer import Batch, importance_weights
from services.runtime.grpc_runtime import refused_for_good
from services.shards.shard_registry import MAX_SLOTS, ShardMembership, membership_from_environment
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import BatchShape, WireError, decode_array, decode_batch

log = logging.getLogger("muzero.replay_shards")

RETRY_AWAY_S = 2.0  # a shard's first exclusion after a failure; it doubles at each failure in a row
MAX_AWAY_S = 60.0
# one of several shards is never held for its rate limiter (max_wait_s 0) and answers a batch in
# milliseconds (p99 108 ms at 64 actors on a loaded 2-core machine, bench/README): a call past
# its deadline is a frozen or drowning shard, whose rows the others give instead. The deadline is
# SHARD_DEADLINE_S, or DEADLINE_FACTOR times the shard's slowest recent answer where that is more
# (a machine loaded as a whole slows every shard: they are not excluded for it), at most
# CALL_TIMEOUT_S
SHARD_DEADLINE_S = 1.0
DEADLINE_FACTOR = 4.0
SLOWEST_DECAY = 0.98  # per answer: the slowest recent answer forgets an old spike over ~50 calls
CALL_TIMEOUT_S = 15.0  # one replay: it may hold a SampleBatch for its rate limiter


class ShardRefused(Exception):
    """A shard refuses this learner for good (another run's config, a wrong token)."""


@dataclass
class DrawnBatch:
    batch: Batch
    shards: np.ndarray  # [B] the shard each row came from

    def priorities_by_shard(self, priorities: np.ndarray) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """(shard, position ids, priorities) for each shard that gave rows to this batch."""
        ids = self.batch.position_ids
        return [(int(s), ids[self.shards == s], priorities[self.shards == s])
                for s in np.unique(self.shards)]


@dataclass
class NotDrawn:
    reason: str
    unavailable: bool  # a shard (or the only replay) could not be reached


class _NoReplica:
    """A slot's place before any replica has held it: never called (no rows come from it)."""

    def __getattr__(self, name: str):
        raise RuntimeError(f"replay shard slot has no replica yet: {name} was called on it")


class _Done:
    """A blocking call made at once, with a future's result()."""

    def __init__(self, method, request) -> None:
        try:
            self.reply, self.error = method(request, timeout=CALL_TIMEOUT_S, wait_for_ready=True), None
        except grpc.RpcError as exc:
            self.reply, self.error = None, exc

    def result(self):
        if self.error is not None:
            raise self.error
        return self.reply


def _concatenate(parts: list[Batch]) -> Batch:
    return Batch(*(np.concatenate(arrays) for arrays in zip(*parts)))


class ShardedSampler:
    def __init__(self, stubs: list[pb_grpc.ReplayStub], fingerprint: pb.ConfigFingerprint,
                 batch_size: int, beta: float, seed: int,
                 on_error: Callable[[str, grpc.RpcError], None] | None = None,
                 shape: BatchShape | None = None, addresses: list[str] | None = None,
                 on_away: Callable[[dict[int, str]], None] | None = None,
                 membership: ShardMembership | None = None,
                 stub_for: Callable[[str], pb_grpc.ReplayStub] | None = None) -> None:
        """shape: what every shard's rows must look like (None: only consistent with themselves);
        addresses: the shards' names in logs and health; on_away: {shard: why} of the excluded
        shards, called whenever that changes; membership and stub_for (together): the shards
        are the registry's slots, `stubs` is refilled in place with a stub per slot (default:
        from the environment, shard_registry.client_registry, else the fixed list given)."""
        if membership is None and stub_for is None and len(stubs) == 1:
            found = membership_from_environment(list(addresses or ["#0"]))
            if found is not None:
                membership, stub_for = found
        if (membership is None) != (stub_for is None):
            raise ValueError("ShardedSampler: membership and stub_for go together")
        self.membership, self.stub_for = membership, stub_for
        self.view_version = -1
        self.single = membership is None and len(stubs) == 1  # one replay: the plain case
        addresses = list(addresses or [f"#{i}" for i in range(len(stubs))])
        if membership is not None:  # every slot has its place from the start (see the module doc)
            stubs[:] = [_NoReplica() for _ in range(MAX_SLOTS)]
            addresses = [f"slot {i}" for i in range(MAX_SLOTS)]
        self.present = set() if membership is not None else set(range(len(stubs)))
        self.stubs = stubs
        self.shape = shape
        self.addresses = addresses
        self.on_away = on_away or (lambda away: None)
        self.slowest = np.zeros(len(stubs))  # seconds: each shard's slowest recent answer, decaying
        self.fingerprint = fingerprint
        self.batch_size = batch_size
        self.beta = beta
        self.rng = np.random.default_rng([seed, 77])
        self.on_error = on_error or (lambda method, exc: None)
        # last reported (sum of priority^alpha, positions); unknown at first: equal shares
        self.totals = np.ones(len(stubs))
        self.positions = np.zeros(len(stubs), np.int64)
        self.away_until = np.zeros(len(stubs))
        self.away_for = np.full(len(stubs), RETRY_AWAY_S)  # the next exclusion's length
        self.away: dict[int, str] = {}  # excluded shards: why
        self.probes: dict[int, grpc.Future] = {}  # GetStats in flight to an excluded shard
        self.away_logged = [False] * len(stubs)
        # shards whose totals are to be asked before they get rows (one replay: its share is
        # the whole batch anyway)
        self.unknown_totals: set[int] = set() if self.single else set(self.present)
        self.rows_drawn = np.zeros(len(stubs), np.int64)  # per shard, since this process started

    def _follow_membership(self) -> None:
        """The registry's latest view: slots that joined or moved get a stub (and their totals
        asked), slots without a live lease are away."""
        if self.membership is None:
            return
        view = self.membership.view
        if view.version == self.view_version:
            return
        self.view_version = view.version
        before = dict(self.away)
        for slot, address in sorted(view.live.items()):
            if slot >= len(self.stubs):
                continue  # the registry never hands out such a slot
            if slot in self.present and self.addresses[slot] == address:
                continue
            old = self.addresses[slot]
            log.info("replay shard %d at %s%s", slot, address,
                     "" if old.startswith("slot ") else f" (was {old})")
            self.stubs[slot] = self.stub_for(address)
            self.addresses[slot] = address
            self.present.add(slot)
            self.probes.pop(slot, None)
            self.slowest[slot], self.away_until[slot], self.away_for[slot] = 0.0, 0.0, RETRY_AWAY_S
            self.away.pop(slot, None)
            self.away_logged[slot] = False
            self.unknown_totals.add(slot)
        for slot in sorted(view.known - set(view.live)):
            if slot >= len(self.stubs):
                continue
            self.present.discard(slot)
            self.probes.pop(slot, None)
            why = (f"replay shard {slot} ({self.addresses[slot]}): no replica serves it (its lease "
                   "expired, or its replica is starting)")
            if self.away.get(slot) != why:
                log.warning("%s: left out of batches until one does", why)
                self.away[slot] = why
        if self.away != before:
            self.on_away(dict(self.away))

    def _failed(self, shard: int, method: str, exc: grpc.RpcError) -> None:
        self.on_error(method, exc)
        if refused_for_good(exc):
            which = "replay" if self.single else f"replay shard {shard}"
            raise ShardRefused(f"{which} refuses the learner ({exc.code().name}): {exc.details()}")
        if not self.single:  # the others give its rows meanwhile; one replay is simply retried
            self._exclude(shard, f"{method.rsplit('/', 1)[-1]}: {exc.code().name}")
        elif not self.away_logged[shard]:  # once per outage
            log.warning("replay unavailable (%s): retrying", exc.code().name)
            self.away_logged[shard] = True

    def _exclude(self, shard: int, why: str) -> None:
        length = float(self.away_for[shard])
        self.away_until[shard] = time.monotonic() + length
        self.away_for[shard] = min(length * 2, MAX_AWAY_S)
        first = shard not in self.away
        self.away[shard] = f"replay shard {shard} ({self.addresses[shard]}): {why}"
        if not self.away_logged[shard]:  # once per outage
            log.warning("%s: left out of batches, probed again after %.0f s (doubling while it fails, "
                        "up to %.0f s)", self.away[shard], length, MAX_AWAY_S)
            self.away_logged[shard] = True
        if first:
            self.on_away(dict(self.away))

    def _back(self, shard: int) -> None:
        self.away_for[shard] = RETRY_AWAY_S
        if self.away.pop(shard, None) is not None:
            self.on_away(dict(self.away))
        if self.away_logged[shard]:
            log.info("replay%s answers again", "" if self.single else f" shard {shard}")
            self.away_logged[shard] = False

    def _probe(self, now: float) -> None:
        """Excluded shards whose time is up are asked for their stats in the background, and
        readmitted once they answer: the batch being drawn never waits for them."""
        for shard in list(self.away):
            if shard not in self.present:  # no replica serves it: nothing to probe
                continue
            probe = self.probes.get(shard)
            if probe is None:
                if self.away_until[shard] <= now:
                    self.probes[shard] = self.stubs[shard].GetStats.future(
                        pb.StatsRequest(), timeout=self.deadline(shard))
                continue
            if not probe.done():
                continue
            del self.probes[shard]
            try:
                stats = probe.result()
            except grpc.RpcError as exc:
                self._failed(shard, "/muzero.v1.Replay/GetStats", exc)
                continue
            self._take_totals(shard, stats.priority_total, stats.positions)
            self._back(shard)

    def deadline(self, shard: int) -> float:
        if self.single:  # one replay may hold the call for its rate limiter
            return CALL_TIMEOUT_S
        return float(min(CALL_TIMEOUT_S, max(SHARD_DEADLINE_S, DEADLINE_FACTOR * self.slowest[shard])))

    def _answered(self, shard: int, asked: float) -> None:
        self.slowest[shard] = max(time.monotonic() - asked, self.slowest[shard] * SLOWEST_DECAY)

    def _take_totals(self, shard: int, total: float, positions: int) -> None:
        if np.isfinite(total) and total >= 0 and positions >= 0:
            self.totals[shard] = total
            self.positions[shard] = positions

    def _refresh_totals(self, shards: list[int]) -> None:
        """Shards that got no rows this time report their totals anyway, so that a shard whose
        share looked small is not left with a stale total."""
        asked = time.monotonic()
        calls = [(s, self.stubs[s].GetStats.future(pb.StatsRequest(), timeout=self.deadline(s)))
                 for s in shards]
        for shard, call in calls:
            try:
                stats = call.result()
            except grpc.RpcError as exc:
                self._failed(shard, "/muzero.v1.Replay/GetStats", exc)
                continue
            self._answered(shard, asked)
            self._back(shard)
            self._take_totals(shard, stats.priority_total, stats.positions)

    def _ask(self, counts: dict[int, int], max_wait_s: float) -> tuple[dict, dict[int, str]]:
        """Each shard's rows: {shard: (batch, sampled priorities)}, and why the others gave none."""
        calls = []
        asked = time.monotonic()
        for shard, count in counts.items():
            request = pb.SampleBatchRequest(fingerprint=self.fingerprint, batch_size=count,
                                            max_wait_s=max_wait_s)
            method = self.stubs[shard].SampleBatch
            if self.single:  # a blocking call: a future costs grpc a thread per call
                calls.append((shard, count, _Done(method, request)))
            else:
                calls.append((shard, count, method.future(request, timeout=self.deadline(shard))))
        got, refused = {}, {}
        for shard, count, call in calls:
            try:
                reply = call.result()
            except grpc.RpcError as exc:
                self._failed(shard, "/muzero.v1.Replay/SampleBatch", exc)
                refused[shard] = f"shard {shard}: {exc.code().name}"
                continue
            self._answered(shard, asked)
            self._back(shard)
            if not (np.isfinite(reply.priority_total) and reply.priority_total >= 0):
                raise WireError(f"shard {shard}: priority_total {reply.priority_total} is not a sum "
                                "of priorities")
            self.totals[shard], self.positions[shard] = reply.priority_total, reply.positions
            if not reply.ready:
                refused[shard] = reply.reason if self.single else f"shard {shard}: {reply.reason}"
                continue
            shape = dataclasses.replace(self.shape, rows=count) if self.shape is not None else None
            batch = decode_batch(reply.batch, shape)
            if self.single:  # the replay's own weights stand: its priorities are not needed
                priorities = np.ones(len(batch.position_ids))
            else:
                priorities = decode_array(reply.sampled_priorities, "sampled_priorities", "float64",
                                          (count,), finite=True)
            if len(batch.position_ids) != count or (priorities <= 0).any():
                raise WireError(f"shard {shard}: {len(batch.position_ids)} rows with sampled "
                                f"priorities {priorities.min(initial=0):g}.. for {count} asked")
            got[shard] = (batch, priorities)
        return got, refused

    def _allocate(self, rows: int, shards: list[int]) -> dict[int, int]:
        shares = self.totals[shards]
        shares = shares / shares.sum() if shares.sum() > 0 else np.full(len(shards), 1 / len(shards))
        counts = self.rng.multinomial(rows, shares)
        return {s: int(c) for s, c in zip(shards, counts) if c > 0}

    def sample(self, max_wait_s: float) -> DrawnBatch | NotDrawn:
        self._follow_membership()
        now = time.monotonic()
        self._probe(now)
        eligible = [s for s in sorted(self.present) if s not in self.away]
        if not eligible:
            if not self.present and not self.away:
                return NotDrawn("no replay shard is registered yet", unavailable=True)
            return NotDrawn("every replay shard is away", unavailable=True)
        fresh = [s for s in eligible if s in self.unknown_totals]
        if fresh:  # the first batch, too, in proportion to the shards' totals
            self._refresh_totals(fresh)
            self.unknown_totals.difference_update(fresh)
            eligible = [s for s in eligible if s not in self.away]
            if not eligible:
                return NotDrawn("every replay shard is away", unavailable=True)
        got: dict[int, tuple[Batch, np.ndarray]] = {}
        reasons: list[str] = []
        # one replay may hold the call for its rate limiter; with several, a held-back shard would
        # hold up every batch the others could give at once: they answer now, and when none is
        # ready the caller backs off and asks again
        wait = max_wait_s if self.single else 0.0
        for first_round in (True, False):  # the second draws the rows of shards that gave none
            rows = sum(len(p) for _, p in got.values())
            counts = self._allocate(self.batch_size - rows, eligible)
            answered, refused = self._ask(counts, wait)
            if first_round:
                self._refresh_totals([s for s in eligible if s not in counts])
            for shard, (batch, priorities) in answered.items():
                if shard in got:
                    batch = _concatenate([got[shard][0], batch])
                    priorities = np.concatenate([got[shard][1], priorities])
                got[shard] = (batch, priorities)
            reasons += refused.values()
            eligible = [s for s in eligible if s not in refused and s not in self.away
                        and self.totals[s] > 0]
            if sum(len(p) for _, p in got.values()) == self.batch_size or not eligible:
                break
            wait = 0.0  # the shards still eligible have rows now
        if sum(len(p) for _, p in got.values()) != self.batch_size:
            away = any(r.endswith(("UNAVAILABLE", "DEADLINE_EXCEEDED")) for r in reasons)
            return NotDrawn("; ".join(reasons) or "no replay shard has positions", unavailable=away)
        order = sorted(got)
        batch = _concatenate([got[s][0] for s in order])
        shards = np.concatenate([np.full(len(got[s][1]), s) for s in order])
        np.add.at(self.rows_drawn, shards, 1)
        if not self.single:  # over every shard that could have given rows, not one's share
            counted = sorted(set(eligible) | set(order))
            weights = importance_weights(np.concatenate([got[s][1] for s in order]),
                                         float(self.totals[counted].sum()),
                                         int(self.positions[counted].sum()), self.beta)
            batch = batch._replace(weights=weights)
        return DrawnBatch(batch, shards)
