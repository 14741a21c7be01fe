"""The reanalyze service: takes the stored game whose targets are stalest, recomputes its MCTS
policy and value targets with the newest weights and writes them back through replay."""

from __future__ import annotations

import logging
import time

import grpc
import numpy as np

from muzero_core.search import params_from_config
from muzero_core.self_play import reanalyse
from services.context import ServiceContext
from services.metrics import ReanalyzeMetrics
from services.runtime import Backoff
from services.wire import muzero_pb2 as pb
from services.wire.codec import WireError, decode_array, encode_array

log = logging.getLogger("muzero.reanalyze")


class ReanalyzeService:
    def __init__(self, ctx: ServiceContext) -> None:
        self.ctx = ctx
        self.settings = ctx.settings
        self.fingerprint = ctx.fingerprint
        self.shape = ctx.shape
        self.metrics = ReanalyzeMetrics(ctx.runtime.registry)
        self.stop = ctx.stop
        self.weights = ctx.follow_weights()
        self.replay = ctx.replay_stub()

    def _call(self, method: str, request):
        try:
            return getattr(self.replay, method)(request, timeout=30, wait_for_ready=True)
        except grpc.RpcError as exc:
            self.ctx.count_client_error(f"/muzero.v1.Replay/{method}", exc)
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
        while not self.stop.is_set():
            snapshot = self.weights.snapshot
            self.metrics.version.set(snapshot.version)
            picked = self._call("GetGameForReanalysis", pb.ReanalysisRequest(fingerprint=self.fingerprint))
            if picked is None or not picked.found:
                backoff.wait(self.stop)
                continue
            try:
                obs = decode_array(picked.observations, "observations", "float32",
                                   (None, self.shape.observation_dim), finite=True)
            except WireError as exc:
                log.error("malformed game from replay: %s", exc)
                continue
            started = time.perf_counter()
            policies, values, boot = reanalyse(snapshot.weights, obs, params, rng)
            elapsed = time.perf_counter() - started
            done = self._call("UpdateTargets", pb.UpdateTargetsRequest(
                fingerprint=self.fingerprint, game_id=picked.game_id, policies=encode_array(policies),
                root_values=encode_array(values), bootstrap_value=boot,
                training_step=snapshot.training_step))
            if done is None:
                backoff.wait(self.stop)
                continue
            backoff.reset()
            self.metrics.games.inc()
            self.metrics.positions.inc(len(values))
            self.metrics.simulations_per_s.set(len(values) * params.num_simulations / max(elapsed, 1e-9))
            if picked.training_step >= snapshot.training_step:
                self.stop.wait(0.5)  # every game is as fresh as the weights: nothing to gain yet
