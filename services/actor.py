"""The actor service: stateless self-play. N environments with one batched search per step, the
newest weights pulled in the background (old ones kept while the learner is away), finished
games pushed to replay with retries. Each game carries a unique key, so a retried push that had
in fact landed is not stored twice. On SIGTERM, games in progress are dropped (never sent half)
and finished ones are pushed before exiting.

Given one replay address and MUZERO_REDIS_URL, the replay shards are the registry's slots: the
actor pushes to the one its ticket (its number among the actors) gives among the live ones and
keeps a game not yet acknowledged on its slot, following the slot to its new address after a
restart (shard_registry.ShardPicker); calls fail fast then (no wait_for_ready), so that a retry
goes to where the slot is now."""

from __future__ import annotations

import logging
import queue
import threading
import time
import uuid
import zlib

import grpc
import redis

from muzero_core.game import GameRecord
from muzero_core.self_play import SelfPlay
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Backoff, connect, refused_for_good
from services.runtime.health_board import essential_thread
from services.runtime.metrics import ActorMetrics
from services.shards.shard_assignment import replay_addresses, shard_for
from services.shards.shard_registry import (
    ShardMembership,
    ShardPicker,
    ShardRegistry,
    actor_ticket,
    client_registry,
)
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_game

log = logging.getLogger("muzero.actor")

MAX_PENDING_GAMES = 64
MAX_GAMES_PER_PUSH = 16
PUSH_BYTES_SHARE = 0.5  # of max_message_bytes, for one AddGames request
DRAIN_TIMEOUT_S = 10.0
SUMMARY_PREFIX = "actor summary: "


class ActorService:
    def __init__(self, ctx: ServiceContext) -> None:
        self.settings = ctx.settings
        self.config = ctx.config
        self.fingerprint = ctx.fingerprint
        self.ctx = ctx
        self.metrics = ActorMetrics(ctx.runtime.registry)
        self.stop = ctx.stop
        self.weights = ctx.follow_weights()
        self.picker: ShardPicker | None = None
        if client_registry(replay_addresses(ctx.settings.replay_address)):
            settings = ctx.settings
            registry = ShardRegistry(settings.redis_url, settings.redis_prefix)
            self.registry = registry
            membership = ShardMembership(registry).start()
            self.picker = ShardPicker(
                membership, settings.actor_id, actor_ticket(registry, settings.actor_id),
                lambda address: pb_grpc.ReplayStub(
                    connect(address, settings.security, settings.max_message_bytes)),
                gone_after_s=self.config.shard_gone_after_s)
        else:
            self.replay = ctx.replay_stub()
        self.pending: queue.Queue[pb.Game | None] = queue.Queue(maxsize=MAX_PENDING_GAMES)
        self.push_done = threading.Event()
        self.board = ctx.runtime.board
        self.pushed = 0  # acknowledged by replay
        self.unacknowledged = 0  # finished, given up on at shutdown
        self._held: pb.Game | None = None  # taken, over one request's bytes: the next one's first
        self._end_taken = False  # the end marker (None) left the queue

    def _landed(self, slot: int, game_key: str) -> bool:
        """Whether a game whose shard went away unanswered had landed there (in Redis): if so it
        is not sent to another shard, where it would be stored a second time."""
        try:
            landed = self.registry.holds_game(slot, game_key)
        except redis.RedisError as exc:
            log.warning("cannot ask Redis whether game %s landed in shard %d (%s): sending it to "
                        "the next shard (it may be stored in both)", game_key, slot, exc)
            return False
        if landed:
            log.info("game %s had landed in shard %d before it went away: not sent again", game_key, slot)
        return landed

    def _take(self) -> list[pb.Game]:
        """The next games to send in one request: blocks for the first, then takes whatever else
        is waiting, up to MAX_GAMES_PER_PUSH and PUSH_BYTES_SHARE of the message limit (one
        call's cost for many games: a replay pays mostly per call). [] once the end marker is
        taken."""
        first, self._held = self._held, None
        if first is None and not self._end_taken:
            first = self.pending.get()
        if first is None:
            self._end_taken = True
            return []
        games, size = [first], first.ByteSize()
        limit = self.settings.max_message_bytes * PUSH_BYTES_SHARE
        while len(games) < MAX_GAMES_PER_PUSH and not self._end_taken:
            try:
                game = self.pending.get_nowait()
            except queue.Empty:
                break
            if game is None:
                self._end_taken = True
            elif size + game.ByteSize() > limit:
                self._held = game  # first of the next request
                break
            else:
                games.append(game)
                size += game.ByteSize()
        return games

    def _waiting(self) -> int:
        """Finished games not yet taken from the queue (the end marker is not a game)."""
        with self.pending.mutex:
            queued = sum(1 for g in self.pending.queue if g is not None)
        return queued + (self._held is not None)

    def _acknowledged(self, count: int) -> None:
        self.metrics.pushed.inc(count)
        self.pushed += count

    def _push(self) -> None:
        """Sends finished games, those waiting together in one request, retrying until replay
        acknowledges. A request refused as malformed is sent again game by game, so that only
        the malformed game is dropped."""
        while games := self._take():
            requests = [games]
            while requests:
                games = requests.pop(0)
                outcome = self._send(games, left_after=sum(len(r) for r in requests))
                if outcome == "malformed" and len(games) > 1:
                    requests[:0] = [[game] for game in games]
                elif outcome == "gave up":
                    self.push_done.set()
                    return
            self.metrics.pending_games.set(self.pending.qsize())
        self.push_done.set()

    def _send(self, games: list[pb.Game], left_after: int) -> str:
        """One request of `games` until acknowledged: 'acknowledged', 'malformed' (replay refused
        it) or 'gave up' (shutdown's drain ran out, or replay refuses this actor for good);
        `left_after`: games of this push still to send after these, for the shutdown count."""
        backoff = Backoff(0.1, 5.0)
        sent, waited = False, False  # sent: a retry stays with the games' shard
        keys = games[0].game_key if len(games) == 1 else f"{len(games)} games from {games[0].game_key}"
        while True:
            try:
                if self.picker is not None:
                    stub = self.picker.pick(in_flight=sent)
                    if stub is None:  # no shard is live: nowhere to send them yet
                        if self.stop.is_set() and time.monotonic() > self._drain_deadline:
                            self.unacknowledged = len(games) + left_after + self._waiting()
                            log.warning("giving up on %d unacknowledged games at shutdown: no "
                                        "replay shard is live", self.unacknowledged)
                            return "gave up"
                        if not waited:
                            log.warning("no replay shard is live yet: %s waits", keys)
                            waited = True
                        time.sleep(0.5)
                        continue
                    if self.picker.left is not None:
                        left = self.picker.left
                        landed = [g for g in games if self._landed(left, g.game_key)]
                        if landed:  # stored there before its replica went away
                            self._acknowledged(len(landed))
                            games = [g for g in games if g not in landed]
                            if not games:
                                return "acknowledged"
                    self.replay, sent = stub, True
                # while draining at shutdown, no call outlives the drain (a replay that is
                # gone would otherwise hold it for the whole wait_for_ready timeout)
                wait = 30.0
                if self.stop.is_set():
                    wait = min(DRAIN_TIMEOUT_S, self._drain_deadline - time.monotonic())
                request = pb.AddGamesRequest(fingerprint=self.fingerprint, games=games)
                self.replay.AddGames(request, timeout=max(0.5, wait), wait_for_ready=self.picker is None)
                self._acknowledged(len(games))
                return "acknowledged"
            except grpc.RpcError as exc:
                code = exc.code()
                self.ctx.count_client_error("/muzero.v1.Replay/AddGames", exc)
                if code == grpc.StatusCode.INVALID_ARGUMENT:
                    if len(games) == 1:
                        log.error("replay refused game %s as malformed: %s", keys, exc.details())
                    return "malformed"
                if refused_for_good(exc):
                    self.unacknowledged = len(games) + left_after + self._waiting()
                    self.board.fail(f"replay refuses this actor ({code.name}): {exc.details()}")
                    return "gave up"
                if code != grpc.StatusCode.RESOURCE_EXHAUSTED:  # that one is the rate limiter
                    log.warning("replay unavailable (%s): retrying %s", code.name, keys)
                if self.stop.is_set() and time.monotonic() > self._drain_deadline:
                    self.unacknowledged = len(games) + left_after + self._waiting()
                    log.warning("giving up on %d unacknowledged games at shutdown", self.unacknowledged)
                    return "gave up"
                backoff.wait()

    def run(self) -> None:
        c = self.config
        self._drain_deadline = float("inf")
        self.weights.start()
        pusher = essential_thread(self.board, "push", self._push)
        pusher.start()
        if self.picker is not None:
            where = "replay shards from the registry"
        else:
            shards = replay_addresses(self.settings.replay_address)
            shard = shard_for(self.settings.actor_id, len(shards))
            where = f"replay {shards[shard]} (shard {shard} of {len(shards)})"
        log.info("actor %s: %d environments of %s, games to %s; waiting for the learner's first "
                 "weights", self.settings.actor_id, self.settings.num_envs, c.env_id, where)
        snapshot = self.weights.wait_first()
        # a stable seed per actor name (str hashes change from process to process)
        seed = (c.seed * 1_000_003 + zlib.crc32(self.settings.actor_id.encode())) % (2 ** 31)
        play = SelfPlay(c, self.settings.num_envs, seed=seed)
        window_start, window_steps = time.perf_counter(), 0
        while snapshot is not None and not self.stop.is_set():
            snapshot = self.weights.snapshot
            self.metrics.version.set(snapshot.version)
            self.metrics.version_lag.set(max(0, self.weights.newest_version - snapshot.version))
            games = play.step(snapshot.weights, snapshot.training_step)
            self.metrics.env_steps.inc(self.settings.num_envs)
            window_steps += self.settings.num_envs
            for game in games:
                self._enqueue(game, snapshot.version)
            now = time.perf_counter()
            if now - window_start >= 2.0:
                rate = window_steps / (now - window_start)
                self.metrics.env_steps_per_s.set(rate)
                self.metrics.simulations_per_s.set(rate * c.num_simulations)
                window_start, window_steps = now, 0
        in_progress = sum(1 for g in play.games if g.actions)
        self.metrics.dropped.inc(in_progress)
        log.info("stopping: %d games in progress dropped, %d finished games still to push", in_progress,
                 self.pending.qsize())
        self._drain_deadline = time.monotonic() + DRAIN_TIMEOUT_S
        if pusher.is_alive():  # a dead pusher drains nothing: no point waiting for it
            self.pending.put(None)
            self.push_done.wait(DRAIN_TIMEOUT_S + 5)
        play.close()
        # one line in a fixed form: `muzero up` repeats it in its final summary
        log.info("%s%s pushed=%d unacknowledged=%d dropped_unfinished=%d", SUMMARY_PREFIX,
                 self.settings.actor_id, self.pushed, self.unacknowledged, in_progress)

    def _enqueue(self, game: GameRecord, version: int) -> None:
        message = encode_game(game, game_key=uuid.uuid4().hex, actor_id=self.settings.actor_id,
                              weights_version=version)
        self.metrics.episodes.inc()
        self.metrics.episode_reward.set(float(game.rewards.sum()))
        while not self.stop.is_set():
            try:
                self.pending.put(message, timeout=1.0)  # blocks play while replay is away
                break
            except queue.Full:
                continue
        self.metrics.pending_games.set(self.pending.qsize())
