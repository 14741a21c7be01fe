"""The replay window's position cap (replay_max_positions): Redis (the ADD_GAME script, through the
replay service on real gRPC) and the in-memory ReplayBuffer of `muzero train` evict the oldest
games while the stored positions exceed the cap, keep the same games, leave no orphan keys, and a
Redis written before the stored-positions counter existed gets it counted."""

from __future__ import annotations

import uuid

import numpy as np
import pytest
from service_helpers import add_request, make_game, replay_server

from muzero_core.config import ConfigError, load_config
from muzero_core.replay_buffer import ReplayBuffer, over_window, window_games
from services.replay.replay_store import RedisReplayStore
from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_batch, encode_array

CAPPED = ["min_replay_positions=1", "replay_buffer_size=1000", "replay_max_positions=500"]


def assert_no_orphans(store: RedisReplayStore) -> None:
    """Every game, priority and key entry under the prefix belongs to a game in P:order."""
    order = set(store.game_ids())

    def ids(kind: str) -> set[int]:
        return {int(k.rsplit(b":", 1)[1]) for k in store.client.scan_iter(match=f"{store.prefix}:{kind}:*")}

    assert ids("game") == order
    assert ids("prio") == order
    assert {int(v) for v in store.client.hvals(f"{store.prefix}:keys")} == order


def capped_buffer(max_games: int = 1000, max_positions: int = 500) -> ReplayBuffer:
    return ReplayBuffer(4, 2, max_games, unroll_steps=5, td_steps=10, discount=0.997, alpha=0.5,
                        beta=1.0, max_positions=max_positions)


def test_the_service_keeps_at_most_the_cap_and_still_samples(redis_server) -> None:
    rng = np.random.default_rng(0)
    with replay_server(redis_server.url, CAPPED) as r:
        for i in range(20):  # one push each: every write trims the window
            r.stub.AddGames(add_request(r.fingerprint, [(f"g{i}", make_game(100, float(i), rng))]),
                            timeout=10)
        ids = r.store.game_ids()
        assert len(ids) == 5 and r.store.stored_positions() == 500
        tags = [float(game.observations[0, 0]) for _, game in r.store.load()]
        assert tags == [15.0, 16.0, 17.0, 18.0, 19.0]  # the oldest went
        assert list(r.servicer.buffer.games) == ids and r.servicer.buffer.num_positions == 500
        assert_no_orphans(r.store)
        stats = r.stub.GetStats(pb.StatsRequest(), timeout=5)
        assert (stats.games, stats.positions, stats.positions_added_total) == (5, 500, 2000)
        reply = r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=64),
                                   timeout=10)
        assert reply.ready
        batch = decode_batch(reply.batch)
        assert set(np.unique(batch.observations[:, 0, 0]).tolist()) <= {15.0, 16.0, 17.0, 18.0, 19.0}
        # priorities of evicted positions are dropped, not written back as new keys
        r.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
            fingerprint=r.fingerprint, position_ids=encode_array(np.arange(0, 300, dtype=np.int64)),
            priorities=encode_array(np.ones(300, np.float32))), timeout=10)
        assert_no_orphans(r.store)


def test_a_game_longer_than_the_cap_is_stored_alone(redis_server) -> None:
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1", "replay_max_positions=50"]) as r:
        for i, length in enumerate((30, 100, 20)):
            r.stub.AddGames(add_request(r.fingerprint, [(f"g{i}", make_game(length, float(i), rng))]),
                            timeout=10)
            if length == 100:  # everything older goes, the long game stays
                assert len(r.store.game_ids()) == 1 and r.store.stored_positions() == 100
        assert len(r.store.game_ids()) == 1 and r.store.stored_positions() == 20
        assert r.servicer.buffer.num_positions == 20
        assert_no_orphans(r.store)
    rb = capped_buffer(max_positions=50)
    rb.add_game(make_game(30, 0.0, rng))
    rb.add_game(make_game(100, 1.0, rng))
    assert (rb.num_games, rb.num_positions) == (1, 100)


def test_a_store_without_the_counter_gets_it_counted(redis_server) -> None:
    """Redis written by older code: games, no P:positions. The rebuild counts it, and a write
    with the cap then evicts by the true total."""
    rng = np.random.default_rng(2)
    prefix = f"old-{uuid.uuid4().hex[:8]}"
    store = RedisReplayStore(redis_server.url, prefix, 1000, 4, 2)  # no cap, as before
    try:
        store.add_games([(f"g{i}", make_game(100, float(i), rng), "t", 0) for i in range(8)])
        store.client.delete(f"{prefix}:positions")  # what older code left behind
        assert store.stored_positions() == 800
        assert int(store.client.get(f"{prefix}:positions")) == 800

        store.client.delete(f"{prefix}:positions")  # a first write counts it too
        store.max_positions = 500
        result = store.add_games([("new", make_game(100, 8.0, rng), "t", 0)])[0]
        assert len(result.evicted) == 4 and store.stored_positions() == 500
        assert_no_orphans(store)
    finally:
        store.clear()

    with replay_server(redis_server.url, CAPPED) as r:  # the replay service's rebuild
        r.store.add_games([(f"g{i}", make_game(50, float(i), rng), "t", 0) for i in range(4)])
        r.store.client.delete(f"{r.store.prefix}:positions")
        r.servicer.rebuild()
        assert int(r.store.client.get(f"{r.store.prefix}:positions")) == 200
        assert r.servicer.buffer.num_positions == 200


def test_the_in_memory_buffer_keeps_the_same_games_as_redis(redis_server) -> None:
    """`muzero train`'s ReplayBuffer and the Redis script apply one rule: same games kept."""
    rng = np.random.default_rng(3)
    lengths = rng.integers(1, 200, 60)
    prefix = f"same-{uuid.uuid4().hex[:8]}"
    store = RedisReplayStore(redis_server.url, prefix, 7, 4, 2, max_positions=500)
    rb = capped_buffer(max_games=7, max_positions=500)
    try:
        for i, length in enumerate(lengths):
            game = make_game(int(length), float(i), rng)
            result = store.add_games([(f"g{i}", game, "t", 0)])[0]
            rb.add_game(game, game_id=result.game_id)
            assert list(rb.games) == store.game_ids()
            assert rb.num_positions == store.stored_positions() <= max(500, int(length))
        assert_no_orphans(store)
    finally:
        store.clear()


def test_the_in_memory_buffer_caps_positions() -> None:
    rng = np.random.default_rng(4)
    config = load_config("cartpole", CAPPED)
    rb = ReplayBuffer.from_config(config, 4, 2)
    for i in range(20):
        rb.add_game(make_game(100, float(i), rng))
    assert (rb.num_games, rb.num_positions) == (5, 500)
    assert list(rb.games) == [15, 16, 17, 18, 19]
    batch = rb.sample_batch(64, rng)
    assert set(np.unique(batch.observations[:, 0, 0]).tolist()) <= {15.0, 16.0, 17.0, 18.0, 19.0}
    # no cap: the game window alone, as before
    uncapped = ReplayBuffer.from_config(load_config("cartpole", ["replay_buffer_size=1000"]), 4, 2)
    for i in range(20):
        uncapped.add_game(make_game(100, float(i), rng))
    assert uncapped.num_games == 20


def test_reanalysis_sees_the_window_the_cap_leaves() -> None:
    """Once the cap binds, the oldest game is evicted next: its refresh would hardly be sampled,
    so the pick is not the oldest stamp (a 1000-game window would make it so)."""
    rng = np.random.default_rng(5)
    rb = capped_buffer()
    for i in range(7):
        game = make_game(100, float(i), rng)
        game.training_step = i
        rb.add_game(game)
    assert list(rb.games) == [2, 3, 4, 5, 6]
    assert window_games(1000, 500, rb.num_games, rb.num_positions) == 5
    picked = rb.pick_for_reanalysis(training_step=10)
    assert picked is not None and picked[0] != 2
    oldest = rb.pick_for_reanalysis(training_step=10, window=1000)
    assert oldest is not None and oldest[0] == 2


def test_the_rule() -> None:
    assert not over_window(1, 10**6, 1000, 500)  # the last game stays, however long
    assert over_window(2, 501, 1000, 500) and not over_window(2, 500, 1000, 500)
    assert over_window(1001, 10, 1000, 0) and not over_window(5, 10**6, 1000, 0)


def test_the_key_is_checked() -> None:
    with pytest.raises(ConfigError, match="replay_max_positions"):
        load_config("cartpole", ["replay_max_positions=-1"])
    with pytest.raises(ConfigError, match="min_replay_positions"):
        load_config("cartpole", ["replay_max_positions=500", "min_replay_positions=1000"])
    assert load_config("cartpole").replay_max_positions == 0
