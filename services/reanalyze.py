"""The reanalyze service: asks replay for the stored game most worth refreshing, recomputes its
MCTS policy and value targets with the newest weights (with reanalyze_targets: network-value
only the values, from the network, keeping the stored policies replay sends) and writes them
back through replay. With several replay shards it asks them in turn (a game's targets go back
to the shard it came from): the listed ones, or in a deployed stack (one replay address and
MUZERO_REDIS_URL, as compose, Swarm and k8s give) the live slots of the shard registry in Redis,
followed as replicas join, leave or move (`shard_registry.py`).

Replay decides how much: it hands out games only while reanalysis stays within the config's
share of the search (`reanalyze_fraction`), and none with reanalyze=false; this loop waits when
it is told no."""

from __future__ import annotations

import logging
import time

import grpc
import numpy as np

from muzero_core.search import SearchParams, params_from_config
from muzero_core.self_play import reanalyse
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Backoff, refused_for_good
from services.runtime.metrics import ReanalyzeMetrics
from services.shards.shard_assignment import replay_addresses
from services.shards.shard_registry import membership_from_environment
from services.wire import muzero_pb2 as pb
from services.wire.codec import WireError, decode_array, encode_array

log = logging.getLogger("muzero.reanalyze")

IDLE_WAIT_S = 0.2  # replay's budget frees up as actors insert games: ask again soon


def kept_policies(picked: pb.ReanalysisGame, reanalyze_targets: str, moves: int,
                  action_count: int) -> np.ndarray | None:
    """The game's stored policies where the config refreshes only the values (None: a search).
    Replay sends them exactly when its config says network-value, so their presence tells
    whether the two configs agree."""
    sent = picked.HasField("policies")
    if sent != (reanalyze_targets == "network-value"):
        theirs = "network-value" if sent else "search"
        raise WireError(f"replay's config has reanalyze_targets: {theirs}, this one's "
                        f"{reanalyze_targets}: start both with the same config")
    if not sent:
        return None
    return decode_array(picked.policies, "policies", "float32", (moves, action_count), finite=True)


class ReanalyzeService:
    def __init__(self, ctx: ServiceContext) -> None:
        self.ctx = ctx
        self.settings = ctx.settings
        self.fingerprint = ctx.fingerprint
        self.shape = ctx.shape
        self.metrics = ReanalyzeMetrics(ctx.runtime.registry)
        self.stop = ctx.stop
        self.weights = ctx.follow_weights()
        found = membership_from_environment(replay_addresses(self.settings.replay_address))
        self.membership, self._stub_for = found if found is not None else (None, None)
        self._registry_stubs: dict[str, object] = {}  # by address: one channel per replica
        self.replays = [] if found is not None else ctx.replay_stubs()

    def shards(self) -> list:
        """The replay stubs to take turns over now: the listed shards, or the registry's live
        slots in slot order (a replica that moved gets a new stub)."""
        if self.membership is None:
            return self.replays
        live = self.membership.view.live
        # one stub per live address: a replica that moved leaves its old one behind
        self._registry_stubs = {address: self._registry_stubs.get(address) or self._stub_for(address)
                                for address in live.values()}
        return [self._registry_stubs[live[slot]] for slot in sorted(live)]

    def _call(self, replay, method: str, request):
        try:
            return getattr(replay, method)(request, timeout=30, wait_for_ready=True)
        except grpc.RpcError as exc:
            self.ctx.count_client_error(f"/muzero.v1.Replay/{method}", exc)
            if refused_for_good(exc):
                self.ctx.runtime.board.fail(f"replay refuses reanalysis ({exc.code().name}): {exc.details()}")
                return None
            log.warning("replay %s failed (%s): %s", method, exc.code().name, exc.details())
            return None

    def run(self) -> None:
        params = params_from_config(self.settings.config)
        rng = np.random.default_rng(self.settings.config.seed + 99)
        self.weights.start()
        log.info("reanalyze: waiting for the learner's first weights")
        if self.weights.wait_first() is None:
            return
        try:
            self._loop(params, rng)
        finally:
            if self.membership is not None:
                self.membership.close()

    def _loop(self, params: SearchParams, rng: np.random.Generator) -> None:
        backoff = Backoff(0.2, 5.0)
        told_off = False
        turn = -1
        while not self.stop.is_set():
            shards = self.shards()
            if not shards:  # no replica holds a live slot yet (or all are away)
                self.stop.wait(IDLE_WAIT_S)
                continue
            turn = (turn + 1) % len(shards)
            replay = shards[turn]
            snapshot = self.weights.snapshot
            self.metrics.version.set(snapshot.version)
            picked = self._call(replay, "GetGameForReanalysis", pb.ReanalysisRequest(
                fingerprint=self.fingerprint, training_step=snapshot.training_step))
            if picked is None:
                backoff.wait(self.stop)
                continue
            if not picked.found:
                if not picked.enabled and not told_off:
                    log.info("replay says: %s; idle", picked.reason)
                    told_off = True
                self.metrics.idle.inc()
                self.stop.wait(IDLE_WAIT_S if picked.enabled else 10.0)
                continue
            try:
                obs = decode_array(picked.observations, "observations", "float32",
                                   (None, self.shape.observation_dim), finite=True)
                kept = kept_policies(picked, self.settings.config.reanalyze_targets, len(obs) - 1,
                                     self.shape.action_count)
            except WireError as exc:
                log.error("malformed game from replay: %s", exc)
                backoff.wait(self.stop)
                continue
            started = time.perf_counter()
            policies, values, boot = reanalyse(snapshot.weights, obs, params, rng, kept)
            elapsed = time.perf_counter() - started
            done = self._call(replay, "UpdateTargets", pb.UpdateTargetsRequest(
                fingerprint=self.fingerprint, game_id=picked.game_id, policies=encode_array(policies),
                root_values=encode_array(values), bootstrap_value=boot,
                training_step=snapshot.training_step))
            if done is None:
                backoff.wait(self.stop)
                continue
            backoff.reset()
            if done.stale:
                self.metrics.stale.inc()
            self.metrics.games.inc()
            self.metrics.positions.inc(len(values))
            if kept is None:  # a refresh without search has no simulations to count
                self.metrics.simulations_per_s.set(len(values) * params.num_simulations / max(elapsed, 1e-9))
