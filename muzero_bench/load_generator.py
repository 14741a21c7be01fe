"""Load for `muzero bench services`, in processes of its own: simulated actors pushing real
recorded games, a learner-like sampler, weights followers. Each worker reports one dict.

The actors are cheap on purpose, so that the bench measures the replay and not them: every
request is pre-encoded bytes (the fingerprint field, then a game with a fresh 32-hex key spliced
in front of its pre-serialised fields; protobuf takes fields in any order) sent through a
bytes-in channel method, so no message is built or serialised per call."""

from __future__ import annotations

import threading
import time
import uuid
from dataclasses import dataclass
from typing import Any

import grpc
import numpy as np

from services.shards.replay_shards import NotDrawn, ShardedSampler
from services.shards.shard_assignment import replay_addresses
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import decode_batch, decode_weights, encode_array

ADD_GAMES = "/muzero.v1.Replay/AddGames"
GAME_FIELD, FINGERPRINT_FIELD, KEY_FIELD = 2, 1, 1
KEY_LENGTH = 32


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        byte, n = n & 0x7F, n >> 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _length_delimited(field: int, payload: bytes) -> bytes:
    return _varint(field << 3 | 2) + _varint(len(payload)) + payload


def request_parts(fingerprint: pb.ConfigFingerprint, game: pb.Game) -> tuple[bytes, bytes]:
    """(the request's bytes before the game field, the game's bytes after its key)."""
    rest = pb.Game()
    rest.CopyFrom(game)
    rest.ClearField("game_key")
    return _length_delimited(FINGERPRINT_FIELD, fingerprint.SerializeToString()), rest.SerializeToString()


def add_games_request(head: bytes, game_rests: list[bytes], keys: list[bytes]) -> bytes:
    """One AddGames request of these games (a repeated field is its elements one after another)."""
    return head + b"".join(_length_delimited(GAME_FIELD, _length_delimited(KEY_FIELD, key) + rest)
                           for rest, key in zip(game_rests, keys, strict=True))


def own_channel(address: str) -> grpc.Channel:
    """A channel with its own TCP connection (channels with equal arguments share one otherwise)."""
    return grpc.insecure_channel(address, options=[("grpc.use_local_subchannel_pool", 1),
                                                   ("grpc.max_send_message_length", 64 << 20),
                                                   ("grpc.max_receive_message_length", 64 << 20)])


@dataclass(frozen=True)
class StartGate:
    """Every worker connects first, then all start together (process start-up, torch's import,
    takes seconds and differs between processes)."""
    ready: Any  # multiprocessing Value("i"): connections ready
    go: Any  # multiprocessing Event: set once all are

    def arrive_and_wait(self, timeout: float = 300.0) -> float:
        with self.ready.get_lock():
            self.ready.value += 1
        if not self.go.wait(timeout):
            raise TimeoutError("the bench never said go")
        return time.monotonic()


@dataclass(frozen=True)
class ActorLoad:
    address: str  # host:port of replay, or its shards comma-separated: actor k pushes to shard
    # (first_actor + k) mod shards
    fingerprint: bytes  # serialised pb.ConfigFingerprint
    games: list[bytes]  # serialised pb.Game, recorded
    actors: int  # simulated actors (one connection each) in this process
    games_per_s: float  # per actor; 0: as fast as acknowledged
    gate: StartGate  # one arrival per simulated actor
    seconds: float
    first_actor: int = 0  # of this process's actors, over all processes
    games_per_call: int = 1  # games in one AddGames (an actor sends those waiting together)


def run_actors(load: ActorLoad) -> dict:
    """Each simulated actor pushes `games_per_call` games per request; returns what replay
    acknowledged."""
    fingerprint = pb.ConfigFingerprint.FromString(load.fingerprint)
    messages = [pb.Game.FromString(g) for g in load.games]
    parts = [request_parts(fingerprint, m) for m in messages]
    lengths = [len(m.actions.data) // 8 for m in messages]  # int64 actions
    results: list[dict] = []
    lock = threading.Lock()

    shards = replay_addresses(load.address)

    def actor(index: int) -> None:
        channel = own_channel(shards[(load.first_actor + index) % len(shards)])
        call = channel.unary_unary(ADD_GAMES, request_serializer=None,
                                   response_deserializer=pb.AddGamesResponse.FromString)
        grpc.channel_ready_future(channel).result(timeout=30)
        acked = positions = duplicates = errors = 0
        latencies = []
        i = index
        start = load.gate.arrive_and_wait()
        end = start + load.seconds
        # rate-limited actors spread over one period, as actors finishing games at random would be
        next_send = start + (index / load.actors) / load.games_per_s if load.games_per_s else start
        while True:
            now = time.monotonic()
            if now >= end:
                break
            if load.games_per_s:
                if now < next_send:
                    time.sleep(min(next_send - now, end - now))
                    continue
                next_send += 1.0 / load.games_per_s
            picked = [(i + j) % len(parts) for j in range(load.games_per_call)]
            request = add_games_request(parts[0][0], [parts[k][1] for k in picked],
                                        [uuid.uuid4().hex.encode() for _ in picked])
            sent = time.monotonic()
            try:
                reply = call(request, timeout=30)
            except grpc.RpcError:
                errors += 1
                continue
            latencies.append(time.monotonic() - sent)
            if time.monotonic() <= end:  # acknowledged inside the window
                acked += reply.stored
                duplicates += reply.duplicates
                # games stored of those sent (all of them, unless some were duplicates)
                positions += sum(lengths[k] for k in picked) * reply.stored // len(picked)
            i += load.games_per_call
        channel.close()
        with lock:
            results.append({"acked": acked, "positions": positions, "duplicates": duplicates,
                            "errors": errors, "latencies": latencies})

    threads = [threading.Thread(target=actor, args=(k,), daemon=True) for k in range(load.actors)]
    for t in threads:
        t.start()
    load.gate.go.wait()
    cpu0 = time.process_time()
    for t in threads:
        t.join()
    cpu_s = time.process_time() - cpu0
    latencies = [x for r in results for x in r["latencies"]]
    return {"acked_games": sum(r["acked"] for r in results),
            "acked_positions": sum(r["positions"] for r in results),
            "duplicates": sum(r["duplicates"] for r in results), "errors": sum(r["errors"] for r in results),
            "latencies_s": latencies, "cpu_s": cpu_s}


@dataclass(frozen=True)
class SamplerLoad:
    address: str  # replay, or its shards comma-separated: sampled across them as the learner does
    fingerprint: bytes
    batch_size: int
    gate: StartGate
    seconds: float
    update_priorities: bool = True  # as the learner does after each step
    decode: bool = True  # time decoding the batch into arrays, as the learner does
    seed: int = 0  # of the priorities it sends back (samplers side by side differ)


def run_sampler(load: SamplerLoad) -> dict:
    """SampleBatch as fast as answered (and UpdatePriorities for each batch), timing each part."""
    if len(replay_addresses(load.address)) > 1:
        return _run_sharded_sampler(load)
    fingerprint = pb.ConfigFingerprint.FromString(load.fingerprint)
    channel = own_channel(load.address)
    sample = channel.unary_unary("/muzero.v1.Replay/SampleBatch",
                                 request_serializer=pb.SampleBatchRequest.SerializeToString,
                                 response_deserializer=pb.SampleBatchResponse.FromString)
    update = channel.unary_unary("/muzero.v1.Replay/UpdatePriorities",
                                 request_serializer=pb.UpdatePrioritiesRequest.SerializeToString,
                                 response_deserializer=pb.UpdatePrioritiesResponse.FromString)
    grpc.channel_ready_future(channel).result(timeout=30)
    request = pb.SampleBatchRequest(fingerprint=fingerprint, batch_size=load.batch_size, max_wait_s=1.0)
    rng = np.random.default_rng(load.seed)
    sample_s, decode_s, update_s = [], [], []
    batches = not_ready = 0
    end = load.gate.arrive_and_wait() + load.seconds
    cpu0 = time.process_time()
    while time.monotonic() < end:
        t0 = time.monotonic()
        reply = sample(request, timeout=30)
        t1 = time.monotonic()
        if not reply.ready:
            not_ready += 1
            continue
        sample_s.append(t1 - t0)
        batch = decode_batch(reply.batch) if load.decode else None
        t2 = time.monotonic()
        decode_s.append(t2 - t1)
        if load.update_priorities and batch is not None:
            priorities = rng.uniform(0.1, 2.0, len(batch.position_ids)).astype(np.float32)
            update(pb.UpdatePrioritiesRequest(fingerprint=fingerprint,
                                              position_ids=encode_array(batch.position_ids),
                                              priorities=encode_array(priorities)), timeout=30)
            update_s.append(time.monotonic() - t2)
        batches += 1
    channel.close()
    return {"batches": batches, "not_ready": not_ready, "sample_s": sample_s, "decode_s": decode_s,
            "update_s": update_s, "cpu_s": time.process_time() - cpu0}


def _run_sharded_sampler(load: SamplerLoad) -> dict:
    """The learner's own sampler across shards (its calls to the shards run in parallel); the
    sample time includes decoding, and priorities go back to each row's shard."""
    fingerprint = pb.ConfigFingerprint.FromString(load.fingerprint)
    channels = [own_channel(a) for a in replay_addresses(load.address)]
    for channel in channels:
        grpc.channel_ready_future(channel).result(timeout=30)
    stubs = [pb_grpc.ReplayStub(c) for c in channels]
    sampler = ShardedSampler(stubs, fingerprint, load.batch_size, beta=1.0, seed=load.seed)
    rng = np.random.default_rng(load.seed)
    sample_s, update_s = [], []
    batches = not_ready = 0
    end = load.gate.arrive_and_wait() + load.seconds
    cpu0 = time.process_time()
    while time.monotonic() < end:
        t0 = time.monotonic()
        drawn = sampler.sample(1.0)
        t1 = time.monotonic()
        if isinstance(drawn, NotDrawn):
            not_ready += 1
            continue
        sample_s.append(t1 - t0)
        if load.update_priorities:
            priorities = rng.uniform(0.1, 2.0, len(drawn.shards)).astype(np.float32)
            calls = [stubs[s].UpdatePriorities.future(pb.UpdatePrioritiesRequest(
                fingerprint=fingerprint, position_ids=encode_array(ids), priorities=encode_array(values)),
                timeout=30) for s, ids, values in drawn.priorities_by_shard(priorities)]
            for call in calls:
                call.result()
            update_s.append(time.monotonic() - t1)
        batches += 1
    for channel in channels:
        channel.close()
    return {"batches": batches, "not_ready": not_ready, "sample_s": sample_s, "decode_s": [],
            "update_s": update_s, "cpu_s": time.process_time() - cpu0,
            "rows_per_shard": sampler.rows_drawn.tolist()}


@dataclass(frozen=True)
class FollowerLoad:
    address: str
    fingerprint: bytes
    layout: dict[str, tuple[int, ...]]  # NetworkShape.parameter_layout(): what to decode into
    gate: StartGate
    seconds: float


def run_follower(load: FollowerLoad) -> dict:
    """Watches the weights stream as an actor does and notes when each version arrived (decoded)."""
    fingerprint = pb.ConfigFingerprint.FromString(load.fingerprint)
    channel = own_channel(load.address)
    watch = channel.unary_stream("/muzero.v1.Parameters/WatchWeights",
                                 request_serializer=pb.GetWeightsRequest.SerializeToString,
                                 response_deserializer=pb.WeightsResponse.FromString)
    arrivals: dict[int, float] = {}
    grpc.channel_ready_future(channel).result(timeout=30)
    load.gate.arrive_and_wait()
    stream = watch(pb.GetWeightsRequest(fingerprint=fingerprint, since_version=0), timeout=load.seconds)
    try:
        for reply in stream:
            decode_weights(reply.tensors, load.layout)
            arrivals[int(reply.version)] = time.monotonic()
    except grpc.RpcError as exc:
        if exc.code() != grpc.StatusCode.DEADLINE_EXCEEDED:
            raise
    channel.close()
    return {"arrivals": arrivals}
