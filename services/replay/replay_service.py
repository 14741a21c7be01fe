"""The replay service: the only one that talks to Redis.

Redis holds every game and its priorities; this process keeps the sampling index (muzero_core's
ReplayBuffer) in memory, rebuilt from Redis when it starts, builds batches for the learner and
hands games to reanalysis. A game is acknowledged to an actor only once Redis has it.
The rate limiter holds back whichever side runs ahead; the reanalysis budget keeps reanalysis at
the config's share of the search (counted in positions, so it holds for any number of reanalysers
on any hardware), and none at all with reanalyze=false."""

from __future__ import annotations

import contextlib
import logging
import sys
import threading
import time
import zlib
from collections.abc import Iterator
from dataclasses import dataclass

import grpc
import numpy as np

from muzero_core.batch_windows import warm_up as warm_up_windows
from muzero_core.game import GameRecord
from muzero_core.replay_buffer import ReplayBuffer, window_games
from muzero_core.schedule import RunSchedule
from muzero_core.targets import n_step_targets
from services.batches.batch_encoding import write_array, write_batch
from services.replay.game_intake import intake_game
from services.replay.game_intake import warm_up as warm_up_intake
from services.replay.game_validation import GameLimits, GameRejected, check_game, check_targets
from services.replay.group_commit import GroupCommit
from services.replay.replay_store import (
    TARGETS_STALE,
    TARGETS_UPDATED,
    AddResult,
    OrderTail,
    RedisReplayStore,
    StoreFull,
    StorePersistenceFailed,
    StoreReadOnly,
    StoreUnavailable,
)
from services.runtime.health_board import HealthBoard
from services.runtime.metrics import ReplayMetrics
from services.runtime.wait_slots import UNLIMITED, WaitSlots
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import WireError, decode_array, encode_array
from services.wire.fingerprint import FIELDS, differences

log = logging.getLogger("muzero.replay")

MAX_BATCH = 4096
MAX_WAIT_S = 30.0
CLAIM_S = 60.0  # a game handed to a reanalyser is not handed to another for this long
INTAKE_THREADS = 2
INDEX_CHUNK = 16  # games a group commit adds to the index per turn of the index lock
SAMPLER_TURN_S = 0.005  # the most a group's index writes wait between chunks for samplers
# A thread that wants the GIL waits this long before the holder is asked to let go (Python's
# default 5 ms); with dozens of AddGames threads runnable, a SampleBatch waited several turns.
# Process-wide: the replay process is all this service.
GIL_SWITCH_S = 0.001
# Training steps (issue 35): a step the learner cannot have reached freezes a game's targets for
# good (every later reanalysis is "stale"). The replay's view of the learner's step is the newest
# it was told (stored games, reanalysers' requests) plus a step per batch served since; a step
# beyond that plus the slack (STEP_SLACK, or as much again as the step itself: a learner that
# trained on other shards meanwhile, or resumed from a checkpoint newer than Redis' games) is
# refused. Where nothing is known yet (an empty Redis), only MAX_TRAINING_STEP bounds it.
STEP_SLACK = 10_000
MAX_TRAINING_STEP = 1 << 40
# Each index numbers its positions from EPOCH_ROWS x its epoch (a counter in Redis, one per
# rebuild), so a priority for a position of an older index (a batch sampled before a restart or
# a reload) matches no position of this one and is dropped, not written onto another game's.
EPOCH_ROWS = 1 << 40
EPOCH_COUNT = 1 << 22  # EPOCH_ROWS x EPOCH_COUNT = 2^62: ids stay positive int64
# what Redis can be, each a health problem of its own (NOT_SERVING); one at a time
STORE_REASONS = tuple(e.reason for e in (StoreUnavailable, StoreFull, StoreReadOnly, StorePersistenceFailed))
# how long health says `redis_wiped` after Redis lost the run's data: seen (the log and
# muzero_replay_redis_wiped_total keep it), but shorter than a container probe's patience (4 x 15 s),
# which would restart a replay that works
WIPED_NOTICE_S = 30.0


@dataclass
class Claim:
    """A game handed to a reanalyser: only that caller may update its targets."""
    ends: float  # monotonic time after which it may be handed to another
    peer: str  # the caller's address, as gRPC sees it


def _tail_text(tail: OrderTail | None) -> str:
    return "nothing" if tail is None else f"{tail.length}, {tail.last!r}, {tail.next_id!r}"


def fingerprint_record(fingerprint: pb.ConfigFingerprint) -> dict:
    """The fingerprint as Redis keeps it (P:fingerprint, JSON)."""
    def plain(value):
        return list(value) if not isinstance(value, (str, int, float, bool)) else value
    return {name: plain(getattr(fingerprint, name)) for name in FIELDS}


class ReplayServicer(pb_grpc.ReplayServicer):
    def __init__(self, config, fingerprint: pb.ConfigFingerprint, store: RedisReplayStore,
                 metrics: ReplayMetrics, insert_wait_s: float = 10.0,
                 limits: GameLimits | None = None, board: HealthBoard | None = None,
                 slots: WaitSlots = UNLIMITED) -> None:
        self.config = config
        self.slots = slots  # rate-limited calls beyond these answer at once instead of waiting
        self.board = board  # where a full Redis is reported (health NOT_SERVING)
        self.limits = limits or GameLimits.from_config(config)
        self.fingerprint = fingerprint
        self.obs_dim = int(fingerprint.observation_shape[0])
        self.action_count = int(fingerprint.action_count)
        self.store = store
        # the cap is the config's, whoever built the store (serve.py passes the game window only)
        store.max_positions = config.replay_max_positions
        self.metrics = metrics
        self.insert_wait_s = insert_wait_s
        self.buffer = self._empty_index()
        self.needs_rebuild = False  # set when a write's outcome in Redis is unknown
        # the acting, sampling and reanalysis decisions of muzero_core/schedule.py, the same
        # object the embedded trainer asks; answered to the actors, learner and reanalysers
        self.schedule = RunSchedule(config)
        self.schedule_resumed = False  # from Redis, once, at the first rebuild
        self.saved_counts: dict | None = None  # what save_schedule last wrote
        self.lock = threading.Lock()  # the index
        # sampling first (issue 32): at most this many AddGames decode and check games at once;
        # the rest wait off the GIL, so that a SampleBatch competes with a few threads for it,
        # not with every actor's
        self.intake_slots = threading.BoundedSemaphore(INTAKE_THREADS)
        sys.setswitchinterval(GIL_SWITCH_S)
        # games are written to Redis outside the lock, concurrent AddGames in one pipeline
        self.commit: GroupCommit = GroupCommit(self.store.add_games, self._index_written, max_items=256)
        self.changed = threading.Condition(self.lock)
        self.samplers_waiting = 0  # SampleBatch calls waiting for the index lock (_sampler_turn)
        self.samplers_lock = threading.Lock()
        # each shard (its own key prefix) samples from its own stream
        self.rng = np.random.default_rng([config.seed + 4242, zlib.crc32(store.prefix.encode())])
        self.games_added_total = 0
        self.claims: dict[int, Claim] = {}  # game id -> who holds it, until when
        self.tail: OrderTail | None = None  # P:order's end as this index expects it
        self.epoch: int | None = None  # of the index (see EPOCH_ROWS)
        self.bad_order_entries: set[bytes] = set()  # P:order entries that are no game id
        self.known_step: int | None = None  # newest training step told (see STEP_SLACK)
        self.batches_served = 0  # since the newest known step grew
        self.record = fingerprint_record(fingerprint)
        self.wiped_at: float | None = None  # when Redis was last found without our fingerprint
        self.skipped_stored: set[int] = set()  # stored games the index refused (logged once each)
        self.unreanalysable: set[int] = set()  # games whose reanalysis came back unusable
        # compiled (or loaded from numba's cache) now, not inside the first actor's AddGames
        n_step_targets(np.zeros(1, np.float32), np.zeros(1, np.float32), 0.0, config.td_steps,
                       config.discount)
        warm_up_intake(self.obs_dim, self.action_count)
        warm_up_windows(self.obs_dim, self.action_count)

    def _empty_index(self) -> ReplayBuffer:
        c = self.config  # the store decides eviction; the index follows it
        return ReplayBuffer(self.obs_dim, self.action_count, max_games=1 << 62,
                            unroll_steps=c.unroll_steps, td_steps=c.td_steps, discount=c.discount,
                            alpha=c.priority_alpha, beta=c.priority_beta,
                            fresh_bootstrap=c.target_network_interval > 0)

    def rebuild(self) -> None:
        """Load the index from Redis: at start, and after a write whose outcome is unknown; at
        start also the schedule's counts."""
        started = time.perf_counter()
        with self.lock:
            self._rebuild_locked()
            if not self.schedule_resumed:
                self._resume_schedule()
        log.info("index rebuilt from Redis: %d games, %d positions in %.2f s", self.buffer.num_games,
                 self.buffer.num_positions, time.perf_counter() - started)

    def _resume_schedule(self) -> None:
        """The counts this prefix's last replay saved: the rate limiter and the reanalysis budget
        go on from them, as `muzero train --resume` does from its checkpoint's."""
        counts = self.store.load_schedule()
        self.schedule_resumed = True
        if counts is None:
            return
        try:
            self.schedule.load_counts(counts)
        except (KeyError, ValueError) as exc:  # written by hand, or by other code: start over
            log.warning("the schedule's counts in Redis are unreadable (%r): counting from 0", exc)
            return
        log.info("schedule resumed from Redis: %d positions inserted, %g batches sampled, %d "
                 "positions reanalysed", self.schedule.limiter.inserted, self.schedule.limiter.sampled,
                 self.schedule.reanalysis.reanalysed)

    def save_schedule(self) -> None:
        """The schedule's counts into Redis (the health loop, every few seconds, and at the end).
        Raises StoreUnavailable."""
        with self.lock:
            counts = self.schedule.counts()
        if counts == self.saved_counts:  # an idle replay writes nothing every 2 s
            return
        self.store.save_schedule(counts)
        self.saved_counts = counts

    def _rebuild_locked(self) -> None:
        # counts P:positions where a Redis written by older code lacks it, before the next write
        stored = self.store.stored_positions()
        tail = self.store.order_tail()  # before the load: a change in between shows next check
        epoch = self.store.next_index_epoch(self.epoch) % EPOCH_COUNT
        index = self._empty_index()
        index.base_id = index.head_id = index.tail_id = epoch * EPOCH_ROWS
        for game_id, game in self.store.load(on_undecodable=self._skip_stored,
                                             on_bad_entry=self._skip_order_entry):
            try:
                check_game(game, self.limits)
                index.add_game(game, game_id=game_id)  # validates before it changes anything
            except ValueError as exc:
                self._skip_stored(game_id, exc)
        had = self.buffer.num_games
        self.buffer, self.tail, self.epoch = index, tail, epoch
        self.saved_counts = None  # Redis may have lost them with the games: write them again
        self.needs_rebuild = False
        self._learn_step(max((e.training_step for e in index.games.values()), default=None))
        self._refresh_gauges()
        if stored != index.num_positions:  # games left out of the index still count against the cap
            log.warning("Redis holds %d positions, the index %d", stored, index.num_positions)
        if had and not tail.length:
            log.warning("the index held %d games and Redis holds none under '%s': Redis lost them "
                        "(wiped, or a new server without its files)", had, self.store.prefix)

    def _skip_order_entry(self, raw: bytes) -> None:
        """An entry of P:order that is no game id: skipped and counted, once each."""
        if raw in self.bad_order_entries:
            return
        self.bad_order_entries.add(raw)
        self.metrics.bad_order_entries.inc()
        log.error("entry %r of %s:order is no game id: left out of the index", raw[:40], self.store.prefix)

    def check_index(self) -> bool:
        """Compares the end of P:order with what the index expects, with no write in flight, and
        reloads the index where they differ (another writer on this prefix, a Redis restored
        from an older file, keys deleted by hand). Called by the health loop; True if reloaded.
        Raises StoreUnavailable."""
        with self.commit.exclusive():  # self.tail changes only in a write's turn: not now
            tail = self.store.order_tail()  # without the index lock: sampling goes on meanwhile
            if tail == self.tail and not self.needs_rebuild:
                return False
            if tail != self.tail:
                log.warning("the index disagrees with Redis (the order list's length, last id and "
                            "next id: %s expected, %s found): reloading it", _tail_text(self.tail),
                            _tail_text(tail))
                self.metrics.index_drift.inc()
            with self.lock:
                self._rebuild_locked()
            log.warning("index reloaded from Redis: %d games", self.buffer.num_games)
        return True

    def check_redis(self) -> None:
        """The health loop's look at Redis, every few seconds: does it take writes (each reason
        its own health problem), does it still hold this run (the fingerprint), does the index
        match it. Raises nothing: what is wrong is on the board, or logged."""
        try:
            self._check_redis()
        except Exception:  # a Redis shape nothing here expects (WRONGTYPE...): the replay goes on
            log.exception("the health check of Redis failed")

    def _check_redis(self) -> None:
        assert self.board is not None
        try:
            self.store.check_writable()
        except StoreUnavailable as exc:
            self.metrics.redis_up.set(int(exc.reason != "redis_unreachable"))
            self._report_store(exc)
            return
        self.metrics.redis_up.set(1)
        if StoreUnavailable.reason in self.board.problems:
            log.warning("Redis is back")
        for reason in STORE_REASONS:
            if reason != StoreFull.reason:  # a few bytes fit where a game did not: a write says
                self.board.clear(reason)
        try:
            self._check_fingerprint()
            self.check_index()
            self.save_schedule()
        except StoreUnavailable as exc:  # went away meanwhile: the next look reports it
            log.warning("Redis went away during the health check: %s", exc)

    def _report_store(self, exc: StoreUnavailable) -> None:
        """One reason at a time: the one Redis gives now."""
        assert self.board is not None
        for reason in STORE_REASONS:
            if reason != exc.reason:
                self.board.clear(reason)
        if exc.reason == "redis_full":
            self.metrics.redis_full.set(1)
        self.board.report(exc.reason, str(exc))

    def _check_fingerprint(self) -> None:
        assert self.board is not None
        state = self.store.fingerprint_state(self.record)
        if state == "foreign":
            self.board.report("redis_foreign", f"Redis prefix '{self.store.prefix}' now holds another "
                              "run's config fingerprint: its games are not this run's")
            return
        self.board.clear("redis_foreign")
        if state == "missing":
            log.warning("Redis no longer holds this run's fingerprint under '%s' (the index has %d "
                        "games): it was wiped, or replaced by a server without its files; claiming "
                        "it again", self.store.prefix, self.buffer.num_games)
            self.store.claim_fingerprint(self.record)
            self.wiped_at = time.monotonic()
            self.metrics.redis_wiped.inc()
            self.board.report("redis_wiped", "Redis lost this run's data (fingerprint gone) at "
                              f"{time.strftime('%H:%M:%S')}: the games stored before are gone", degraded=True)
        elif self.wiped_at is not None and time.monotonic() - self.wiped_at > WIPED_NOTICE_S:
            self.wiped_at = None
            self.board.clear("redis_wiped")

    def _ensure_index(self, context) -> None:
        """Called without the lock: a write that failed midway may have landed in Redis (the
        reply was lost), so the index is reloaded before it is used again, with no write in
        flight meanwhile (writes happen outside the lock, in the group commit)."""
        if not self.needs_rebuild:
            return
        with self.commit.exclusive(), self.lock:
            if not self.needs_rebuild:
                return
            try:
                self._rebuild_locked()
                log.info("index reloaded from Redis after a failed write: %d games", self.buffer.num_games)
            except StoreUnavailable as exc:
                self._unavailable(context, exc)

    def _skip_stored(self, game_id: int, exc: Exception) -> None:
        """A game in Redis the learner cannot train on (written before these checks, or by hand):
        left out of the index, so that one bad game cannot stop the replay at every start."""
        if game_id in self.skipped_stored:
            return
        self.skipped_stored.add(game_id)
        self.metrics.skipped_stored.inc()
        log.error("stored game %d left out of the index: %s", game_id, exc)

    def _refresh_gauges(self) -> None:
        self.metrics.games.set(self.buffer.num_games)
        self.metrics.positions.set(self.buffer.num_positions)
        self.metrics.samples_per_insert.set(self.schedule.limiter.samples_per_insert())

    def _check(self, request, context) -> None:
        if request.fingerprint == self.fingerprint:  # one compiled comparison: every call asks
            return
        diff = differences(self.fingerprint, request.fingerprint)
        if diff:
            context.abort(grpc.StatusCode.FAILED_PRECONDITION,
                          "config fingerprint differs from replay's: " + "; ".join(diff))

    def _unavailable(self, context, exc: StoreUnavailable) -> None:
        # Redis answers but takes no writes (full, a replica, a disk error): as bad as away
        if exc.reason != StoreUnavailable.reason:
            if isinstance(exc, StoreFull):
                self.metrics.redis_full.set(1)
            if self.board is not None:
                self._report_store(exc)
            context.abort(grpc.StatusCode.UNAVAILABLE, f"replay cannot write to Redis: {exc}")
        self.metrics.redis_up.set(0)
        context.abort(grpc.StatusCode.UNAVAILABLE, f"replay cannot reach Redis: {exc}")

    def _written(self) -> None:
        """A write landed: Redis is up, has room and takes writes."""
        self.metrics.redis_up.set(1)
        self.metrics.redis_full.set(0)
        if self.board is not None:
            for reason in STORE_REASONS:
                if reason != StoreUnavailable.reason:  # the health loop's, from PING
                    self.board.clear(reason)

    # training steps (see STEP_SLACK) ---------------------------------------------------------
    def _learn_step(self, step: int | None) -> None:
        """A training step known to be real (or accepted as such) moves the replay's view on."""
        if step is not None and (self.known_step is None or step > self.known_step):
            self.known_step, self.batches_served = step, 0

    def step_limit(self) -> int:
        """The newest training step a peer may claim now."""
        if self.known_step is None:
            return MAX_TRAINING_STEP
        reached = self.known_step + self.batches_served
        return min(MAX_TRAINING_STEP, reached + max(STEP_SLACK, reached))

    def _step_problem(self, field: str, step: int) -> str | None:
        if step < 0:
            return f"{field} must be 0 or more, got {step}"
        limit = self.step_limit()
        if step > limit:
            return (f"{field} {step} is beyond any step the learner can have reached (the newest "
                    f"known is {self.known_step}, {self.batches_served} batches served since; "
                    f"at most {limit} is taken)")
        return None

    # actors ------------------------------------------------------------------------------------
    def AddGames(self, request, context):
        self._check(request, context)
        games, refused = [], None
        with self.intake_slots:
            for i, message in enumerate(request.games):
                try:  # every check before anything is written; the priorities with the game
                    taken = intake_game(message, self.obs_dim, self.action_count, self.limits,
                                        self.config.td_steps, self.config.discount)
                except (WireError, GameRejected) as exc:
                    refused = f"games[{i}]: {exc}"
                    break
                if (problem := self._step_problem(f"games[{i}].training_step", taken.game.training_step)):
                    refused = problem
                    break
                games.append((message.game_key, taken.game, message.actor_id,
                              int(message.weights_version), taken.value_targets))
        if refused is not None:  # aborted outside the slot (abort raises)
            self.metrics.rejected.inc()
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, refused)
        if len({key for key, *_ in games}) != len(games):
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, "two games in one request share a game_key")
        deadline = time.monotonic() + self.insert_wait_s
        self._ensure_index(context)
        with self.slots.slot() as may_wait, self.changed:
            while (reason := self.schedule.insert_block_reason(self.buffer.num_positions)) is not None:
                self.metrics.rate_limited.labels(side="insert").inc()
                remaining = deadline - time.monotonic()
                if not may_wait or remaining <= 0 or not context.is_active():
                    context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED, f"{reason}: retry later")
                self.changed.wait(min(remaining, 1.0))
        # written outside the lock, together with whatever other AddGames are waiting: one Redis
        # round trip for all of them, and batches are served meanwhile
        try:
            results = self.commit.submit(games)
        except StoreUnavailable as exc:
            self.needs_rebuild = True  # a pipeline may have stored some games before failing
            self._unavailable(context, exc)
        stored = sum(1 for r in results if r.stored)
        return pb.AddGamesResponse(stored=stored, duplicates=len(results) - stored)

    def _index_written(self, games: list[tuple[str, GameRecord, str, int, np.ndarray]],
                       results: list[AddResult]) -> None:
        """The group commit's second half: the games Redis took, into the index, in Redis' order,
        INDEX_CHUNK at a time: a group holds up to 256 games, and a SampleBatch waiting for the
        index lock goes between two chunks (sampling first), not after the whole group."""
        self._written()
        for start in range(0, len(games), INDEX_CHUNK):
            # the lock is free here: a waiting sampler takes it before the next chunk (bounded,
            # so that a stream of samplers cannot hold the index writes off for long)
            turn_ends = time.monotonic() + SAMPLER_TURN_S
            while start and self.samplers_waiting and time.monotonic() < turn_ends:
                time.sleep(0.0001)
            self._index_chunk(games[start:start + INDEX_CHUNK], results[start:start + INDEX_CHUNK])

    def _index_chunk(self, games: list[tuple[str, GameRecord, str, int, np.ndarray]],
                     results: list[AddResult]) -> None:
        with self.changed:
            stored = duplicates = 0
            for (_, game, _, _, value_targets), result in zip(games, results, strict=True):
                self.buffer.evict(result.evicted)
                self.metrics.evicted.inc(len(result.evicted))
                self._follow_tail(result)
                if not result.stored:
                    duplicates += 1
                    continue
                self._learn_step(game.training_step)
                try:
                    self.buffer.add_game(game, game_id=result.game_id, value_targets=value_targets,
                                         validated=True)  # checked in AddGames (game_intake)
                except ValueError as exc:  # checked above, so a bug: Redis decides at the next use
                    log.exception("game %d stored but not indexed: %s", result.game_id, exc)
                    self.needs_rebuild = True
                self.schedule.stored(game.length)
                self.metrics.positions_added.inc(game.length)
                stored += 1
            self.metrics.games_added.inc(stored)
            self.games_added_total += stored
            self.metrics.duplicates.inc(duplicates)
            if self.epoch is not None and self.buffer.tail_id >= (self.epoch + 1) * EPOCH_ROWS - (1 << 30):
                self.needs_rebuild = True  # the epoch's ids run out: the next index takes the next
            self._refresh_gauges()
            self.changed.notify_all()

    def _follow_tail(self, result: AddResult) -> None:
        """P:order's end after this write, as the ADD_GAME script leaves it."""
        if self.tail is None:
            return
        length, last, next_id = self.tail.length - len(result.evicted), self.tail.last, self.tail.next_id
        if result.stored:
            length += 1
            last = next_id = str(result.game_id).encode()
        self.tail = OrderTail(length, last, next_id)

    # learner -----------------------------------------------------------------------------------
    def SampleBatch(self, request, context):
        self._check(request, context)
        size = request.batch_size
        if not 1 <= size <= MAX_BATCH:
            context.abort(grpc.StatusCode.INVALID_ARGUMENT,
                          f"batch_size must be in [1, {MAX_BATCH}], got {size}")
        if not 0 <= request.max_wait_s <= MAX_WAIT_S:
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, f"max_wait_s must be in [0, {MAX_WAIT_S}]")
        deadline = time.monotonic() + request.max_wait_s
        self._ensure_index(context)
        with self.slots.slot() as may_wait, self._sampler_turn():
            while (reason := self.schedule.sample_block_reason(self.buffer.num_positions)) is not None:
                remaining = deadline - time.monotonic()
                if not may_wait or remaining <= 0 or not context.is_active():
                    self.metrics.rate_limited.labels(side="sample").inc()
                    return pb.SampleBatchResponse(ready=False, reason=reason,
                                                  priority_total=self.buffer.priority_total(),
                                                  positions=self.buffer.num_positions)
                self.changed.wait(min(remaining, 0.5))
            started = time.perf_counter()
            batch = self.buffer.sample_batch(size, self.rng)
            sampled = self.buffer.priorities_of(batch.position_ids)
            total, positions = self.buffer.priority_total(), self.buffer.num_positions
            # a learner sampling across shards asks each for its share of a batch: the rate
            # limiter counts batches of the config's size
            self.schedule.sampled(size / self.config.batch_size)
            self.batches_served += 1  # a learner step each, at most (see STEP_SLACK)
            self.metrics.batch_build.observe(time.perf_counter() - started)
            self.metrics.batches.inc()
            self._refresh_gauges()
            self.changed.notify_all()
        # encoded outside the lock, in place in the reply (no Tensor built and copied per field)
        reply = pb.SampleBatchResponse(ready=True, priority_total=total, positions=positions)
        write_batch(reply.batch, batch)
        write_array(reply.sampled_priorities, sampled)
        return reply

    @contextlib.contextmanager
    def _sampler_turn(self) -> Iterator[None]:
        """The index lock (as `self.changed`) for a sampler: counted while it waits, so that the
        index writes of a group commit let it in between their chunks."""
        with self.samplers_lock:
            self.samplers_waiting += 1
        try:
            self.changed.acquire()
        finally:
            with self.samplers_lock:
                self.samplers_waiting -= 1
        try:
            yield
        finally:
            self.changed.release()

    def UpdatePriorities(self, request, context):
        self._check(request, context)
        try:
            ids = decode_array(request.position_ids, "position_ids", "int64", (None,))
            values = decode_array(request.priorities, "priorities", "float32", (len(ids),), finite=True)
        except WireError as exc:
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, str(exc))
        if (values < 0).any():
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, "priorities: must be 0 or more")
        with self.lock:
            keep = self.buffer.stored(ids)
            if self.epoch is not None:  # positions of an older index (a batch from before a reload)
                older = int((ids < self.epoch * EPOCH_ROWS).sum())
                if older:
                    self.metrics.stale_priorities.inc(older)
            ids, values = ids[keep], values[keep]
            self.buffer.update_priorities(ids, values)
            game_ids, offsets = self.buffer.locate(ids) if len(ids) else (ids, ids)
        try:
            written = self.store.update_priorities(game_ids, offsets, values)
        except StoreUnavailable as exc:
            self._unavailable(context, exc)
        self._written()
        return pb.UpdatePrioritiesResponse(updated=written)

    # reanalysis --------------------------------------------------------------------------------
    def GetGameForReanalysis(self, request, context):
        self._check(request, context)
        if (problem := self._step_problem("training_step", request.training_step)):
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, problem)
        with self.lock:
            self._learn_step(request.training_step)  # the reanalyser's weights: the learner's step
            reason = self.schedule.reanalysis_block_reason()
            if reason is not None:
                return pb.ReanalysisGame(found=False, reason=reason,
                                         enabled=self.schedule.reanalysis.enabled)
            now = time.monotonic()
            # a lapsed claim stays its holder's until the game is handed to another
            self.claims = {g: c for g, c in self.claims.items() if g in self.buffer.games}
            held = {g for g, c in self.claims.items() if c.ends > now}
            self.unreanalysable &= self.buffer.games.keys()
            # the index never evicts by itself (the store does, at replay_buffer_size games or
            # replay_max_positions positions): the window is the config's
            window = window_games(self.config.replay_buffer_size, self.config.replay_max_positions,
                                  self.buffer.num_games, self.buffer.num_positions)
            picked = self.buffer.pick_for_reanalysis(request.training_step,
                                                     exclude=held | self.unreanalysable,
                                                     window=window)
            if picked is None:
                return pb.ReanalysisGame(found=False, enabled=True, reason=(
                    f"no stored game has targets older than training step {request.training_step}"))
            game_id, observations = picked
            self.claims[game_id] = Claim(now + CLAIM_S, context.peer())
            # counted when handed out, so that several reanalysers share one budget
            self.schedule.reanalysed(len(observations) - 1)
            self.metrics.positions_reanalysed.inc(len(observations) - 1)
            self.metrics.reanalysis_share.set(self.schedule.reanalysis.share())
            step = self.buffer.games[game_id].training_step
            kept = (self.buffer.stored_policies(game_id)
                    if self.config.reanalyze_targets == "network-value" else None)
        return pb.ReanalysisGame(found=True, game_id=game_id, observations=encode_array(observations),
                                 training_step=step, enabled=True,
                                 policies=None if kept is None else encode_array(kept))

    def UpdateTargets(self, request, context):
        self._check(request, context)
        if (problem := self._step_problem("training_step", request.training_step)):
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, f"game {request.game_id}: {problem}")
        peer = context.peer()
        with self.lock:
            entry = self.buffer.games.get(request.game_id)
            if entry is None:
                return pb.UpdateTargetsResponse(updated=False)
            claim = self.claims.get(request.game_id)
            held = claim is not None and claim.peer == peer
            t, stored_step = entry.length, entry.training_step
            bootstrap = 0.0 if entry.terminated else request.bootstrap_value
        try:
            policies = decode_array(request.policies, "policies", "float32", (t, self.action_count), True)
            values = decode_array(request.root_values, "root_values", "float32", (t,), True)
            check_targets(policies, values, request.bootstrap_value)
        except (WireError, GameRejected) as exc:
            if held:  # only the claimer's results say the game cannot be reanalysed
                self._refuse_reanalysis(request.game_id, exc)
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, f"game {request.game_id}: {exc}")
        with self.lock:
            if not held or self.claims.get(request.game_id) is not claim:  # handed to another since
                if stored_step > request.training_step:  # refused either way: say why
                    self.metrics.stale_targets.inc()
                    return pb.UpdateTargetsResponse(updated=False, stale=True)
                self.metrics.unclaimed_targets.inc()
                context.abort(grpc.StatusCode.ABORTED,
                              f"game {request.game_id} is not claimed by this caller: targets are "
                              "taken only for a game GetGameForReanalysis handed to it (and not "
                              f"handed to another since; a claim lasts {CLAIM_S:.0f} s)")
            self.claims.pop(request.game_id, None)
            try:
                outcome = self.store.update_targets(request.game_id, policies, values, bootstrap,
                                                    request.training_step)
            except StoreUnavailable as exc:
                self._unavailable(context, exc)
            self._written()
            kept = outcome == TARGETS_UPDATED and self.buffer.update_targets(
                request.game_id, policies, values, bootstrap, request.training_step)
            if kept:
                self.metrics.reanalysed.inc()
            elif outcome == TARGETS_STALE:
                self.metrics.stale_targets.inc()
        return pb.UpdateTargetsResponse(updated=kept, stale=outcome == TARGETS_STALE)

    def _refuse_reanalysis(self, game_id: int, exc: Exception) -> None:
        """Targets that cannot be stored: the game is not handed out again, so that a game the
        reanalyser cannot search (or a broken reanalyser) does not loop on it forever."""
        with self.lock:
            self.claims.pop(game_id, None)
            if game_id in self.unreanalysable:
                return
            self.unreanalysable.add(game_id)
        self.metrics.refused_targets.inc()
        log.error("reanalysis of game %d refused, not handed out again: %s", game_id, exc)

    def GetStats(self, request, context):
        with self.lock:
            return pb.ReplayStats(
                games=self.buffer.num_games, positions=self.buffer.num_positions,
                games_added_total=self.games_added_total,
                positions_added_total=self.schedule.limiter.inserted,
                batches_sampled_total=round(self.schedule.limiter.sampled),
                samples_per_insert=self.schedule.limiter.samples_per_insert(),
                priority_total=self.buffer.priority_total())
