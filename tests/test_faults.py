"""Crashes: replay killed while games are pushed, the learner killed and restarted, an actor
killed mid-game, Redis restarted. Every service is a real process; Redis is a real server."""

from __future__ import annotations

import threading
import time
import uuid

import grpc
import numpy as np
import pytest
from service_helpers import (
    SERVING,
    RedisServer,
    add_request,
    health_status,
    make_game,
    metric,
    start_service,
    wait_for,
)

from muzero_core.config import load_config
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import Security, connect
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import decode_batch
from services.wire.fingerprint import make_fingerprint

FINGERPRINT = make_fingerprint(load_config("cartpole", ["unroll_steps=5", "td_steps=10"]), 4, 2)
# a window far larger than any test's games: an evicted game would read as acknowledged but lost
# (CI's run pushed 533 games through the default window of 500 once)
WINDOW_FOR_ALL = ["min_replay_positions=1", "replay_buffer_size=1000000"]


def replay_stub(port: int) -> tuple[grpc.Channel, pb_grpc.ReplayStub]:
    channel = connect(f"127.0.0.1:{port}", Security(), 64 << 20)
    return channel, pb_grpc.ReplayStub(channel)


def store_for(redis_url: str, prefix: str) -> RedisReplayStore:
    return RedisReplayStore(redis_url, prefix, 500, 4, 2)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_replay_killed_while_games_are_pushed_keeps_every_acknowledged_one(redis_server, tmp_path) -> None:
    prefix = f"kill-{uuid.uuid4().hex[:8]}"
    port = None
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix,
                           overrides=WINDOW_FOR_ALL)
    port = replay.grpc_port
    replay.wait_serving()
    acked: dict[str, tuple[float, float]] = {}  # key -> (ack time, tag)
    stop = threading.Event()
    lock = threading.Lock()
    failures: list[BaseException] = []

    def writer(w: int) -> None:
        channel, stub = replay_stub(port)
        rng = np.random.default_rng(w)
        i = 0
        try:
            while not stop.is_set():
                key, tag = f"w{w}-{i}", float(w * 10_000 + i)
                request = add_request(FINGERPRINT, [(key, make_game(int(rng.integers(3, 25)), tag, rng))])
                while True:  # as an actor does: retry the same game (same key) until acknowledged
                    try:
                        stub.AddGames(request, timeout=10, wait_for_ready=True)
                        break
                    except grpc.RpcError as exc:
                        if exc.code() not in (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED):
                            raise
                        time.sleep(0.05)
                with lock:
                    acked[key] = (time.monotonic(), tag)
                i += 1
        except BaseException as exc:
            failures.append(exc)
        finally:
            channel.close()

    threads = [threading.Thread(target=writer, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    try:
        wait_for(lambda: len(acked) >= 40, 60, "40 acknowledged games")
        replay.kill()  # SIGKILL, mid-stream
        killed_at = time.monotonic()
        with lock:
            before_kill = {k for k, (at, _) in acked.items() if at < killed_at}
        time.sleep(0.5)
        replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix,
                               overrides=WINDOW_FOR_ALL, grpc_port=port, name="replay-2")
        replay.wait_serving()
        wait_for(lambda: len(acked) >= len(before_kill) + 40, 60, "40 more games after the restart")
    finally:
        stop.set()
        for t in threads:
            t.join(30)
    assert not failures, failures
    try:
        store = store_for(redis_server.url, prefix)
        stored = dict(store.load())
        tags = [g.observations[0, 0] for g in stored.values()]
        assert len(tags) == len(set(tags)) == len(acked)  # every game once: none lost, none twice
        assert set(tags) == {tag for _, tag in acked.values()}
        channel, stub = replay_stub(port)
        assert stub.GetStats(pb.StatsRequest(), timeout=5).games == len(acked)
        # every game acknowledged before the kill is sampled from the restarted replay
        wanted = {acked[k][1] for k in before_kill}
        seen: set[float] = set()
        for _ in range(40):
            reply = stub.SampleBatch(pb.SampleBatchRequest(fingerprint=FINGERPRINT, batch_size=4096),
                                     timeout=30)
            seen |= set(decode_batch(reply.batch).observations[:, 0, 0].tolist())
            if wanted <= seen:
                break
        assert wanted <= seen, f"{len(wanted - seen)} acknowledged games never sampled"
        channel.close()
    finally:
        replay.terminate()
        store_for(redis_server.url, prefix).clear()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_learner_killed_resumes_and_actors_keep_playing(redis_server, tmp_path) -> None:
    prefix = f"learner-{uuid.uuid4().hex[:8]}"
    common = ["checkpoint_interval=20", "min_replay_positions=100"]
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix,
                           overrides=common)
    learner = start_service("learner", tmp_path, replay_port=replay.grpc_port, overrides=common)
    actor = start_service("actor", tmp_path, replay_port=replay.grpc_port, learner_port=learner.grpc_port,
                          overrides=common)
    try:
        for service in (replay, learner, actor):
            service.wait_serving()
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") >= 45, 120,
                 "45 learner steps")
        version_before = metric(learner.metrics(), "muzero_learner_weights_version")
        learner.kill()
        steps_while_down = metric(actor.metrics(), "muzero_actor_env_steps_total")
        wait_for(lambda: metric(actor.metrics(), "muzero_actor_env_steps_total") > steps_while_down + 50,
                 30, "the actor to keep playing while the learner is down")
        learner = start_service("learner", tmp_path, replay_port=replay.grpc_port, overrides=common,
                                grpc_port=learner.grpc_port, name="learner-2")
        learner.wait_serving()
        log = learner.log()
        assert "resumed from checkpoint: step 40" in log or "resumed from checkpoint: step 60" in log, \
            log[-2000:]
        samples = learner.metrics()
        assert metric(samples, "muzero_learner_training_step") >= 40
        assert metric(samples, "muzero_learner_weights_version") > version_before  # versions only grow
        wait_for(lambda: metric(actor.metrics(), "muzero_actor_weights_version") > version_before, 30,
                 "the actor to take the restarted learner's weights")
        assert actor.process.poll() is None
    finally:
        for service in (actor, learner, replay):
            service.terminate()
        store_for(redis_server.url, prefix).clear()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_an_actor_killed_mid_game_leaves_nothing_half_written(redis_server, tmp_path) -> None:
    prefix = f"actor-{uuid.uuid4().hex[:8]}"
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix)
    learner = start_service("learner", tmp_path, replay_port=replay.grpc_port)
    actor = start_service("actor", tmp_path, replay_port=replay.grpc_port, learner_port=learner.grpc_port)
    store = store_for(redis_server.url, prefix)
    try:
        for service in (replay, learner, actor):
            service.wait_serving()
        wait_for(lambda: len(store.game_ids()) >= 8, 90, "8 games in Redis")
        actor.kill()  # SIGKILL while its 4 environments are mid-game
        time.sleep(0.5)
        client = redis_server.client()
        ids = store.game_ids()
        hashes = {int(k.split(b":")[-1]) for k in client.scan_iter(f"{prefix}:game:*")}
        assert hashes == set(ids)  # no game outside the index, none indexed without its data
        games = dict(store.load())
        assert len(games) == len(ids)
        for game in games.values():
            game.validate(4, 2)  # every array complete and consistent
        channel, stub = replay_stub(replay.grpc_port)
        assert stub.GetStats(pb.StatsRequest(), timeout=5).games == len(ids)
        channel.close()
    finally:
        for service in (actor, learner, replay):
            service.kill() if service is actor else service.terminate()
        store.clear()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_redis_restart_is_survived_without_a_crash_loop(tmp_path) -> None:
    redis = RedisServer(tmp_path / "redis", appendonly=True).start()
    prefix = "restart"
    replay = start_service("replay", tmp_path, redis_url=redis.url, redis_prefix=prefix,
                           overrides=WINDOW_FOR_ALL)
    store = store_for(redis.url, prefix)
    try:
        replay.wait_serving()
        channel, stub = replay_stub(replay.grpc_port)
        rng = np.random.default_rng(0)
        for i in range(5):
            stub.AddGames(add_request(FINGERPRINT, [(f"a{i}", make_game(10, float(i), rng))]), timeout=10)
        redis.stop()
        wait_for(lambda: health_status(replay.grpc_port) not in (SERVING,), 15,
                 "replay to report NOT_SERVING")
        with pytest.raises(grpc.RpcError) as err:
            stub.AddGames(add_request(FINGERPRINT, [("during", make_game(10, 99.0, rng))]), timeout=20)
        assert err.value.code() == grpc.StatusCode.UNAVAILABLE and "Redis" in err.value.details()
        redis.start()  # same port, same append-only file
        wait_for(lambda: health_status(replay.grpc_port) == SERVING, 30, "replay to serve again")
        for i in range(5, 8):
            stub.AddGames(add_request(FINGERPRINT, [(f"a{i}", make_game(10, float(i), rng))]), timeout=10)
        assert replay.process.poll() is None  # the same process all along
        tags = sorted(g.observations[0, 0] for _, g in store.load())
        assert tags == [float(i) for i in range(8)]  # the games from before the restart are kept
        assert stub.GetStats(pb.StatsRequest(), timeout=5).games == 8
        assert "Redis is back" in replay.log()
        channel.close()
    finally:
        replay.terminate()
        redis.stop()
