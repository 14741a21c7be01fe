"""The learner service: pulls batches from replay, trains on the augmented loss (pretraining
included), pushes priorities back, publishes versioned weights (Parameters service) and writes
checkpoints; on start it resumes from the newest checkpoint, step and version continuing.
Every 10 steps it appends the loss terms to OUT/learner_metrics.csv."""

from __future__ import annotations

import functools
import logging
import os
import queue
import threading
import time

import grpc
import numpy as np
import torch

from muzero_core import csv_rows
from muzero_core.checkpoint import load_latest, remove_temporaries, save_checkpoint
from muzero_core.learner import Learner
from services.context import ServiceContext
from services.game_validation import GameRejected, check_batch
from services.health_board import essential_thread
from services.metrics import LOSS_TERMS, LearnerMetrics
from services.replay_shards import DrawnBatch, NotDrawn, ShardedSampler, ShardRefused
from services.runtime import Backoff
from services.wait_slots import UNLIMITED, WaitSlots
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import WireError, encode_array, encode_state_dict
from services.wire.fingerprint import differences

log = logging.getLogger("muzero.learner")

METRICS_EVERY = 10
SAMPLE_WAIT_S = 1.0  # how long replay may hold a SampleBatch for the rate limiter
VERSION_FILE = "weights_version_reserved"
VERSION_RESERVE = 1000
# decoded batches waiting: the next one is sampled and decoded while this one trains, so the
# step does not wait for the SampleBatch round trip
PREFETCH_BATCHES = 2
MERGE_PRIORITY_STEPS = 16  # at most this many steps' priorities in one UpdatePriorities call


class ParametersServicer(pb_grpc.ParametersServicer):
    """Serves the newest published weights; readers long-poll for a newer version."""

    def __init__(self, fingerprint: pb.ConfigFingerprint, slots: WaitSlots = UNLIMITED) -> None:
        self.fingerprint = fingerprint
        self.slots = slots  # long polls and streams beyond these answer at once / are refused
        self._message = pb.WeightsResponse(updated=False, version=0)
        self.version = 0
        # a copy of the newest weights, encoded only when someone asks for them: the learner
        # publishes every step, and encoding costs ~3x the copy on its training thread
        self._pending: tuple[int, int, int, dict[str, torch.Tensor]] | None = None
        self.changed = threading.Condition()

    def publish(self, version: int, step: int, training_step: int, state: dict[str, torch.Tensor]) -> None:
        copy = {name: t.detach().clone() for name, t in state.items()}
        with self.changed:
            if version <= self.version:
                raise ValueError(f"weights version must grow: {version} after {self.version}")
            self.version = version
            self._pending = (version, step, training_step, copy)
            self.changed.notify_all()

    @property
    def current(self) -> pb.WeightsResponse:
        """The newest weights as an answer (encoded at the first ask for that version)."""
        with self.changed:
            if self._pending is not None:
                version, step, training_step, state = self._pending
                self._message = pb.WeightsResponse(updated=True, version=version, step=step,
                                                   training_step=training_step,
                                                   tensors=encode_state_dict(state))
                self._pending = None
            return self._message

    def _check(self, request, context) -> None:
        diff = differences(self.fingerprint, request.fingerprint)
        if diff:
            context.abort(grpc.StatusCode.FAILED_PRECONDITION,
                          "config fingerprint differs from the learner's: " + "; ".join(diff))
        if not 0 <= request.max_wait_s <= 60:
            context.abort(grpc.StatusCode.INVALID_ARGUMENT, "max_wait_s must be in [0, 60]")

    def _newer(self, since: int, wait_s: float, context) -> pb.WeightsResponse | None:
        deadline = time.monotonic() + wait_s
        with self.changed:
            while self.version <= since:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or not context.is_active():
                    return None
                self.changed.wait(min(remaining, 1.0))
            return self.current

    def GetWeights(self, request, context):
        self._check(request, context)
        with self.slots.slot() as may_wait:  # without a slot: "nothing newer" at once
            newer = self._newer(request.since_version, request.max_wait_s if may_wait else 0.0, context)
        if newer is None:
            return pb.WeightsResponse(updated=False, version=self.version)
        return newer

    def WatchWeights(self, request, context):
        self._check(request, context)
        with self.slots.slot() as held:
            if not held:
                context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED,
                              "too many callers waiting for weights: retry later, or long-poll GetWeights")
            since = request.since_version
            while context.is_active():
                newer = self._newer(since, 5.0, context)
                if newer is not None:
                    since = newer.version
                    yield newer


class LearnerService:
    def __init__(self, ctx: ServiceContext) -> None:
        self.ctx = ctx
        self.settings = ctx.settings
        self.config = ctx.config
        self.runtime = ctx.runtime
        self.fingerprint = ctx.fingerprint
        self.metrics = LearnerMetrics(ctx.runtime.registry)
        torch.set_num_threads(1)
        self.learner = Learner(self.config, ctx.shape, self.config.seed)
        self.version = 0
        self._resume()
        self.metrics.training_step.set(self.learner.training_step)  # shown before serving starts
        self.parameters = ParametersServicer(ctx.fingerprint, ctx.runtime.wait_slots)
        pb_grpc.add_ParametersServicer_to_server(self.parameters, ctx.runtime.server)
        self.replays = ctx.replay_stubs()  # one, or the shards of replay
        self.sampler = ShardedSampler(self.replays, ctx.fingerprint, self.config.batch_size,
                                      self.config.priority_beta, self.config.seed,
                                      on_error=ctx.count_client_error)
        self.publish()  # the first weights (and the gauges) are there before serving starts
        # one queue and one pusher per shard: a shard that is away holds up only its own
        self.priorities: list[queue.Queue[tuple[np.ndarray, np.ndarray] | None]] = [
            queue.Queue(maxsize=64) for _ in self.replays]
        self.batches: queue.Queue = queue.Queue(maxsize=PREFETCH_BATCHES)
        self.training_done = threading.Event()
        self.started = time.time()
        self.skipped: dict[str, int] = {}  # batches not trained on, by reason
        self.priorities_dropping = False
        ctx.settings.out_dir.mkdir(parents=True, exist_ok=True)

    def _read_reserved(self) -> int:
        path = self.settings.checkpoint_dir / VERSION_FILE
        return int(path.read_text().strip()) if path.exists() else 0

    def _reserve(self, upto: int) -> None:
        """Versions up to `upto` may be published: written down first, so that a learner that
        crashes after publishing them restarts above them (versions only grow)."""
        directory = self.settings.checkpoint_dir
        directory.mkdir(parents=True, exist_ok=True)
        tmp = directory / f".{VERSION_FILE}.tmp"
        try:
            with open(tmp, "w") as f:
                f.write(str(upto))
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, directory / VERSION_FILE)
        except OSError:
            tmp.unlink(missing_ok=True)
            raise
        self.reserved = upto

    def _resume(self) -> None:
        # a learner killed mid-write (or by a full disk) leaves temporaries that may fill the disk
        for leftover in remove_temporaries(self.settings.checkpoint_dir):
            log.warning("removed %s, left by an interrupted write", leftover)
        self.reserved = self._read_reserved()
        self.version = self.reserved
        found = load_latest(self.settings.checkpoint_dir)
        if found is None:
            log.info("no checkpoint in %s: starting at step 0", self.settings.checkpoint_dir)
            return
        state, _ = found
        self.learner.load_state_dict(state["learner"])
        self.version = max(self.version, int(state["version"]))
        log.info("resumed from checkpoint: step %d, weights version %d", self.learner.step, self.version)

    def _write_metrics(self, terms: dict[str, float], target_age: float) -> None:
        path = self.settings.out_dir / "learner_metrics.csv"
        new = not path.exists()
        try:
            with open(path, "a", newline="") as f:
                writer = csv_rows.writer(f)
                if new:
                    writer.writerow(["step", "training_step", "wall_s", "version", *LOSS_TERMS,
                                     "target_age"])
                writer.writerow([self.learner.step, self.learner.training_step,
                                 round(time.time() - self.started, 3), self.version,
                                 *[terms.get(t, "") for t in LOSS_TERMS], round(target_age, 1)])
        except OSError as exc:  # a full disk: the CSV is a record, not a reason to stop training
            self.runtime.board.report("metrics_csv_failed", f"cannot append to {path}: {exc}",
                                      degraded=True)
            return
        self.runtime.board.clear("metrics_csv_failed")

    def _disk_failed(self, what: str, exc: OSError) -> None:
        """Checkpoints (or version reservations) cannot be written: training and serving the
        weights go on, health says NOT_SERVING (Parameters stays SERVING) until a write works."""
        self.metrics.checkpoint_failures.inc()
        self.runtime.board.report("checkpoint_failed", f"cannot write {what} in "
                                  f"{self.settings.checkpoint_dir}: {exc}", degraded=True)

    def checkpoint(self) -> None:
        state = {"learner": self.learner.state_dict(), "version": self.version}
        try:
            path = save_checkpoint(self.settings.checkpoint_dir, self.learner.step, state)
        except OSError as exc:
            self._disk_failed(f"the checkpoint of step {self.learner.step}", exc)
            return
        self.runtime.board.clear("checkpoint_failed")
        self.metrics.checkpoints.inc()
        log.info("checkpoint %s (step %d, version %d)", path, self.learner.step, self.version)

    def publish(self) -> None:
        version = self.version + 1
        if version > self.reserved:
            try:
                self._reserve(version + VERSION_RESERVE)
            except OSError as exc:
                # unreserved, a version could be handed out twice after a crash: the current
                # weights stay served until the reservation can be written
                self._disk_failed("the weights version reservation", exc)
                return
        self.version = version
        self.parameters.publish(self.version, self.learner.step, self.learner.training_step,
                                self.learner.acting_network.state_dict())
        self.metrics.version.set(self.version)

    def _queue_priorities(self, shard: int, ids: np.ndarray, values: np.ndarray) -> None:
        """Priorities are advice to the sampler: when replay cannot take them (a full Redis), the
        newest are dropped rather than stopping training behind a full queue."""
        try:
            self.priorities[shard].put_nowait((ids, values))
        except queue.Full:
            self.metrics.priorities_dropped.inc()
            if not self.priorities_dropping:
                log.error("replay shard %d has not taken priorities for %d steps: dropping new ones "
                          "until it does (training goes on)", shard, self.priorities[shard].maxsize)
            self.priorities_dropping = True

    def _merged(self, shard: int) -> tuple[pb.UpdatePrioritiesRequest | None, bool]:
        """(one request for every step's priorities waiting, whether the end marker came): a
        replay that answers slower than the learner steps gets fewer, larger calls."""
        parts = [self.priorities[shard].get()]
        while parts[-1] is not None and len(parts) < MERGE_PRIORITY_STEPS:
            try:
                parts.append(self.priorities[shard].get_nowait())
            except queue.Empty:
                break
        done = parts[-1] is None
        parts = [p for p in parts if p is not None]
        if not parts:
            return None, done
        # later steps last: where one position was sampled twice, its newest priority wins
        ids = np.concatenate([i for i, _ in parts])
        values = np.concatenate([v for _, v in parts])
        return pb.UpdatePrioritiesRequest(fingerprint=self.fingerprint, position_ids=encode_array(ids),
                                          priorities=encode_array(values)), done

    def _push_priorities(self, shard: int) -> None:
        backoff = Backoff()
        failing_since: float | None = None
        done = False
        while not done:
            request, done = self._merged(shard)
            if request is None:
                continue
            while not self.runtime.stop_event.is_set():
                try:
                    self.replays[shard].UpdatePriorities(request, timeout=10, wait_for_ready=True)
                    backoff.reset()
                    if failing_since is not None:
                        log.info("replay takes priorities again after %.0f s",
                                 time.monotonic() - failing_since)
                        failing_since = None
                    self.priorities_dropping = False
                    break
                except grpc.RpcError as exc:
                    self.ctx.count_client_error("/muzero.v1.Replay/UpdatePriorities", exc)
                    if exc.code() == grpc.StatusCode.UNAUTHENTICATED:
                        self.runtime.board.fail(f"replay refuses the learner's priorities (UNAUTHENTICATED): "
                                                f"{exc.details()}")
                        return
                    if exc.code() in (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.FAILED_PRECONDITION):
                        log.error("replay refused priorities: %s", exc.details())
                        break
                    if failing_since is None:  # once per outage; the queue and drops tell the rest
                        failing_since = time.monotonic()
                        log.warning("priorities not taken by replay (%s: %s): retrying", exc.code().name,
                                    exc.details())
                    backoff.wait(self.runtime.stop_event)

    def _next_batch(self, backoff: Backoff) -> DrawnBatch | None:
        asked = time.monotonic()
        try:
            drawn = self.sampler.sample(SAMPLE_WAIT_S)
            if isinstance(drawn, NotDrawn):
                self.metrics.waiting.inc()
                # away, or answered without waiting (replay busy): not at once again
                if drawn.unavailable or time.monotonic() - asked < SAMPLE_WAIT_S / 2:
                    backoff.wait(self.runtime.stop_event)
                return None
            check_batch(drawn.batch)
            backoff.reset()  # only once a batch is usable: a malformed one is no sign of health
            return drawn
        except ShardRefused as exc:
            self.runtime.board.fail(str(exc))
            return None
        except (WireError, GameRejected) as exc:
            self._skip_batch("malformed", exc)
            backoff.wait(self.runtime.stop_event)  # the next one may well be the same
            return None

    def _prefetch(self) -> None:
        """Samples and decodes batches ahead of the training loop, until training is done."""
        backoff = Backoff(0.1, 2.0)
        stop = self.runtime.stop_event
        while not stop.is_set() and not self.training_done.is_set():
            batch = self._next_batch(backoff)
            while batch is not None and not stop.is_set() and not self.training_done.is_set():
                try:
                    self.batches.put(batch, timeout=0.5)
                    break
                except queue.Full:
                    continue

    def _skip_batch(self, reason: str, exc: Exception) -> None:
        """A batch the learner cannot train on is skipped, counted, and logged at its first time
        (and every 1000th) rather than killing the learner at every restart."""
        self.metrics.skipped_batches.labels(reason=reason).inc()
        self.skipped[reason] = skipped = self.skipped.get(reason, 0) + 1
        if skipped == 1 or skipped % 1000 == 0:
            log.error("skipped %d batch(es) so far (%s): %s", skipped, reason, exc)

    def run(self) -> None:
        c = self.config
        total = c.pretrain_steps + c.training_steps
        pushers = [essential_thread(self.runtime.board,
                                    "priorities" if len(self.replays) == 1 else f"priorities-{shard}",
                                    functools.partial(self._push_priorities, shard))
                   for shard in range(len(self.replays))]
        for pusher in pushers:
            pusher.start()
        essential_thread(self.runtime.board, "batches", self._prefetch).start()
        stop = self.runtime.stop_event
        window_start, window_steps = time.perf_counter(), 0
        log.info("learner at step %d of %d (%d pretraining) on %s", self.learner.step, total,
                 c.pretrain_steps, self.learner.device)
        while not stop.is_set() and self.learner.step < total:
            try:
                drawn = self.batches.get(timeout=0.5)
            except queue.Empty:
                continue
            batch = drawn.batch
            target_age = self.learner.target_age(batch)
            try:
                terms, priorities = self.learner.train_step(batch)
            except FloatingPointError as exc:  # raised before the update: the weights are unchanged
                self._skip_batch("non_finite_loss", exc)
                continue
            if priorities is not None:
                for shard, ids, values in drawn.priorities_by_shard(priorities.astype("float32")):
                    self._queue_priorities(shard, ids, values)
            step = self.learner.step
            self.metrics.steps.inc()
            self.metrics.training_step.set(self.learner.training_step)
            self.metrics.learning_rate.set(c.learning_rate(step - 1))
            self.metrics.target_age.set(target_age)
            for term in LOSS_TERMS:
                if term in terms:
                    self.metrics.loss.labels(term=term).set(terms[term])
            window_steps += 1
            if step % METRICS_EVERY == 0:
                self._write_metrics(terms, target_age)
            now = time.perf_counter()
            if now - window_start >= 2.0:
                self.metrics.steps_per_s.set(window_steps / (now - window_start))
                log.info("step %d: loss %.3f, %.1f steps/s, weights version %d", step, terms["total"],
                         window_steps / (now - window_start), self.version)
                window_start, window_steps = now, 0
            if step % self.settings.publish_interval == 0:
                self.publish()
            if step % c.checkpoint_interval == 0:
                self.checkpoint()
        self.training_done.set()
        if self.learner.step >= total:
            log.info("training finished at step %d; still serving weights version %d", self.learner.step,
                     self.version)
        if len(self.replays) > 1:
            log.info("rows drawn from each replay shard: %s",
                     ", ".join(str(n) for n in self.sampler.rows_drawn))
        self.checkpoint()
        for shard in range(len(pushers)):
            try:
                self.priorities[shard].put(None, timeout=1)
            except queue.Full:  # replay away: what is queued is given up
                pass
        for pusher in pushers:
            pusher.join(timeout=10)
        stop.wait()
