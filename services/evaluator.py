"""The evaluator service: greedy episodes with each new weights version (at most one evaluation
per eval_interval training steps), the reward exported to Prometheus and appended to
`eval.csv` (`training_step,reward`, the paper's layout); the curve is also served over gRPC.
With reference_eval_interval set, the reference code's single test episodes go to
`eval_reference.csv` as well."""

from __future__ import annotations

import csv
import logging
import threading
import time
from pathlib import Path

import numpy as np

from muzero_core import csv_rows
from muzero_core.config import REFERENCE_EVAL_CSV
from muzero_core.schedule import GREEDY, REFERENCE, RunSchedule
from muzero_core.self_play import evaluate_protocol, greedy_simulations
from services.runtime.context import ServiceContext
from services.runtime.metrics import EvaluatorMetrics
from services.runtime.weights_follower import Snapshot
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
        self.decided_version = 0  # the newest weights version the schedule has been asked about
        self.reference_csv_path = ctx.settings.out_dir / REFERENCE_EVAL_CSV

    @staticmethod
    def _last_evaluated_step(path: Path) -> int | None:
        if not path.exists():
            csv_rows.write_rows(path, ["training_step", "reward"])
            return None
        with open(path) as f:
            steps = [int(float(r["training_step"])) for r in csv.DictReader(f)]
        return steps[-1] if steps else None

    def _reference_episode(self, snapshot: Snapshot) -> None:
        rewards = evaluate_protocol(self.config, snapshot.weights, snapshot.training_step,
                                    "reference", self.stop)
        if rewards is not None:  # None: stopped part-way, nothing to record
            csv_rows.append_row(self.reference_csv_path, [snapshot.training_step, rewards[0]])

    def run(self) -> None:
        c = self.config
        self.settings.out_dir.mkdir(parents=True, exist_ok=True)
        # a restarted evaluator continues its CSVs; the schedule is muzero train's (schedule.py)
        last = {GREEDY: self._last_evaluated_step(self.csv_path)}
        if c.reference_eval_interval:
            last[REFERENCE] = self._last_evaluated_step(self.reference_csv_path)
        schedule = RunSchedule(c, last).evaluations  # muzero train's evaluations
        started = time.perf_counter()
        self.weights.start()
        log.info("evaluator: %d greedy episodes every %d training steps, %d simulations a move, "
                 "into %s", c.eval_episodes, c.eval_interval, greedy_simulations(c), self.csv_path)
        if self.weights.wait_first() is None:
            return
        while not self.stop.is_set():
            snapshot = self.weights.snapshot
            step = snapshot.training_step
            protocols = [] if snapshot.step < c.pretrain_steps else schedule.due(step)
            if REFERENCE in protocols:
                self._reference_episode(snapshot)
                schedule.done(REFERENCE, step)
            if GREEDY not in protocols:
                self.decided_version = snapshot.version
                self.stop.wait(0.2)
                continue
            rewards = evaluate_protocol(c, snapshot.weights, step, GREEDY, self.stop)
            if rewards is None:  # stopped part-way: a restarted evaluator evaluates this step again
                break
            mean = float(np.mean(rewards))
            evaluated = snapshot.training_step
            schedule.done(GREEDY, evaluated)
            csv_rows.append_row(self.csv_path, [evaluated, mean])
            self.decided_version = snapshot.version
            self.metrics.reward.set(mean)
            self.metrics.training_step.set(evaluated)
            self.metrics.version.set(snapshot.version)
            self.metrics.evaluations.inc()
            self.curve.add(pb.EvaluationPoint(training_step=evaluated, weights_version=snapshot.version,
                                              reward=mean, wall_s=time.perf_counter() - started))
            log.info("training step %d (weights version %d): reward %.1f", evaluated, snapshot.version, mean)
