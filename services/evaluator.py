"""The evaluator service: greedy episodes with each new weights version (at most one evaluation
per eval_interval training steps), the reward exported to Prometheus and appended to
`eval.csv` (`training_step,reward`, the paper's layout); the curve is also served over gRPC."""

from __future__ import annotations

import csv
import logging
import threading
import time

import numpy as np

from muzero_core import csv_rows
from muzero_core.self_play import evaluate
from services.context import ServiceContext
from services.metrics import EvaluatorMetrics
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc

log = logging.getLogger("muzero.evaluator")


class EvaluationServicer(pb_grpc.EvaluationServicer):
    def __init__(self) -> None:
        self.points: list[pb.EvaluationPoint] = []
        self.lock = threading.Lock()

    def add(self, point: pb.EvaluationPoint) -> None:
        with self.lock:
            self.points.append(point)

    def GetRewardCurve(self, request, context):
        with self.lock:
            return pb.RewardCurve(points=list(self.points))


class EvaluatorService:
    def __init__(self, ctx: ServiceContext) -> None:
        self.settings = ctx.settings
        self.config = ctx.config
        self.metrics = EvaluatorMetrics(ctx.runtime.registry)
        self.stop = ctx.stop
        self.weights = ctx.follow_weights()
        self.curve = EvaluationServicer()
        pb_grpc.add_EvaluationServicer_to_server(self.curve, ctx.runtime.server)
        self.csv_path = ctx.settings.out_dir / "eval.csv"

    def _last_evaluated_step(self) -> int | None:
        if not self.csv_path.exists():
            csv_rows.write_rows(self.csv_path, ["training_step", "reward"])
            return None
        with open(self.csv_path) as f:
            steps = [int(float(r["training_step"])) for r in csv.DictReader(f)]
        return steps[-1] if steps else None

    def run(self) -> None:
        c = self.config
        self.settings.out_dir.mkdir(parents=True, exist_ok=True)
        last = self._last_evaluated_step()  # a restarted evaluator continues the same CSV
        started = time.perf_counter()
        self.weights.start()
        log.info("evaluator: %d greedy episodes every %d training steps into %s", c.eval_episodes,
                 c.eval_interval, self.csv_path)
        if self.weights.wait_first() is None:
            return
        while not self.stop.is_set():
            snapshot = self.weights.snapshot
            pretraining = snapshot.step < c.pretrain_steps
            final = snapshot.training_step >= c.training_steps and last != snapshot.training_step
            due = last is None or snapshot.training_step >= last + c.eval_interval or final
            if pretraining or not due:
                self.stop.wait(0.2)
                continue
            rewards = evaluate(c, snapshot.weights, c.eval_episodes, seed=10_000 + snapshot.training_step)
            mean = float(np.mean(rewards))
            last = snapshot.training_step
            csv_rows.append_row(self.csv_path, [last, mean])
            self.metrics.reward.set(mean)
            self.metrics.training_step.set(last)
            self.metrics.version.set(snapshot.version)
            self.metrics.evaluations.inc()
            self.curve.add(pb.EvaluationPoint(training_step=last, weights_version=snapshot.version,
                                              reward=mean, wall_s=time.perf_counter() - started))
            log.info("training step %d (weights version %d): reward %.1f", last, snapshot.version, mean)
