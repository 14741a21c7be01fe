"""The replay service over real gRPC and real Redis: prioritised sampling frequencies, waiting
below the minimum size, the samples-per-insert window, and concurrent writers and samplers."""

from __future__ import annotations

import threading
import time

import grpc
import numpy as np
import pytest
from service_helpers import add_request, make_game, replay_server

from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_batch, encode_array


def sample(r, size: int, wait: float = 0.0) -> pb.SampleBatchResponse:
    return r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=size,
                                                    max_wait_s=wait), timeout=30)


def test_games_land_in_redis_and_the_index(redis_server) -> None:
    rng = np.random.default_rng(0)
    with replay_server(redis_server.url, ["min_replay_positions=1"]) as r:
        games = [(f"g{i}", make_game(5 + i, float(i), rng)) for i in range(3)]
        reply = r.stub.AddGames(add_request(r.fingerprint, games), timeout=10)
        assert (reply.stored, reply.duplicates) == (3, 0)
        again = r.stub.AddGames(add_request(r.fingerprint, games[:1]), timeout=10)
        assert (again.stored, again.duplicates) == (0, 1)  # a retried push stores nothing twice
        stored = dict(r.store.load())
        assert len(stored) == 3
        for (_, game), back in zip(games, stored.values()):
            np.testing.assert_array_equal(back.observations, game.observations)
            np.testing.assert_array_equal(back.policies, game.policies)
        stats = r.stub.GetStats(pb.StatsRequest(), timeout=5)
        assert (stats.games, stats.positions) == (3, 5 + 6 + 7)


def test_a_redis_that_forgot_the_write_script_stores_each_game_once(redis_server) -> None:
    """Games are written with EVALSHA; a restarted Redis has no scripts: the group is resent."""
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1"]) as r:
        first = [(f"a{i}", make_game(4, float(i), rng)) for i in range(2)]
        assert r.stub.AddGames(add_request(r.fingerprint, first), timeout=10).stored == 2
        redis_server.client().script_flush()
        later = [(f"b{i}", make_game(4, 10.0 + i, rng)) for i in range(3)]
        reply = r.stub.AddGames(add_request(r.fingerprint, later + first[:1]), timeout=10)
        assert (reply.stored, reply.duplicates) == (3, 1)
        assert len(r.store.game_ids()) == 5 and r.stub.GetStats(pb.StatsRequest(), timeout=5).games == 5


def test_sampled_frequencies_match_the_priorities(redis_server) -> None:
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1", "priority_alpha=0.5"]) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("only", make_game(8, 0.0, rng))]), timeout=10)
        ids = np.arange(r.servicer.buffer.head_id, r.servicer.buffer.head_id + 8)  # its positions
        raw = np.array([1.0, 4.0, 9.0, 16.0, 0.25, 1.0, 2.25, 36.0], np.float32)
        r.stub.UpdatePriorities(pb.UpdatePrioritiesRequest(
            fingerprint=r.fingerprint, position_ids=encode_array(ids), priorities=encode_array(raw)),
            timeout=10)
        counts = np.zeros(8)
        n = 0
        while n < 100_000:
            batch = decode_batch(sample(r, 4096).batch)
            np.add.at(counts, batch.position_ids - ids[0], 1)
            n += 4096
        expected = np.sqrt(raw + 1e-6) / np.sqrt(raw + 1e-6).sum()
        chi2 = float(((counts - n * expected) ** 2 / (n * expected)).sum())
        # the 1 - 1e-6 quantile at 7 degrees of freedom: the replay's seed differs per run (its
        # prefix), so a 99.9% bound failed one CI run in a thousand (chi2 26.2 once)
        assert chi2 < 40.5, (chi2, counts / n, expected)
        # and the priorities are durable: Redis holds them for a restarted replay
        stored = next(iter(r.store.load()))[1].priorities
        np.testing.assert_allclose(stored, raw)


def test_sampling_waits_below_the_minimum_size(redis_server) -> None:
    rng = np.random.default_rng(2)
    with replay_server(redis_server.url, ["min_replay_positions=50"]) as r:
        started = time.monotonic()
        held = sample(r, 8, wait=0.4)
        assert not held.ready and "below the minimum 50" in held.reason
        assert time.monotonic() - started >= 0.35
        r.stub.AddGames(add_request(r.fingerprint, [("a", make_game(30, 0.0, rng))]), timeout=10)
        assert not sample(r, 8).ready
        result: list[pb.SampleBatchResponse] = []
        waiter = threading.Thread(target=lambda: result.append(sample(r, 8, wait=10)))
        waiter.start()
        time.sleep(0.3)
        assert waiter.is_alive()  # still held back
        r.stub.AddGames(add_request(r.fingerprint, [("b", make_game(30, 1.0, rng))]), timeout=10)
        waiter.join(5)
        assert result and result[0].ready  # released by the insert, well before its deadline


def test_ratio_window_holds_back_the_side_ahead_and_releases_it(redis_server) -> None:
    """ratio 0.1, slack 5: a batch may be sampled while sampled + 1 <= 0.1 inserted + 5, games
    may be inserted while 0.1 inserted <= sampled + 5 (and always below the minimum size)."""
    rng = np.random.default_rng(3)
    # batches of the config's size (a shard asked for part of one counts that part)
    settings = ["min_replay_positions=10", "train_steps_per_env_step=0.1", "rate_limit_slack=5",
                "batch_size=4"]
    with replay_server(redis_server.url, settings, insert_wait_s=10) as r:
        def push(key: str, length: int) -> pb.AddGamesResponse:
            return r.stub.AddGames(add_request(r.fingerprint, [(key, make_game(length, 0.0, rng))]),
                                   timeout=30)
        push("g0", 100)
        for _ in range(15):  # 0.1 * 100 + 5 = 15 batches
            assert sample(r, 4).ready
        held = sample(r, 4, wait=0.2)
        assert not held.ready and "learner ahead" in held.reason  # the learner waits ...
        push("g1", 100)  # ... until more games come in
        assert sample(r, 4, wait=1).ready
        push("g2", 50)  # 0.1 * 200 <= 16 + 5: still allowed; now 0.1 * 250 = 25 > 21
        result: list = []
        writer = threading.Thread(target=lambda: result.append(push("g3", 50)))
        writer.start()
        time.sleep(0.5)
        assert writer.is_alive() and not result  # the actors wait ...
        for _ in range(4):  # ... until the learner has sampled 20 batches: 25 <= 20 + 5
            assert sample(r, 4).ready
        writer.join(5)
        assert result and result[0].stored == 1
        assert r.stub.GetStats(pb.StatsRequest(), timeout=5).samples_per_insert == pytest.approx(20 / 300)


def test_a_held_back_insert_times_out_with_resource_exhausted(redis_server) -> None:
    rng = np.random.default_rng(4)
    settings = ["min_replay_positions=1", "train_steps_per_env_step=1.0", "rate_limit_slack=0"]
    with replay_server(redis_server.url, settings, insert_wait_s=0.3) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("a", make_game(20, 0.0, rng))]), timeout=10)
        with pytest.raises(grpc.RpcError) as err:
            r.stub.AddGames(add_request(r.fingerprint, [("b", make_game(20, 0.0, rng))]), timeout=10)
        assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert "actors ahead" in err.value.details()
        assert r.stub.GetStats(pb.StatsRequest(), timeout=5).games == 1


def test_concurrent_writers_and_samplers_lose_and_duplicate_nothing(redis_server) -> None:
    writers, per_writer = 8, 25
    with replay_server(redis_server.url, ["min_replay_positions=1", "replay_buffer_size=1000"]) as r:
        errors: list[BaseException] = []
        stop = threading.Event()
        sampled_windows = []

        def write(w: int) -> None:
            rng = np.random.default_rng(100 + w)
            try:
                for i in range(per_writer):
                    key = f"w{w}-{i}"
                    request = add_request(r.fingerprint, [(key, make_game(int(rng.integers(3, 30)),
                                                                           float(w * 1000 + i), rng))])
                    r.stub.AddGames(request, timeout=30)
                    if i % 5 == 0:  # a retry of a push that had landed
                        assert r.stub.AddGames(request, timeout=30).duplicates == 1
            except BaseException as exc:
                errors.append(exc)

        def read() -> None:
            try:
                while not stop.is_set():
                    reply = sample(r, 64, wait=0.5)
                    if reply.ready:
                        sampled_windows.append(decode_batch(reply.batch))
            except BaseException as exc:
                errors.append(exc)

        threads = [threading.Thread(target=write, args=(w,)) for w in range(writers)]
        readers = [threading.Thread(target=read) for _ in range(2)]
        for t in threads + readers:
            t.start()
        for t in threads:
            t.join(120)
        stop.set()
        for t in readers:
            t.join(30)
        assert not errors, errors
        stored = dict(r.store.load())
        tags = sorted(int(g.observations[0, 0]) for g in stored.values())
        assert tags == sorted(w * 1000 + i for w in range(writers) for i in range(per_writer))
        assert r.servicer.buffer.num_games == writers * per_writer
        assert r.servicer.buffer.num_positions == sum(g.length for g in stored.values())
        assert r.store.counters()["games_added_total"] == writers * per_writer
        assert len(sampled_windows) > 0
        for batch in sampled_windows:  # every window lies within one stored game, in order
            for obs, mask in zip(batch.observations, batch.mask):
                live = obs[mask.astype(bool)]
                assert (live[:, 0] == live[0, 0]).all() and int(live[0, 0]) in set(tags)
                np.testing.assert_array_equal(np.diff(live[:, 1]), 1)


def reanalysis_request(r, training_step: int) -> pb.ReanalysisGame:
    return r.stub.GetGameForReanalysis(pb.ReanalysisRequest(fingerprint=r.fingerprint,
                                                            training_step=training_step), timeout=10)


def test_reanalysis_gets_its_share_of_the_search_and_none_when_off(redis_server) -> None:
    """reanalyze_fraction 0.2: positions handed out for reanalysis stay at 0.2 / 0.8 of the
    positions inserted (within one game), however often reanalysers ask."""
    rng = np.random.default_rng(7)
    with replay_server(redis_server.url, ["min_replay_positions=1", "reanalyze_fraction=0.2"]) as r:
        games = [(f"g{i}", make_game(20, float(i), rng)) for i in range(10)]
        r.stub.AddGames(add_request(r.fingerprint, games), timeout=10)  # 200 positions
        handed, seen = 0, set()
        while (reply := reanalysis_request(r, training_step=100)).found:
            assert reply.game_id not in seen  # claimed: not handed to a second reanalyser
            seen.add(reply.game_id)
            handed += reply.observations.shape[0] - 1
        assert reply.enabled and "budget spent" in reply.reason
        assert 0.25 * 200 <= handed <= 0.25 * 200 + 20
        r.stub.AddGames(add_request(r.fingerprint, [("more", make_game(80, 99.0, rng))]), timeout=10)
        assert reanalysis_request(r, training_step=100).found  # more play, more budget
    with replay_server(redis_server.url, ["min_replay_positions=1", "reanalyze=false"]) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("g", make_game(20, 0.0, rng))]), timeout=10)
        reply = reanalysis_request(r, training_step=100)
        assert not reply.found and not reply.enabled and "reanalyze=false" in reply.reason


def test_older_reanalysis_results_are_refused(redis_server) -> None:
    """Two reanalysers race on one game: the result from newer weights stays, in Redis and in the
    index, whichever lands last."""
    rng = np.random.default_rng(8)
    with replay_server(redis_server.url, ["min_replay_positions=1"]) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("g", make_game(6, 0.0, rng))]), timeout=10)
        game_id = reanalysis_request(r, training_step=50).game_id

        def update(step: int, value: float) -> pb.UpdateTargetsResponse:
            return r.stub.UpdateTargets(pb.UpdateTargetsRequest(
                fingerprint=r.fingerprint, game_id=game_id,
                policies=encode_array(np.full((6, 2), 0.5, np.float32)),
                root_values=encode_array(np.full(6, value, np.float32)), bootstrap_value=0.0,
                training_step=step), timeout=10)

        newer = update(50, 7.0)
        assert newer.updated and not newer.stale
        older = update(30, -3.0)
        assert not older.updated and older.stale
        stored = dict(r.store.load())[game_id]
        assert stored.training_step == 50
        np.testing.assert_array_equal(stored.root_values, 7.0)
        assert r.servicer.buffer.games[game_id].training_step == 50
        assert r.servicer.metrics.stale_targets._value.get() == 1
