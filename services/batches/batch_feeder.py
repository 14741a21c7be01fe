"""Where the learner's `BatchSource` runs: in a process of its own (the default), or in threads of
the learner's process.

Why a process: the learner's step is ~8 ms of small torch calls, each of which lets go of the
GIL for a few microseconds. A sampling thread beside it (gRPC, decoding, checks: ~1 ms a batch
of Python) takes the GIL at each of those moments and keeps it for up to the switch interval
(5 ms), so the step waited on the wire even with the batch already fetched: 0.59-0.76 of the
in-process speed with one replay, 0.28 with two shards (bench/learner_ratio.py). In a process of
its own the source competes for nothing of the learner's: a batch crosses a pipe as one buffer of
raw arrays in a layout both sides derive from the config (`BatchLayout`, no pickling), the
priorities go back the same way, events as JSON lines. The learner's side is one recv and one
send per step.

The feeder process dies with the learner (a parent-death signal, and end of file on its pipes);
the learner fails (health, non-zero exit) if the feeder dies."""

from __future__ import annotations

import ctypes
import json
import logging
import multiprocessing as mp
import queue
import signal
import threading
from collections.abc import Callable

import numpy as np

from muzero_core.replay_buffer import Batch
from services.batches.batch_source import BatchSource, Event, SourceSpec
from services.runtime.health_board import HealthBoard, essential_thread
from services.shards.replay_shards import DrawnBatch
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import BATCH_DTYPES, BATCH_FIELDS, BatchShape, batch_shapes

log = logging.getLogger("muzero.learner")

PREFETCH_BATCHES = 2  # decoded batches waiting beside the one the learner trains on
END = b""  # learner -> feeder: no more priorities
LOG_FORMAT = "%(asctime)s %(name)s %(levelname)s %(message)s"  # as muzero_cli/main.py's


class BatchLayout:
    """A batch and the shard of each row as one buffer: an int64 sequence number, then every
    field's raw bytes in Batch order, then the shards; and priorities as the sequence number and
    B float32. Sizes are fixed by the config, so nothing but the bytes crosses."""

    def __init__(self, shape: BatchShape) -> None:
        rows = shape.rows
        assert rows is not None
        self.rows = rows
        shapes = batch_shapes(shape, rows)
        self.fields: list[tuple[str, np.dtype, tuple[int, ...], int]] = []
        offset = 8
        for name in (*BATCH_FIELDS, "shards"):
            dtype = np.dtype("int64" if name == "shards" else BATCH_DTYPES[name])
            dims = (rows,) if name == "shards" else shapes[name]
            self.fields.append((name, dtype, dims, offset))
            offset += dtype.itemsize * int(np.prod(dims))
        self.size = offset
        self.priorities_size = 8 + 4 * rows

    def pack(self, seq: int, drawn: DrawnBatch) -> bytes:
        parts = [np.int64(seq).tobytes()]
        for name, dtype, dims, _ in self.fields:
            array = drawn.shards if name == "shards" else getattr(drawn.batch, name)
            parts.append(np.ascontiguousarray(array, dtype).reshape(dims).tobytes())
        return b"".join(parts)

    def unpack(self, buffer: bytearray) -> tuple[int, DrawnBatch]:
        """Writable views of `buffer` (torch.from_numpy wants writable arrays)."""
        arrays = {name: np.frombuffer(buffer, dtype, int(np.prod(dims)), offset).reshape(dims)
                  for name, dtype, dims, offset in self.fields}
        shards = arrays.pop("shards")
        return int(np.frombuffer(buffer, np.int64, 1, 0)[0]), DrawnBatch(Batch(**arrays), shards)

    def pack_priorities(self, seq: int, values: np.ndarray) -> bytes:
        return np.int64(seq).tobytes() + np.ascontiguousarray(values, np.float32).tobytes()

    def unpack_priorities(self, data: bytes) -> tuple[int, np.ndarray]:
        if len(data) != self.priorities_size:
            raise ValueError(f"priorities message of {len(data)} bytes, not {self.priorities_size}")
        values = np.frombuffer(data, np.float32, self.rows, 8).copy()
        return int(np.frombuffer(data, np.int64, 1, 0)[0]), values


class ThreadFeeder:
    """The source in threads of the learner's process (for tests that reach into its stubs)."""

    def __init__(self, spec: SourceSpec, on_event: Callable[[Event], None], board: HealthBoard,
                 stop: threading.Event, stubs: list[pb_grpc.ReplayStub] | None = None) -> None:
        self.source = BatchSource(spec, on_event, stubs)
        self.board, self.stop = board, stop
        self.batches: queue.Queue[tuple[int, DrawnBatch]] = queue.Queue(maxsize=PREFETCH_BATCHES)
        self.senders: list[threading.Thread] = []

    @property
    def stubs(self) -> list[pb_grpc.ReplayStub]:
        return self.source.stubs

    def start(self) -> None:
        self.senders = [essential_thread(self.board, name, target)
                        for name, target in self.source.sender_targets(self.stop)]
        for sender in self.senders:
            sender.start()
        essential_thread(self.board, "batches", lambda: self.source.sample_into(self._deliver)).start()

    def _deliver(self, seq: int, drawn: DrawnBatch) -> bool:
        while not self.stop.is_set() and not self.source.stop.is_set():
            try:
                self.batches.put((seq, drawn), timeout=0.5)
                return True
            except queue.Full:
                continue
        return False

    def next_batch(self, timeout: float) -> tuple[int, DrawnBatch] | None:
        try:
            return self.batches.get(timeout=timeout)
        except queue.Empty:
            return None

    def give_priorities(self, seq: int, values: np.ndarray) -> None:
        self.source.priorities(seq, values)

    def close(self) -> None:
        self.source.stop.set()
        self.source.finish()
        for sender in self.senders:
            sender.join(timeout=10)


class ProcessFeeder:
    """The source in a process of its own; this side only moves bytes."""

    def __init__(self, spec: SourceSpec, on_event: Callable[[Event], None]) -> None:
        self.layout = BatchLayout(spec.shape)
        self.on_event = on_event
        ctx = mp.get_context("spawn")  # nothing of the learner's gRPC or torch state is forked
        self.batch_in, batch_out = ctx.Pipe(duplex=False)
        priorities_in, self.priorities_out = ctx.Pipe(duplex=False)
        self.events_in, events_out = ctx.Pipe(duplex=False)
        self._child_ends = (batch_out, priorities_in, events_out)
        self.process = ctx.Process(target=feeder_main, args=(spec, *self._child_ends),
                                   name="muzero-learner-feeder", daemon=True)
        self.closing = threading.Event()
        self.ready = threading.Event()  # the feeder has started (imports done, stubs made)
        self.lock = threading.Lock()  # the priorities pipe: the training loop and close()

    def start(self) -> None:
        self.process.start()
        for end in self._child_ends:  # the child's now: end of file reaches it when we go
            end.close()
        threading.Thread(target=self._events, name="feeder-events", daemon=True).start()

    def _events(self) -> None:
        while True:
            try:
                event = json.loads(self.events_in.recv_bytes())
            except (EOFError, OSError):
                break
            if event[0] == "ready":  # its imports take seconds on a busy machine: the log says when
                log.info("batch feeder process %d started", self.process.pid)
                self.ready.set()
                continue
            if event[0] == "away":
                event[1] = {int(k): v for k, v in event[1].items()}
            self.on_event(tuple(event))
        if not self.closing.is_set():
            self.process.join(5)
            self.on_event(("fatal", f"the learner's batch feeder process exited (code "
                                    f"{self.process.exitcode}): see its log above"))

    def next_batch(self, timeout: float) -> tuple[int, DrawnBatch] | None:
        try:
            if not self.batch_in.poll(timeout):
                return None
            buffer = bytearray(self.layout.size)
            self.batch_in.recv_bytes_into(buffer)
        except (EOFError, OSError):  # the feeder is gone: its events thread says so
            self.closing.wait(timeout)
            return None
        return self.layout.unpack(buffer)

    def give_priorities(self, seq: int, values: np.ndarray) -> None:
        with self.lock:
            try:
                self.priorities_out.send_bytes(self.layout.pack_priorities(seq, values))
            except OSError:  # the feeder is gone: its events thread says so
                pass

    def close(self, timeout: float = 15.0) -> None:
        """The feeder sends the priorities it has (up to 10 s while a shard is away) and ends."""
        self.closing.set()
        with self.lock:
            try:
                self.priorities_out.send_bytes(END)
            except OSError:
                pass
            self.priorities_out.close()
        self.batch_in.close()  # a feeder blocked handing us a batch is let go
        self.process.join(timeout)
        if self.process.is_alive():
            log.warning("the batch feeder did not end within %.0f s: terminated", timeout)
            self.process.terminate()
            self.process.join(5)


# the feeder process --------------------------------------------------------------------------

def _die_with_parent() -> None:
    """SIGKILL when the learner dies, however it dies (Linux; elsewhere the pipes' end of file)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def feeder_main(spec: SourceSpec, batch_out, priorities_in, events_out) -> None:
    _die_with_parent()
    # the learner decides when this ends (it sends END or goes away): a Ctrl-C or a SIGTERM to
    # the whole group must not drop the priorities still queued before the learner's own stop
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    logging.basicConfig(level=logging.INFO, format=LOG_FORMAT)
    layout = BatchLayout(spec.shape)
    events_lock = threading.Lock()

    def emit(event: Event) -> None:
        with events_lock:
            try:
                events_out.send_bytes(json.dumps(list(event)).encode())
            except OSError:  # the learner is gone
                source.stop.set()

    source = BatchSource(spec, emit)
    emit(("ready",))
    giving_up = threading.Event()  # senders stop retrying a shard that is away

    def guarded(name: str, target: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            try:
                target()
            except BaseException as exc:  # the learner fails with the cause, as for its own threads
                log.exception("thread '%s' died", name)
                emit(("fatal", f"thread '{name}' died: {type(exc).__name__}: {exc}"))
        return run

    senders = [threading.Thread(target=guarded(name, target), name=name, daemon=True)
               for name, target in source.sender_targets(giving_up)]
    for sender in senders:
        sender.start()

    def read_priorities() -> None:
        while True:
            try:
                data = priorities_in.recv_bytes()
            except (EOFError, OSError):
                break
            if data == END:
                break
            seq, values = layout.unpack_priorities(data)
            source.priorities(seq, values)
        source.stop.set()
        source.finish()

    reader = threading.Thread(target=guarded("priorities-reader", read_priorities), daemon=True)
    reader.start()
    ready: queue.Queue[bytes] = queue.Queue(maxsize=PREFETCH_BATCHES)

    def deliver(seq: int, drawn: DrawnBatch) -> bool:
        packed = layout.pack(seq, drawn)
        while not source.stop.is_set():
            try:
                ready.put(packed, timeout=0.5)
                return True
            except queue.Full:
                continue
        return False

    sampler = threading.Thread(target=guarded("batches", lambda: source.sample_into(deliver)), daemon=True)
    sampler.start()
    while not source.stop.is_set():
        try:
            packed = ready.get(timeout=0.5)
        except queue.Empty:
            continue
        try:
            batch_out.send_bytes(packed)  # blocks while the learner has a batch to train on
        except OSError:  # the learner closed its end: training is over
            break
    reader.join()
    for sender in senders:
        sender.join(timeout=10)
    giving_up.set()
    for sender in senders:
        sender.join(timeout=2)
