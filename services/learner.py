"""The learner service: pulls batches from replay, trains on the augmented loss (pretraining
included), pushes priorities back, publishes versioned weights (Parameters service) and writes
checkpoints; on start it resumes from the newest checkpoint, step and version continuing.
Every 10 steps it appends the loss terms to OUT/learner_metrics.csv."""

from __future__ import annotations

import logging
import os
import threading
import time

import grpc
import numpy as np
import torch

from muzero_core import csv_rows
from muzero_core.checkpoint import load_latest, remove_temporaries, save_checkpoint
from muzero_core.learner import Learner
from muzero_core.schedule import RunSchedule
from services.batches.batch_feeder import ProcessFeeder, ThreadFeeder
from services.batches.batch_source import Event, SourceSpec
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Backoff
from services.runtime.metrics import LOSS_TERMS, LearnerMetrics
from services.runtime.wait_slots import UNLIMITED, WaitSlots
from services.shards.shard_assignment import replay_addresses
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import BatchShape, encode_state_dict
from services.wire.fingerprint import differences

log = logging.getLogger("muzero.learner")

METRICS_EVERY = 10
SAMPLE_WAIT_S = 1.0  # how long replay may hold a SampleBatch for the rate limiter
VERSION_FILE = "weights_version_reserved"
VERSION_RESERVE = 1000
RESERVE_RETRY_S = 10.0  # a reservation that failed is tried again after this long, not every step
# a batch the learner could not train on (train_step raised): it skips it and waits this long,
# doubling, before the next, as for a malformed one
UNTRAINABLE = (ValueError, RuntimeError, IndexError, TypeError)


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
    def __init__(self, ctx: ServiceContext, feeder_process: bool = True) -> None:
        """feeder_process: batches and priorities handled in a process of their own
        (`batch_feeder.py`); False: in threads of this one (tests that reach into its stubs)."""
        self.ctx = ctx
        self.settings = ctx.settings
        self.config = ctx.config
        # muzero train's schedule: here its checkpoint rule (the replay holds its acting,
        # sampling and reanalysis decisions, the evaluator its evaluations)
        self.schedule = RunSchedule(ctx.config)
        self.runtime = ctx.runtime
        self.fingerprint = ctx.fingerprint
        self.metrics = LearnerMetrics(ctx.runtime.registry)
        self.training_done = threading.Event()
        self.started = time.time()
        self.skipped: dict[str, int] = {}  # batches not trained on, by reason
        self.skip_lock = threading.Lock()
        self._start_feeder(ctx, feeder_process)  # first: its start-up overlaps the learner's own
        torch.set_num_threads(1)
        self.learner = Learner(self.config, ctx.shape, self.config.seed)
        self.version = 0
        self.checkpointed_step: int | None = None  # the step of the last checkpoint written
        self._clock_versions = False  # versions from the clock: none can be reserved on disk
        self._reserve_retry_at = 0.0
        self._resume()
        self.metrics.training_step.set(self.learner.training_step)  # shown before serving starts
        self.parameters = ParametersServicer(ctx.fingerprint, ctx.runtime.wait_slots)
        pb_grpc.add_ParametersServicer_to_server(self.parameters, ctx.runtime.server)
        self.publish()  # the first weights (and the gauges) are there before serving starts
        ctx.settings.out_dir.mkdir(parents=True, exist_ok=True)

    def _start_feeder(self, ctx: ServiceContext, feeder_process: bool) -> None:
        addresses = replay_addresses(self.settings.replay_address)
        spec = SourceSpec(addresses, self.settings.security, self.settings.max_message_bytes,
                          ctx.fingerprint.SerializeToString(), self.config.batch_size,
                          self.config.priority_beta, self.config.seed,
                          BatchShape(self.config.batch_size, self.config.unroll_steps,
                                     ctx.shape.observation_dim, ctx.shape.action_count,
                                     self.config.target_network_interval > 0),
                          SAMPLE_WAIT_S)
        if feeder_process:
            self.feeder: ProcessFeeder | ThreadFeeder = ProcessFeeder(spec, self._on_event)
            self.replays = []  # in the feeder's process
        else:
            self.feeder = ThreadFeeder(spec, self._on_event, self.runtime.board, self.runtime.stop_event,
                                       ctx.replay_stubs())
            self.replays = self.feeder.stubs  # one, or the shards of replay
        self.feeder.start()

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
        self.checkpointed_step = self.learner.step
        self.metrics.checkpoints.inc()
        log.info("checkpoint %s (step %d, version %d)", path, self.learner.step, self.version)

    def publish(self) -> None:
        version = self.version + 1
        if version > self.reserved:
            version = self._reserved_or_clock(version)
        self.version = version
        self.parameters.publish(self.version, self.learner.step, self.learner.training_step,
                                self.learner.acting_network.state_dict())
        self.metrics.version.set(self.version)

    def _reserved_or_clock(self, version: int) -> int:
        """The next version once a reservation above it is written; while none can be (a
        read-only or full checkpoint folder), one from the wall clock instead: milliseconds since
        the epoch, or one more than the last where that is higher. A learner restarted on the
        same unwritable folder starts at the clock again, above every version it handed out as
        long as it published fewer than 1,000 a second on average (a version a step: it steps far
        slower), so versions stay unique and growing and actors keep following them."""
        now = time.monotonic()
        if now >= self._reserve_retry_at:
            try:
                self._reserve(version + VERSION_RESERVE)
                if self._clock_versions:
                    log.warning("weights versions reserved on disk again from version %d", version)
                    self._clock_versions = False
                return version
            except OSError as exc:
                # unreserved, a counted version could be handed out twice after a crash
                self._disk_failed("the weights version reservation", exc)
                self._reserve_retry_at = now + RESERVE_RETRY_S
        clocked = max(version, time.time_ns() // 1_000_000)
        if not self._clock_versions:
            log.warning("cannot reserve weights versions in %s: publishing versions from the clock "
                        "(%d) until a reservation can be written", self.settings.checkpoint_dir, clocked)
            self._clock_versions = True
        return clocked

    def _on_event(self, event: Event) -> None:
        """What the batch source reports (batch_source.py), as metrics, logs and health."""
        kind = event[0]
        if kind == "skip":
            self._skip_batch(event[1], event[2])
        elif kind == "wait":
            self.metrics.waiting.inc()
        elif kind == "client_error":
            self.runtime.grpc_errors.labels(side="client", method=event[1], code=event[2]).inc()
        elif kind == "dropped":
            self.metrics.priorities_dropped.inc()
        elif kind == "away":  # the learner trains from the other shards: degraded, not down
            if event[1]:
                self.runtime.board.report("replay_shard_away", "left out of batches: " +
                                          "; ".join(event[1][s] for s in sorted(event[1])), degraded=True)
            else:
                self.runtime.board.clear("replay_shard_away")
        elif kind == "fatal":
            self.runtime.board.fail(event[1])
        else:
            log.error("unknown event from the batch source: %r", event)

    def _skip_batch(self, reason: str, detail: object) -> None:
        """A batch the learner cannot train on is skipped, counted, and logged at its first time
        (and every 1000th) rather than killing the learner at every restart."""
        self.metrics.skipped_batches.labels(reason=reason).inc()
        with self.skip_lock:
            self.skipped[reason] = skipped = self.skipped.get(reason, 0) + 1
        if skipped == 1 or skipped % 1000 == 0:
            log.error("skipped %d batch(es) so far (%s): %s", skipped, reason, detail)

    def run(self) -> None:
        c = self.config
        total = c.pretrain_steps + c.training_steps
        stop = self.runtime.stop_event
        untrainable = Backoff(0.1, 2.0)
        window_start, window_steps = time.perf_counter(), 0
        log.info("learner at step %d of %d (%d pretraining) on %s", self.learner.step, total,
                 c.pretrain_steps, self.learner.device)
        while not stop.is_set() and self.learner.step < total:
            got = self.feeder.next_batch(0.5)
            if got is None:
                continue
            seq, drawn = got
            batch = drawn.batch
            target_age = self.learner.target_age(batch)
            try:
                terms, priorities = self.learner.train_step(batch)
            except FloatingPointError as exc:  # raised before the update: the weights are unchanged
                self._skip_batch("non_finite_loss", exc)
                continue
            except UNTRAINABLE as exc:  # what the checks on arrival let through: never a crash
                log.debug("untrainable batch", exc_info=True)
                self._skip_batch("untrainable", f"{type(exc).__name__}: {exc}")
                untrainable.wait(stop)
                continue
            untrainable.reset()
            if priorities is not None:
                self.feeder.give_priorities(seq, priorities.astype(np.float32))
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
            if self.schedule.checkpoint_due(step):
                self.checkpoint()
        self.training_done.set()
        if self.learner.step >= total:
            log.info("training finished at step %d; still serving weights version %d", self.learner.step,
                     self.version)
        if self.checkpointed_step != self.learner.step:  # stopped between two checkpoints
            self.checkpoint()
        self.feeder.close()
        stop.wait()
