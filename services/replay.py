"""The replay service: the only one that talks to Redis.

Redis holds every game and its priorities; this process keeps the sampling index (muzero_core's
ReplayBuffer) in memory, rebuilt from Redis when it starts, builds batches for the learner and
hands games to reanalysis. A game is acknowledged to an actor only once Redis has it.
The rate limiter holds back whichever side runs ahead; the reanalysis budget keeps reanalysis at
the config's share of the search (counted in positions, so it holds for any number of reanalysers
on any hardware), and none at all with reanalyze=false."""

from __future__ import annotations

import logging
import threading
import time
import zlib

import grpc
import numpy as np

from muzero_core.game import GameRecord
from muzero_core.rate_limiter import RateLimiter
from muzero_core.reanalysis_budget import ReanalysisBudget
from muzero_core.replay_buffer import ReplayBuffer, window_games
from muzero_core.targets import n_step_targets
from services.game_validation import (
    GameLimits,
    GameRejected,
    check_game,
    check_game_message,
    check_targets,
    checked_priorities,
)
from services.group_commit import GroupCommit
from services.health_board import HealthBoard
from services.metrics import ReplayMetrics
from services.replay_store import (
    TARGETS_STALE,
    TARGETS_UPDATED,
    AddResult,
    RedisReplayStore,
    StoreFull,
    StoreUnavailable,
)
from services.wait_slots import UNLIMITED, WaitSlots
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import WireError, decode_array, decode_game, encode_array, encode_batch
from services.wire.fingerprint import differences

log = logging.getLogger("muzero.replay")

MAX_BATCH = 4096
MAX_WAIT_S = 30.0
CLAIM_S = 60.0  # a game handed to a reanalyser is not handed to another for this long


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
        self.limiter = RateLimiter(config.min_replay_positions, config.train_steps_per_env_step,
                                   config.rate_limit_slack)
        self.lock = threading.Lock()  # the index
        # games are written to Redis outside the lock, concurrent AddGames in one pipeline
        self.commit: GroupCommit = GroupCommit(self.store.add_games, self._index_written, max_items=256)
        self.changed = threading.Condition(self.lock)
        # each shard (its own key prefix) samples from its own stream
        self.rng = np.random.default_rng([config.seed + 4242, zlib.crc32(store.prefix.encode())])
        self.games_added_total = 0
        self.reanalysis = ReanalysisBudget.from_config(config)  # counted from this process's start
        self.claims: dict[int, float] = {}  # game id -> monotonic time its claim ends
        self.skipped_stored: set[int] = set()  # stored games the index refused (logged once each)
        self.unreanalysable: set[int] = set()  # games whose reanalysis came back unusable
        # compiled (or loaded from numba's cache) now, not inside the first actor's AddGames
        n_step_targets(np.zeros(1, np.float32), np.zeros(1, np.float32), 0.0, config.td_steps,
                       config.discount)

    def _empty_index(self) -> ReplayBuffer:
        c = self.config  # the store decides eviction; the index follows it
        return ReplayBuffer(self.obs_dim, self.action_count, max_games=1 << 62,
                            unroll_steps=c.unroll_steps, td_steps=c.td_steps, discount=c.discount,
                            alpha=c.priority_alpha, beta=c.priority_beta,
                            fresh_bootstrap=c.target_network_interval > 0)

    def rebuild(self) -> None:
        """Load the index from Redis: at start, and after a write whose outcome is unknown."""
        started = time.perf_counter()
        with self.lock:
            self._rebuild_locked()
        log.info("index rebuilt from Redis: %d games, %d positions in %.2f s", self.buffer.num_games,
                 self.buffer.num_positions, time.perf_counter() - started)

    def _rebuild_locked(self) -> None:
        # counts P:positions where a Redis written by older code lacks it, before the next write
        stored = self.store.stored_positions()
        index = self._empty_index()
        for game_id, game in self.store.load(on_undecodable=self._skip_stored):
            try:
                check_game(game, self.limits)
                index.add_game(game, game_id=game_id)  # validates before it changes anything
            except ValueError as exc:
                self._skip_stored(game_id, exc)
        self.buffer = index
        self.needs_rebuild = False
        self._refresh_gauges()
        if stored != index.num_positions:  # games left out of the index still count against the cap
            log.warning("Redis holds %d positions, the index %d", stored, index.num_positions)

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
        self.metrics.samples_per_insert.set(self.limiter.samples_per_insert())

    def _check(self, request, context) -> None:
        diff = differences(self.fingerprint, request.fingerprint)
        if diff:
            context.abort(grpc.StatusCode.FAILED_PRECONDITION,
                          "config fingerprint differs from replay's: " + "; ".join(diff))

    def _unavailable(self, context, exc: Exception) -> None:
        if isinstance(exc, StoreFull):  # Redis answers but takes no writes: as bad as away
            self.metrics.redis_full.set(1)
            if self.board is not None:
                self.board.report("redis_full", str(exc))
            context.abort(grpc.StatusCode.UNAVAILABLE, f"replay cannot write to Redis: {exc}")
        self.metrics.redis_up.set(0)
        context.abort(grpc.StatusCode.UNAVAILABLE, f"replay cannot reach Redis: {exc}")

    def _written(self) -> None:
        """A write landed: Redis is up and has room."""
        self.metrics.redis_up.set(1)
        self.metrics.redis_full.set(0)
        if self.board is not None:
            self.board.clear("redis_full")

    # actors ------------------------------------------------------------------------------------
    def AddGames(self, request, context):
        self._check(request, context)
        games = []
        for i, message in enumerate(request.games):
            try:  # every check before anything is written
                check_game_message(message, self.limits)
                game = decode_game(message, self.obs_dim, self.action_count)
                check_game(game, self.limits)
                # stored with the game, so that a rebuilt index samples as this one does
                game.priorities = checked_priorities(game, self.config.td_steps, self.config.discount)
            except (WireError, GameRejected) as exc:
                self.metrics.rejected.inc()
                context.abort(grpc.StatusCode.INVALID_ARGUMENT, f"games[{i}]: {exc}")
            games.append((message.game_key, game, message.actor_id, int(message.weights_version)))
        if len({key for key, *_ in games}) != len(games):
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, "two games in one request share a game_key")
        deadline = time.monotonic() + self.insert_wait_s
        self._ensure_index(context)
        with self.slots.slot() as may_wait, self.changed:
            while (reason := self.limiter.insert_block_reason(self.buffer.num_positions)) is not None:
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

    def _index_written(self, games: list[tuple[str, GameRecord, str, int]], results: list[AddResult]) -> None:
        """The group commit's second half: the games Redis took, into the index, in Redis' order."""
        self._written()
        with self.changed:
            stored = duplicates = 0
            for (_, game, _, _), result in zip(games, results, strict=True):
                self.buffer.evict(result.evicted)
                self.metrics.evicted.inc(len(result.evicted))
                if not result.stored:
                    duplicates += 1
                    continue
                try:
                    self.buffer.add_game(game, game_id=result.game_id)
                except ValueError as exc:  # checked above, so a bug: Redis decides at the next use
                    log.exception("game %d stored but not indexed: %s", result.game_id, exc)
                    self.needs_rebuild = True
                self.limiter.inserted += game.length
                self.reanalysis.played += game.length
                self.metrics.positions_added.inc(game.length)
                stored += 1
            self.metrics.games_added.inc(stored)
            self.games_added_total += stored
            self.metrics.duplicates.inc(duplicates)
            self._refresh_gauges()
            self.changed.notify_all()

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
        with self.slots.slot() as may_wait, self.changed:
            while (reason := self.limiter.sample_block_reason(self.buffer.num_positions)) is not None:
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
            self.limiter.sampled += size / self.config.batch_size
            self.metrics.batch_build.observe(time.perf_counter() - started)
            self.metrics.batches.inc()
            self._refresh_gauges()
            self.changed.notify_all()
        return pb.SampleBatchResponse(ready=True, batch=encode_batch(batch), priority_total=total,
                                      positions=positions, sampled_priorities=encode_array(sampled))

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
        with self.lock:
            reason = self.reanalysis.block_reason()
            if reason is not None:
                return pb.ReanalysisGame(found=False, reason=reason, enabled=self.reanalysis.enabled)
            now = time.monotonic()
            self.claims = {g: end for g, end in self.claims.items() if end > now and g in self.buffer.games}
            self.unreanalysable &= self.buffer.games.keys()
            # the index never evicts by itself (the store does, at replay_buffer_size games or
            # replay_max_positions positions): the window is the config's
            window = window_games(self.config.replay_buffer_size, self.config.replay_max_positions,
                                  self.buffer.num_games, self.buffer.num_positions)
            picked = self.buffer.pick_for_reanalysis(request.training_step,
                                                     exclude=self.claims.keys() | self.unreanalysable,
                                                     window=window)
            if picked is None:
                return pb.ReanalysisGame(found=False, enabled=True, reason=(
                    f"no stored game has targets older than training step {request.training_step}"))
            game_id, observations = picked
            self.claims[game_id] = now + CLAIM_S
            # counted when handed out, so that several reanalysers share one budget
            self.reanalysis.reanalysed += len(observations) - 1
            self.metrics.positions_reanalysed.inc(len(observations) - 1)
            self.metrics.reanalysis_share.set(self.reanalysis.share())
            step = self.buffer.games[game_id].training_step
            kept = (self.buffer.stored_policies(game_id)
                    if self.config.reanalyze_targets == "network-value" else None)
        return pb.ReanalysisGame(found=True, game_id=game_id, observations=encode_array(observations),
                                 training_step=step, enabled=True,
                                 policies=None if kept is None else encode_array(kept))

    def UpdateTargets(self, request, context):
        self._check(request, context)
        with self.lock:
            entry = self.buffer.games.get(request.game_id)
            if entry is None:
                return pb.UpdateTargetsResponse(updated=False)
            t = entry.length
            bootstrap = 0.0 if entry.terminated else request.bootstrap_value
        try:
            policies = decode_array(request.policies, "policies", "float32", (t, self.action_count), True)
            values = decode_array(request.root_values, "root_values", "float32", (t,), True)
            check_targets(policies, values, request.bootstrap_value)
        except (WireError, GameRejected) as exc:
            self._refuse_reanalysis(request.game_id, exc)
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, f"game {request.game_id}: {exc}")
        with self.lock:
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
                positions_added_total=self.limiter.inserted,
                batches_sampled_total=round(self.limiter.sampled),
                samples_per_insert=self.limiter.samples_per_insert(),
                priority_total=self.buffer.priority_total())
