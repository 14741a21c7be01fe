"""What feeds the learner from replay: batches sampled (over every shard), decoded and checked
ahead of the training step, and the step's priorities sent back in the background, merged while
replay is slower than the learner. It runs where `batch_feeder.py` puts it (a process of its
own, or threads of the learner's) and reports what happens to it as events, which the learner
turns into metrics, logs and health:

- ("skip", reason, detail): a batch not trained on (malformed);
- ("wait",): no batch was ready (the rate limiter, or replay away);
- ("away", {shard: why}): the replay shards now left out of batches;
- ("client_error", method, code): a call that failed;
- ("dropped",): a step's priorities given up on (the shard did not take them; counted);
- ("fatal", cause): a replay refuses this learner for good.

Priorities go to the shard each row came from, one queue and one sender per shard, so that a
shard that is away holds up only its own: a sender retries a call until the shard answers or
refuses it (no acknowledged update is given up while it waits), and while the queue is full the
newest priorities are dropped with a counter rather than holding up training."""

from __future__ import annotations

import functools
import logging
import queue
import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import grpc
import numpy as np

from services.replay.game_validation import GameRejected, check_batch
from services.runtime.grpc_runtime import Backoff, Security, connect
from services.shards.replay_shards import DrawnBatch, NotDrawn, ShardedSampler, ShardRefused
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import BatchShape, WireError, encode_array

log = logging.getLogger("muzero.learner")

Event = tuple
MERGE_PRIORITY_STEPS = 16  # at most this many steps' priorities in one UpdatePriorities call
PRIORITY_QUEUE_STEPS = 64  # steps' priorities waiting per shard before new ones are dropped
REMEMBERED_BATCHES = 256  # batches handed out whose priorities may still come back


@dataclass(frozen=True)
class SourceSpec:
    """Everything the source needs, plain enough to hand to a process of its own."""
    addresses: list[str]
    security: Security
    max_message_bytes: int
    fingerprint: bytes  # pb.ConfigFingerprint, serialised
    batch_size: int
    beta: float
    seed: int
    shape: BatchShape  # rows = batch_size
    sample_wait_s: float  # how long replay may hold a SampleBatch for its rate limiter


class BatchSource:
    """Samples into `deliver(seq, drawn)` (which blocks while the learner has enough batches and
    returns False once it wants no more) and takes priorities with `priorities(seq, values)`."""

    def __init__(self, spec: SourceSpec, emit: Callable[[Event], None],
                 stubs: list[pb_grpc.ReplayStub] | None = None) -> None:
        self.spec = spec
        self.emit = emit
        self.fingerprint = pb.ConfigFingerprint.FromString(spec.fingerprint)
        self.stubs = stubs or [pb_grpc.ReplayStub(connect(a, spec.security, spec.max_message_bytes))
                               for a in spec.addresses]
        self.sampler = ShardedSampler(self.stubs, self.fingerprint, spec.batch_size, spec.beta, spec.seed,
                                      on_error=self._client_error, shape=spec.shape,
                                      addresses=spec.addresses, on_away=lambda away: emit(("away", away)))
        self.stop = threading.Event()
        self.queues: list[queue.Queue[tuple[np.ndarray, np.ndarray] | None]] = [
            queue.Queue(maxsize=PRIORITY_QUEUE_STEPS) for _ in self.stubs]
        self.handed_out: OrderedDict[int, DrawnBatch] = OrderedDict()
        self.lock = threading.Lock()
        self.seq = 0
        self.dropping = [False] * len(self.stubs)

    def _client_error(self, method: str, exc: grpc.RpcError) -> None:
        self.emit(("client_error", method, exc.code().name))

    # batches ---------------------------------------------------------------------------------
    def _next(self, backoff: Backoff) -> DrawnBatch | None:
        asked = time.monotonic()
        try:
            drawn = self.sampler.sample(self.spec.sample_wait_s)
            if isinstance(drawn, NotDrawn):
                self.emit(("wait",))
                # away, or answered without waiting (replay busy): not at once again
                if drawn.unavailable or time.monotonic() - asked < self.spec.sample_wait_s / 2:
                    backoff.wait(self.stop)
                return None
            check_batch(drawn.batch, self.spec.shape.action_count)
            backoff.reset()  # only once a batch is usable: a malformed one is no sign of health
            return drawn
        except ShardRefused as exc:
            self.emit(("fatal", str(exc)))
            self.stop.set()
            return None
        except (WireError, GameRejected) as exc:
            self.emit(("skip", "malformed", str(exc)))
            backoff.wait(self.stop)  # the next one may well be the same
            return None

    def sample_into(self, deliver: Callable[[int, DrawnBatch], bool]) -> None:
        """Until stopped or `deliver` declines: the prefetch loop."""
        backoff = Backoff(0.1, 2.0)
        while not self.stop.is_set():
            drawn = self._next(backoff)
            if drawn is None:
                continue
            with self.lock:
                self.seq += 1
                seq = self.seq
                self.handed_out[seq] = drawn
                while len(self.handed_out) > REMEMBERED_BATCHES:  # skipped by the learner
                    self.handed_out.popitem(last=False)
            if not deliver(seq, drawn):
                break

    # priorities ------------------------------------------------------------------------------
    def priorities(self, seq: int, values: np.ndarray) -> None:
        """The new priorities of batch `seq`'s rows, queued for the shards they came from."""
        with self.lock:
            drawn = self.handed_out.pop(seq, None)
        if drawn is None or len(values) != len(drawn.batch.position_ids):
            log.error("priorities for batch %d, which was not handed out (or of another size): ignored", seq)
            return
        for shard, ids, shard_values in drawn.priorities_by_shard(values.astype(np.float32)):
            try:
                self.queues[shard].put_nowait((ids, shard_values))
            except queue.Full:
                self.emit(("dropped",))
                if not self.dropping[shard]:
                    log.error("replay shard %d has not taken priorities for %d steps: dropping new ones "
                              "until it does (training goes on)", shard, PRIORITY_QUEUE_STEPS)
                self.dropping[shard] = True

    def finish(self) -> None:
        """No more priorities: the senders send what is queued and end. Said here, not where the
        sampling loop ends: the process may exit before that (daemon) thread gets round to it."""
        if len(self.stubs) > 1:
            log.info("rows drawn from each replay shard: %s",
                     ", ".join(str(n) for n in self.sampler.rows_drawn))
        for q in self.queues:
            try:
                q.put(None, timeout=1)
            except queue.Full:  # replay away: what is queued is given up
                pass

    def _merged(self, shard: int) -> tuple[pb.UpdatePrioritiesRequest | None, bool]:
        """(one request for every step's priorities waiting, whether the end marker came): a
        replay that answers slower than the learner steps gets fewer, larger calls."""
        parts = [self.queues[shard].get()]
        while parts[-1] is not None and len(parts) < MERGE_PRIORITY_STEPS:
            try:
                parts.append(self.queues[shard].get_nowait())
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

    def send_priorities(self, shard: int, stop: threading.Event) -> None:
        """One shard's sender, until finish() (or `stop`, when the learner is going away)."""
        backoff = Backoff()
        failing_since: float | None = None
        done = False
        while not done:
            request, done = self._merged(shard)
            if request is None:
                continue
            while not stop.is_set():
                try:
                    self.stubs[shard].UpdatePriorities(request, timeout=10, wait_for_ready=True)
                    backoff.reset()
                    if failing_since is not None:
                        log.info("replay takes priorities again after %.0f s",
                                 time.monotonic() - failing_since)
                        failing_since = None
                    self.dropping[shard] = False
                    break
                except grpc.RpcError as exc:
                    self._client_error("/muzero.v1.Replay/UpdatePriorities", exc)
                    if exc.code() == grpc.StatusCode.UNAUTHENTICATED:
                        self.emit(("fatal", f"replay refuses the learner's priorities (UNAUTHENTICATED): "
                                            f"{exc.details()}"))
                        return
                    if exc.code() in (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.FAILED_PRECONDITION):
                        log.error("replay refused priorities: %s", exc.details())
                        break
                    if failing_since is None:  # once per outage; the queue and drops tell the rest
                        failing_since = time.monotonic()
                        log.warning("priorities not taken by replay (%s: %s): retrying", exc.code().name,
                                    exc.details())
                    backoff.wait(stop)

    def sender_targets(self, stop: threading.Event) -> list[tuple[str, Callable[[], None]]]:
        """(thread name, target) for each shard's sender."""
        return [("priorities" if len(self.stubs) == 1 else f"priorities-{shard}",
                 functools.partial(self.send_priorities, shard, stop)) for shard in range(len(self.stubs))]
