"""The learner's calls are served while many actors push (issue 32): no starvation, priority order
intact, nothing acknowledged lost or stored twice. Behaviour only: what the sampler got and what
Redis holds, never how long anything took."""

from __future__ import annotations

import threading
import uuid
from concurrent import futures

import grpc
import numpy as np
from prometheus_client import CollectorRegistry
from service_helpers import add_request, make_game, replay_server, wait_for

from muzero_core.config import load_config
from services.replay.priority_pool import REPLAY_FIRST, SplitThreadPool, call_method
from services.replay.replay_service import INDEX_CHUNK, ReplayServicer
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import Security, ServiceRuntime
from services.runtime.metrics import ReplayMetrics
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import decode_batch, encode_array
from services.wire.fingerprint import make_fingerprint

WRITERS = 64
GAMES_PER_WRITER = 6
SHARED_WORKERS = 4  # far fewer threads than writers: every one of them is held by an AddGames


def _serve(redis_url: str, pool: futures.Executor):
    config = load_config("cartpole", ["min_replay_positions=1", "priority_alpha=1",
                                      "replay_buffer_size=100000"])
    fingerprint = make_fingerprint(config, 4, 2)
    store = RedisReplayStore(redis_url, f"test-{uuid.uuid4().hex[:8]}", config.replay_buffer_size, 4, 2)
    servicer = ReplayServicer(config, fingerprint, store, ReplayMetrics(CollectorRegistry()))
    servicer.rebuild()
    server = grpc.server(pool)
    pb_grpc.add_ReplayServicer_to_server(servicer, server)
    port = server.add_insecure_port("127.0.0.1:0")
    server.start()
    return server, port, servicer, store, fingerprint


def test_the_learners_methods_get_threads_of_their_own() -> None:
    class Details:
        def __init__(self, method: bytes) -> None:
            self.method = method

    class Event:
        def __init__(self, method: bytes) -> None:
            self.call_details = Details(method)

    assert call_method((None, Event(b"/muzero.v1.Replay/SampleBatch"))) == "/muzero.v1.Replay/SampleBatch"
    assert call_method((1, 2)) is None
    pool = SplitThreadPool(1, first_workers=1)
    try:
        release = threading.Event()
        held = pool.submit(lambda event: release.wait(10), Event(b"/muzero.v1.Replay/AddGames"))
        # the only shared thread is held: a SampleBatch still runs, an AddGames waits
        sampled = pool.submit(lambda event: "sampled", Event(b"/muzero.v1.Replay/SampleBatch"))
        queued = pool.submit(lambda event: "added", Event(b"/muzero.v1.Replay/AddGames"))
        assert sampled.result(10) == "sampled"
        assert not queued.done()
        release.set()
        assert held.result(10) and queued.result(10) == "added"
        assert pool.routed_first == 1
    finally:
        pool.shutdown()


def test_a_sampler_is_served_while_64_writers_push_in_priority_order(redis_server) -> None:
    rng = np.random.default_rng(7)
    pool = SplitThreadPool(SHARED_WORKERS, REPLAY_FIRST, first_workers=2)
    server, port, servicer, store, fp = _serve(redis_server.url, pool)
    channels = [grpc.insecure_channel(f"127.0.0.1:{port}", options=[("grpc.use_local_subchannel_pool", 1)])
                for _ in range(9)]
    try:
        stubs = [pb_grpc.ReplayStub(c) for c in channels]
        sampler = stubs[-1]
        # a game whose positions hold nearly all of the priority mass (alpha = 1)
        heavy = make_game(10, -1.0, rng)
        assert sampler.AddGames(add_request(fp, [("heavy", heavy)]), timeout=30).stored == 1
        heavy_ids = np.arange(servicer.buffer.head_id, servicer.buffer.head_id + 10)
        sampler.UpdatePriorities(pb.UpdatePrioritiesRequest(
            fingerprint=fp, position_ids=encode_array(heavy_ids),
            priorities=encode_array(np.full(10, 1e6, np.float32))), timeout=30)

        acknowledged: list[int] = []
        keys_lock = threading.Lock()
        done = threading.Event()

        # built before the pushes: the writers share this process's GIL with the server
        requests = [[add_request(fp, [(f"w{k}-{g}", make_game(10, float(k * 100 + g), rng))])
                     for g in range(GAMES_PER_WRITER)] for k in range(WRITERS)]

        def writer(k: int) -> None:
            stub = stubs[k % 8]
            for request in requests[k]:
                reply = stub.AddGames(request, timeout=60)
                with keys_lock:
                    acknowledged.append(reply.stored)

        threads = [threading.Thread(target=writer, args=(k,)) for k in range(WRITERS)]
        for t in threads:
            t.start()
        watcher = threading.Thread(target=lambda: ([t.join() for t in threads], done.set()))
        watcher.start()
        served_at: list[int] = []  # games acknowledged when each batch came back
        heavy_rows = rows = 0
        mixed = ordered = 0  # batches with both kinds of rows; those where the rarer weigh more
        while not done.is_set() and len(served_at) < 10_000:
            reply = sampler.SampleBatch(pb.SampleBatchRequest(fingerprint=fp, batch_size=64, max_wait_s=0),
                                        timeout=60)
            assert reply.ready
            with keys_lock:
                served_at.append(sum(acknowledged))
            batch = decode_batch(reply.batch)
            is_heavy = np.isin(batch.position_ids, heavy_ids)
            heavy_rows += int(is_heavy.sum())
            rows += len(is_heavy)
            if is_heavy.any() and not is_heavy.all():  # weights are scaled per batch
                mixed += 1
                ordered += int(batch.weights[is_heavy].max() < batch.weights[~is_heavy].min())
        watcher.join()
        total = WRITERS * GAMES_PER_WRITER
        during = [n for n in served_at if n < total]
        # served all along the pushes, not after them: with its calls queued behind every
        # writer's (one FIFO pool), about WRITERS - SHARED_WORKERS games would go in per batch
        assert len(during) >= 10, served_at[:20]
        assert total / len(during) < (WRITERS - SHARED_WORKERS) / 2, (len(during), total)
        # priority order under load: the heavy game's 10 positions hold > 99% of the mass
        assert heavy_rows / rows > 0.95, (heavy_rows, rows)
        assert mixed and ordered == mixed  # (N P)^-beta: the rarer a row, the larger its weight
        # nothing acknowledged lost or stored twice
        assert sum(acknowledged) == total and len(acknowledged) == total
        stored = store.game_ids()
        assert len(stored) == len(set(stored)) == total + 1 == servicer.buffer.num_games
        assert len({game.observations[0, 0] for _, game in store.load()}) == total + 1
    finally:
        for c in channels:
            c.close()
        server.stop(0.5)
        pool.shutdown(wait=False)
        store.clear()


def test_the_replay_services_runtime_routes_the_learners_calls_to_their_threads(redis_server) -> None:
    """Through the service's own server (its interceptor, token check and limits, as `muzero
    serve replay` builds it), SampleBatch reaches the pool's own threads."""
    config = load_config("cartpole", ["min_replay_positions=1"])
    fingerprint = make_fingerprint(config, 4, 2)
    store = RedisReplayStore(redis_server.url, f"test-{uuid.uuid4().hex[:8]}",
                             config.replay_buffer_size, 4, 2)
    servicer = ReplayServicer(config, fingerprint, store, ReplayMetrics(CollectorRegistry()))
    servicer.rebuild()
    pool = SplitThreadPool(4, first_workers=1)
    runtime = ServiceRuntime("replay", "127.0.0.1", 0, None, Security(token="t0k"), 8 << 20,
                             executor=pool)
    pb_grpc.add_ReplayServicer_to_server(servicer, runtime.server)
    runtime.start(["muzero.v1.Replay"])
    channel = grpc.insecure_channel(f"127.0.0.1:{runtime.port}")
    try:
        stub = pb_grpc.ReplayStub(channel)
        meta = [("authorization", "Bearer t0k")]
        rng = np.random.default_rng(1)
        assert stub.AddGames(add_request(fingerprint, [("g", make_game(10, 1.0, rng))]), timeout=30,
                             metadata=meta).stored == 1
        assert pool.routed_first == 0
        reply = stub.SampleBatch(pb.SampleBatchRequest(fingerprint=fingerprint, batch_size=4),
                                 timeout=30, metadata=meta)
        assert reply.batch.position_ids.data
        assert pool.routed_first == 1
    finally:
        channel.close()
        runtime.stop(0)


def test_a_waiting_sampler_goes_between_the_index_writes_of_a_large_group(redis_server) -> None:
    """Sampling first: a group commit of 64 games indexes them INDEX_CHUNK at a time, and a
    SampleBatch waiting for the index lock is served after the first chunk, not after all 64."""
    rng = np.random.default_rng(5)
    with replay_server(redis_server.url, ["min_replay_positions=1", "replay_buffer_size=1000"]) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("first", make_game(20, 0.0, rng))]), timeout=10)
        buffer = r.servicer.buffer
        add_game, sample_batch = buffer.add_game, buffer.sample_batch
        indexed: list[int] = []
        sampled_after: list[int] = []
        samplers: list[threading.Thread] = []

        def sample() -> None:
            r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=8), timeout=30)

        def counted_add(*args, **kwargs):
            indexed.append(1)
            if len(indexed) == 1:  # the group's first game: a sampler arrives and waits
                samplers.append(threading.Thread(target=sample))
                samplers[0].start()
                wait_for(lambda: r.servicer.samplers_waiting == 1, 20, "the sampler waiting for the index")
            return add_game(*args, **kwargs)

        def noted_sample(*args, **kwargs):
            sampled_after.append(len(indexed))
            return sample_batch(*args, **kwargs)

        buffer.add_game, buffer.sample_batch = counted_add, noted_sample
        games = [(f"g{i}", make_game(10, float(i), rng)) for i in range(64)]
        reply = r.stub.AddGames(add_request(r.fingerprint, games), timeout=30)
        samplers[0].join(30)
        assert reply.stored == 64 and len(indexed) == 64
        assert sampled_after == [INDEX_CHUNK], sampled_after
