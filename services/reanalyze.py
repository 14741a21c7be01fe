"""The reanalyze service: asks replay for the stored game most worth refreshing, recomputes its
MCTS policy and value targets with the newest weights (with reanalyze_targets: network-value
only the values, from the network, keeping the stored policies replay sends) and writes them
back through replay.

Replay decides how much: it hands out games only while reanalysis stays within the config's
share of the search (`reanalyze_fraction`), and none with reanalyze=false; this loop waits when
it is told no."""

from __future__ import annotations

import logging
import time

import grpc
import numpy as np

from muzero_core.search import params_from_config
from muzero_core.self_play import reanalyse
from services.context import ServiceContext
from services.metrics import ReanalyzeMetrics
from services.runtime import Backoff, refused_for_good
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
        self.replays = ctx.replay_stubs()  # shards take turns; a game's targets go back to its own

    def _call(self, shard: int, method: str, request):
        try:
            return getattr(self.replays[shard], method)(request, timeout=30, wait_for_ready=True)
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
        backoff = Backoff(0.2, 5.0)
        told_off = False
        shard = -1
        while not self.stop.is_set():
            shard = (shard + 1) % len(self.replays)
            snapshot = self.weights.snapshot
            self.metrics.version.set(snapshot.version)
            picked = self._call(shard, "GetGameForReanalysis", pb.ReanalysisRequest(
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
            done = self._call(shard, "UpdateTargets", pb.UpdateTargetsRequest(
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
