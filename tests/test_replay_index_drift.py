"""Issue 35, findings 4, 8 and 9: the replay's in-memory index against Redis. An index that
disagrees with Redis is reloaded; positions of an older index (before a restart or a reload)
take no priorities; an order-list entry that is no game id is skipped and counted. Real
redis-servers, real gRPC and, where the service's own loop matters, `muzero serve replay`."""

from __future__ import annotations

import contextlib
import uuid
from collections.abc import Iterator

import numpy as np
import pytest
from service_helpers import (
    NO_SECURITY,
    TINY,
    ReplayUnderTest,
    add_request,
    make_game,
    metric,
    replay_server,
    start_service,
    wait_for,
)

from muzero_core.config import load_config
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import connect
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import decode_batch, encode_array
from services.wire.fingerprint import make_fingerprint

OVERRIDES = ("min_replay_positions=1", "replay_buffer_size=3")


@contextlib.contextmanager
def replay_on(redis_url: str, prefix: str,
              overrides: tuple[str, ...] = OVERRIDES) -> Iterator[ReplayUnderTest]:
    """A replay servicer on real gRPC over loopback, on `prefix` (one process's life: a second
    one on the same prefix is a restarted replay)."""
    with replay_server(redis_url, list(overrides), prefix=prefix, as_served=True) as served:
        yield served


def _writer(redis_url: str, prefix: str, max_games: int = 3) -> RedisReplayStore:
    """Another writer on the prefix (a second replay, a script): what the index did not see."""
    return RedisReplayStore(redis_url, prefix, max_games, 4, 2)


def _sample(r: ReplayUnderTest, size: int = 64):
    reply = r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=size), timeout=10)
    assert reply.ready, reply.reason
    return decode_batch(reply.batch)


def _stored_priorities(store: RedisReplayStore) -> dict[float, np.ndarray]:
    """Each stored game's priorities in Redis, by its tag (observations[0, 0])."""
    return {float(g.observations[0, 0]): g.priorities for _, g in store.load()}


# finding 4 -------------------------------------------------------------------------------------

def test_an_index_that_follows_its_own_writes_is_not_reloaded(redis_server) -> None:
    """Writes, duplicates and evictions (a window of 3 games) keep the index's view of Redis
    right: the health loop's check reloads nothing."""
    rng = np.random.default_rng(0)
    with replay_on(redis_server.url, f"drift-{uuid.uuid4().hex[:8]}") as r:
        for i in range(6):
            games = [(f"g{i}", make_game(5, float(i), rng)), (f"g{i - 1}", make_game(5, float(i), rng))]
            r.stub.AddGames(add_request(r.fingerprint, games[: 1 if i == 0 else 2]), timeout=10)
            assert not r.servicer.check_index()
        assert r.servicer.metrics.index_drift._value.get() == 0
        r.store.clear()


def test_an_index_behind_redis_is_reloaded(redis_server) -> None:
    """Another writer on the prefix, then games deleted by hand: each time the check finds the
    difference and the index is Redis' again."""
    rng = np.random.default_rng(1)
    prefix = f"drift-{uuid.uuid4().hex[:8]}"
    with replay_on(redis_server.url, prefix, ("min_replay_positions=1",)) as r:
        games = [(f"g{i}", make_game(5, float(i), rng)) for i in range(3)]
        r.stub.AddGames(add_request(r.fingerprint, games), timeout=10)
        _writer(redis_server.url, prefix, 1000).add_games([("other", make_game(7, 9.0, rng), "x", 0)])
        assert r.servicer.buffer.num_games == 3
        assert r.servicer.check_index()
        assert list(r.servicer.buffer.games) == r.store.game_ids() and r.servicer.buffer.num_positions == 22
        client = redis_server.client()
        oldest = int(client.lpop(f"{prefix}:order"))  # by hand: the oldest game gone
        client.delete(f"{prefix}:game:{oldest}", f"{prefix}:prio:{oldest}")
        assert r.servicer.check_index()
        assert oldest not in r.servicer.buffer.games and r.servicer.buffer.num_games == 3
        assert not r.servicer.check_index()
        assert r.servicer.metrics.index_drift._value.get() == 2
        r.store.clear()


# finding 8 -------------------------------------------------------------------------------------

def test_priorities_for_a_batch_from_before_a_restart_land_nowhere(redis_server) -> None:
    """A batch sampled, the replay restarts, a game was evicted meanwhile (another writer): the
    old batch's position ids name no position of the new index, so its priorities are dropped
    (they used to land on the games that moved into those ids); a new batch's land right."""
    rng = np.random.default_rng(2)
    prefix = f"epoch-{uuid.uuid4().hex[:8]}"
    with replay_on(redis_server.url, prefix) as r:
        games = [(f"g{i}", make_game(8, float(i), rng)) for i in range(3)]
        r.stub.AddGames(add_request(r.fingerprint, games), timeout=10)
        old_ids = _sample(r).position_ids
    _writer(redis_server.url, prefix).add_games([("g3", make_game(8, 3.0, rng), "x", 0)])  # g0 goes
    before = _stored_priorities(_writer(redis_server.url, prefix))
    with replay_on(redis_server.url, prefix) as r:
        reply = r.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
            fingerprint=r.fingerprint, position_ids=encode_array(old_ids),
            priorities=encode_array(np.full(len(old_ids), 1000.0, np.float32))), timeout=10)
        assert reply.updated == 0
        after = _stored_priorities(r.store)
        assert after.keys() == {1.0, 2.0, 3.0}
        for tag, priorities in after.items():
            np.testing.assert_array_equal(priorities, before[tag])
        assert r.servicer.metrics.stale_priorities._value.get() == len(old_ids)
        # a batch of this index: each row's priority lands on the position it was drawn from
        batch = _sample(r, 16)
        values = np.arange(1, 17, dtype=np.float32) * 10
        r.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
            fingerprint=r.fingerprint, position_ids=encode_array(batch.position_ids),
            priorities=encode_array(values)), timeout=10)
        stored = _stored_priorities(r.store)
        for row, value in zip(range(16), values):
            tag, t = batch.observations[row, 0, 0], int(batch.observations[row, 0, 1])
            rows = (batch.observations[:, 0, 0] == tag) & (batch.observations[:, 0, 1] == t)
            if row == np.flatnonzero(rows)[-1]:  # drawn twice: the last value stays
                assert stored[float(tag)][t] == value
        r.store.clear()


# finding 9: a bad entry in the order list ------------------------------------------------------

def test_an_order_entry_that_is_no_game_id_is_skipped_and_counted(redis_server) -> None:
    rng = np.random.default_rng(3)
    prefix = f"order-{uuid.uuid4().hex[:8]}"
    writer = _writer(redis_server.url, prefix, 1000)
    writer.add_games([("a", make_game(5, 0.0, rng), "x", 0)])
    redis_server.client().rpush(f"{prefix}:order", b"not-an-id")
    writer.add_games([("b", make_game(5, 1.0, rng), "x", 0)])
    with replay_on(redis_server.url, prefix, ("min_replay_positions=1",)) as r:
        assert r.servicer.buffer.num_games == 2
        assert r.servicer.metrics.bad_order_entries._value.get() == 1
        assert not r.servicer.check_index()
        r.servicer.rebuild()  # counted once per entry, not once per load
        assert r.servicer.metrics.bad_order_entries._value.get() == 1
        r.stub.AddGames(add_request(r.fingerprint, [("c", make_game(5, 2.0, rng))]), timeout=10)
        assert r.servicer.buffer.num_games == 3 and not r.servicer.check_index()
        r.store.clear()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_the_service_starts_past_a_bad_order_entry_and_follows_another_writer(tmp_path, redis_server) -> None:
    """`muzero serve replay` on a prefix whose order list holds a bad entry starts (it exited 1
    at every start) and counts it; games another writer adds appear in its index by themselves
    (the 2 s health loop's check)."""
    rng = np.random.default_rng(4)
    prefix = f"svc-{uuid.uuid4().hex[:8]}"
    writer = _writer(redis_server.url, prefix, 1000)
    writer.add_games([("a", make_game(20, 0.0, rng), "x", 0)])
    redis_server.client().rpush(f"{prefix}:order", b"garbage")
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix)
    try:
        replay.wait_serving()
        assert metric(replay.metrics(), "muzero_replay_bad_order_entries_total") == 1
        channel = connect(f"127.0.0.1:{replay.grpc_port}", NO_SECURITY, 64 << 20)
        stub = pb_grpc.ReplayStub(channel)
        fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
        stub.AddGames(add_request(fingerprint, [("b", make_game(20, 1.0, rng))]), timeout=10)
        writer.add_games([("c", make_game(20, 2.0, rng), "x", 0), ("d", make_game(20, 3.0, rng), "x", 0)])
        wait_for(lambda: stub.GetStats(pb.StatsRequest(), timeout=5).games == 4, 10,
                 "the index to take the other writer's games", problem=lambda: replay.log()[-2000:])
        assert "the index disagrees with Redis" in replay.log()
        channel.close()
    finally:
        replay.terminate()
        writer.clear()
