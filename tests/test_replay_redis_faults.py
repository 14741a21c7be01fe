"""Issue 35, findings 6 and 9: a Redis that answers but takes no writes (a read-only replica,
MISCONF after a failed snapshot) and a Redis that lost the run's data (wiped), on real
redis-servers of the test's own, real gRPC and, for health, the real `muzero serve replay`."""

from __future__ import annotations

import contextlib
import logging
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import numpy as np
import pytest
import redis as redis_client
from service_helpers import (
    NO_SECURITY,
    SERVING,
    TINY,
    RedisServer,
    ReplayUnderTest,
    add_request,
    health_status,
    make_game,
    metric,
    replay_server,
    start_service,
    wait_for,
)

from muzero_core.config import load_config
from services.replay import replay_service as replay_module
from services.replay.replay_service import fingerprint_record
from services.runtime.grpc_runtime import connect
from services.runtime.ports import free_port
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_array
from services.wire.fingerprint import make_fingerprint

NOT_SERVING = 2  # grpc.health.v1 HealthCheckResponse.NOT_SERVING


@contextlib.contextmanager
def watched_replay(redis_url: str, overrides: tuple[str, ...] = ("min_replay_positions=1",)
                   ) -> Iterator[ReplayUnderTest]:
    """A replay servicer as `muzero serve replay` builds it (fingerprint claimed, health board),
    on real gRPC over loopback; the test calls its health check (`check_redis`) itself."""
    with replay_server(redis_url, list(overrides), as_served=True) as served:
        yield served


def _problem(samples: dict, reason: str) -> float:
    """muzero_health_problem{reason}, 0 where never reported."""
    found = [v for labels, v in samples.get("muzero_health_problem", []) if labels.get("reason") == reason]
    return found[0] if found else 0.0


def _role(client: redis_client.Redis) -> str:
    return client.info("replication")["role"]


def _demote(server: RedisServer, primary: RedisServer) -> None:
    """`server` becomes a replica of `primary` (a failover that demoted it), synced."""
    client = server.client()
    client.replicaof("127.0.0.1", primary.port)
    wait_for(lambda: client.info("replication").get("master_link_status") == "up", 20,
             "the replica to sync")


def _priorities(r: ReplayUnderTest, ids: np.ndarray) -> pb.UpdatePrioritiesRequest:
    return pb.UpdatePrioritiesRequest(fingerprint=r.fingerprint, position_ids=encode_array(ids),
                                      priorities=encode_array(np.ones(len(ids), np.float32)))


def test_a_read_only_replica_is_unavailable_with_its_own_reason(tmp_path) -> None:
    """A demoted primary (same data, now a replica): AddGames and UpdatePriorities answer
    UNAVAILABLE naming the replica, health says redis_readonly, and all is well once promoted."""
    ours, other = RedisServer(tmp_path / "ours").start(), RedisServer(tmp_path / "other").start()
    rng = np.random.default_rng(0)
    try:
        with watched_replay(ours.url) as r:
            r.stub.AddGames(add_request(r.fingerprint, [("g0", make_game(10, 0.0, rng))]), timeout=10)
            ids = np.arange(r.servicer.buffer.head_id, r.servicer.buffer.head_id + 10)
            _demote(other, ours)  # other gets our data, is promoted; then ours follows it
            other.client().replicaof("NO", "ONE")
            _demote(ours, other)
            assert _role(ours.client()) == "slave"
            more = add_request(r.fingerprint, [("g1", make_game(10, 1.0, rng))])
            for call in (lambda: r.stub.AddGames(more, timeout=10),
                         lambda: r.stub.UpdatePriorities(_priorities(r, ids), timeout=10)):
                with pytest.raises(grpc.RpcError) as err:
                    call()
                assert err.value.code() == grpc.StatusCode.UNAVAILABLE, err.value.details()
                assert "read-only replica" in err.value.details()
            r.servicer.check_redis()
            assert set(r.runtime.board.problems) == {"redis_readonly"}
            assert health_status(r.runtime.port) == NOT_SERVING
            ours.client().replicaof("NO", "ONE")
            r.servicer.check_redis()
            assert r.runtime.board.problems == {}
            assert health_status(r.runtime.port) == SERVING
            assert r.stub.AddGames(more, timeout=10).stored == 1
            # the failed write reloaded the index (its outcome was unknown): its ids are new ones
            ids = np.arange(r.servicer.buffer.head_id, r.servicer.buffer.head_id + 10)
            assert r.stub.UpdatePriorities(_priorities(r, ids), timeout=10).updated == 10
    finally:
        ours.stop()
        other.stop()


@contextlib.contextmanager
def misconf_redis(directory: Path) -> Iterator[tuple[str, redis_client.Redis, Path]]:
    """A redis-server whose working folder can be taken away: with a save point, a failed
    BGSAVE then makes it refuse every write (MISCONF, stop-writes-on-bgsave-error yes)."""
    folder = directory / "data"
    folder.mkdir(parents=True)
    port = free_port()
    process = subprocess.Popen(["redis-server", "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                                "--appendonly", "no", "--dir", str(folder),
                                "--stop-writes-on-bgsave-error", "yes"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    url = f"redis://127.0.0.1:{port}/0"
    client = redis_client.Redis.from_url(url)

    def answers() -> bool:
        try:
            return bool(client.ping())
        except redis_client.RedisError:
            return False
    try:
        wait_for(answers, 20, "redis-server to answer")
        yield url, client, folder
    finally:
        with contextlib.suppress(redis_client.RedisError):
            client.config_set("save", "")  # else it refuses to exit, its last snapshot failing
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(10)


def _break_persistence(client: redis_client.Redis, folder: Path) -> None:
    client.config_set("save", "3600 1")
    shutil.rmtree(folder)  # its working folder gone: the snapshot cannot be written
    client.bgsave()
    wait_for(lambda: client.info("persistence")["rdb_last_bgsave_status"] == "err", 20,
             "the snapshot to fail")


def test_a_redis_that_cannot_persist_is_unavailable_with_its_own_reason(tmp_path) -> None:
    rng = np.random.default_rng(1)
    with misconf_redis(tmp_path) as (url, client, folder), watched_replay(url) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("g0", make_game(10, 0.0, rng))]), timeout=10)
        ids = np.arange(r.servicer.buffer.head_id, r.servicer.buffer.head_id + 10)
        _break_persistence(client, folder)
        for call in (lambda: r.stub.AddGames(add_request(r.fingerprint, [("g1", make_game(10, 1.0, rng))]),
                                             timeout=10),
                     lambda: r.stub.UpdatePriorities(_priorities(r, ids), timeout=10)):
            with pytest.raises(grpc.RpcError) as err:
                call()
            assert err.value.code() == grpc.StatusCode.UNAVAILABLE, err.value.details()
            assert "cannot persist" in err.value.details() and "MISCONF" in err.value.details()
        r.servicer.check_redis()
        assert set(r.runtime.board.problems) == {"redis_misconfigured_persistence"}
        assert health_status(r.runtime.port) == NOT_SERVING
        client.config_set("save", "")  # no snapshots asked for: writes are taken again
        r.servicer.check_redis()
        assert r.runtime.board.problems == {}
        assert r.stub.AddGames(add_request(r.fingerprint, [("g1", make_game(10, 1.0, rng))]),
                               timeout=10).stored == 1


def test_a_full_redis_stays_reported_until_a_game_fits(tmp_path) -> None:
    """The health check's probe is a few bytes: that it fits where games do not clears nothing."""
    server = RedisServer(tmp_path / "redis").start()
    rng = np.random.default_rng(4)
    try:
        with watched_replay(server.url) as r:
            client = server.client()
            client.config_set("maxmemory-policy", "noeviction")
            client.config_set("maxmemory", int(client.info("memory")["used_memory"]) + 64 * 1024)
            with pytest.raises(grpc.RpcError) as err:
                for i in range(100):
                    r.stub.AddGames(add_request(r.fingerprint, [(f"f{i}", make_game(100, 0.0, rng))]),
                                    timeout=10)
            assert err.value.code() == grpc.StatusCode.UNAVAILABLE
            r.servicer.check_redis()
            assert set(r.runtime.board.problems) == {"redis_full"}
            client.config_set("maxmemory", 0)
            r.stub.AddGames(add_request(r.fingerprint, [("fits", make_game(10, 0.0, rng))]), timeout=10)
            r.servicer.check_redis()
            assert r.runtime.board.problems == {}
    finally:
        server.stop()


def test_a_wiped_redis_is_noticed_and_the_fingerprint_claimed_again(redis_server, caplog,
                                                                    monkeypatch) -> None:
    rng = np.random.default_rng(2)
    with watched_replay(redis_server.url) as r:
        r.stub.AddGames(add_request(r.fingerprint, [(f"g{i}", make_game(10, 0.0, rng)) for i in range(3)]),
                        timeout=10)
        for key in redis_server.client().scan_iter(match=f"{r.store.prefix}:*"):
            redis_server.client().delete(key)  # FLUSHALL, for this run's keys only
        with caplog.at_level(logging.WARNING, logger="muzero.replay"):
            r.servicer.check_redis()
        assert "no longer holds this run's fingerprint" in caplog.text
        assert "redis_wiped" in r.runtime.board.problems
        assert health_status(r.runtime.port) == NOT_SERVING
        assert r.store.fingerprint_state(fingerprint_record(r.fingerprint)) == "ours"
        assert r.servicer.buffer.num_games == 0  # the index follows Redis
        assert r.servicer.metrics.redis_wiped._value.get() == 1
        r.servicer.check_redis()  # noticed once
        assert r.servicer.metrics.redis_wiped._value.get() == 1
        monkeypatch.setattr(replay_module, "WIPED_NOTICE_S", 0.0)  # said for a while, then over
        r.servicer.check_redis()
        assert "redis_wiped" not in r.runtime.board.problems
        redis_server.client().set(f"{r.store.prefix}:fingerprint", '{"env_id": "Other-v0"}')
        r.servicer.check_redis()
        assert "redis_foreign" in r.runtime.board.problems
        r.store.clear()


# the service itself -------------------------------------------------------------------------------

@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_the_service_says_readonly_then_wiped(tmp_path) -> None:
    """`muzero serve replay` started on a replica waits for it (it exited 1); then, its Redis
    made a replica of an empty one: health NOT_SERVING with redis_readonly (not SERVING);
    promoted again it holds none of the run's data: a WARNING, redis_wiped, and the fingerprint
    claimed again."""
    ours, empty = RedisServer(tmp_path / "ours").start(), RedisServer(tmp_path / "empty").start()
    _demote(ours, empty)
    replay = start_service("replay", tmp_path, redis_url=ours.url, redis_prefix="faults")
    try:
        wait_for(lambda: "read only replica" in replay.log() or replay.process.poll() is not None, 60,
                 "the replay to find a replica")
        time.sleep(1)
        assert replay.process.poll() is None, replay.log()[-2000:]
        assert health_status(replay.grpc_port) is None  # not serving yet
        ours.client().replicaof("NO", "ONE")
        replay.wait_serving()
        channel = connect(f"127.0.0.1:{replay.grpc_port}", NO_SECURITY, 64 << 20)
        stub = pb_grpc.ReplayStub(channel)
        fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
        rng = np.random.default_rng(3)
        stub.AddGames(add_request(fingerprint, [("g0", make_game(20, 0.0, rng))]), timeout=10)
        _demote(ours, empty)
        wait_for(lambda: health_status(replay.grpc_port) == NOT_SERVING, 15, "NOT_SERVING")
        samples = replay.metrics()
        assert metric(samples, "muzero_health_problem", reason="redis_readonly") == 1
        with pytest.raises(grpc.RpcError) as err:
            stub.AddGames(add_request(fingerprint, [("g1", make_game(20, 0.0, rng))]), timeout=10)
        assert err.value.code() == grpc.StatusCode.UNAVAILABLE
        ours.client().replicaof("NO", "ONE")
        wait_for(lambda: "no longer holds this run's fingerprint" in replay.log(), 15, "the wipe noticed",
                 problem=lambda: replay.log()[-2000:])
        assert "WARNING" in next(line for line in replay.log().splitlines() if "fingerprint" in line)
        samples = replay.metrics()
        assert _problem(samples, "redis_readonly") == 0
        assert metric(samples, "muzero_health_problem", reason="redis_wiped") == 1
        assert ours.client().get("faults:fingerprint") is not None
        wait_for(lambda: stub.GetStats(pb.StatsRequest(), timeout=5).games == 0, 10, "an empty index")
        channel.close()
    finally:
        replay.terminate()
        ours.stop()
        empty.stop()


@pytest.mark.slow  # a second replay process, ~40 s on two cores; the in-process test above is everyday
def test_the_service_says_misconfigured_persistence(tmp_path) -> None:
    with misconf_redis(tmp_path / "redis") as (url, client, folder):
        replay = start_service("replay", tmp_path, redis_url=url, redis_prefix="misconf")
        try:
            replay.wait_serving()
            _break_persistence(client, folder)
            wait_for(lambda: health_status(replay.grpc_port) == NOT_SERVING, 15, "NOT_SERVING")
            time.sleep(2.5)  # another look: the reason stays the right one
            samples = replay.metrics()
            assert metric(samples, "muzero_health_problem", reason="redis_misconfigured_persistence") == 1
            assert _problem(samples, "redis_unreachable") == 0
            client.config_set("save", "")
            wait_for(lambda: health_status(replay.grpc_port) == SERVING, 15, "SERVING again")
        finally:
            replay.terminate()
