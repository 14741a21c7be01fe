"""Who may talk to whom: the shared token on every call, TLS between real service processes, a
Redis password, the warning for an unprotected non-loopback bind, and no unpickling anywhere."""

from __future__ import annotations

import collections
import logging
import os
import subprocess
import threading
import time
import uuid
from pathlib import Path

import grpc
import numpy as np
import pytest
import torch
from service_helpers import (
    RedisServer,
    add_request,
    health_status,
    make_game,
    metric,
    replay_server,
    start_service,
    wait_for,
)

from muzero_core.checkpoint import CheckpointError, load_latest, save_checkpoint
from services.launcher import free_port
from services.replay.replay_store import RedisReplayStore
from services.runtime.grpc_runtime import Security, ServiceRuntime, connect
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc

TOKEN = "correct-horse-battery-staple"


def test_calls_without_the_token_or_with_a_wrong_one_change_nothing(redis_server) -> None:
    rng = np.random.default_rng(0)
    with replay_server(redis_server.url, ["min_replay_positions=1"], security=Security(token=TOKEN),
                       client_security=Security()) as r:
        request = add_request(r.fingerprint, [("g", make_game(5, 0.0, rng))])
        sample = pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=1)
        for client in (Security(), Security(token="wrong")):
            channel = connect(f"127.0.0.1:{r.runtime.port}", client, 1 << 20)
            stub = pb_grpc.ReplayStub(channel)
            for method, message in (("AddGames", request), ("GetStats", pb.StatsRequest()),
                                    ("SampleBatch", sample)):
                with pytest.raises(grpc.RpcError) as err:
                    getattr(stub, method)(message, timeout=5)
                assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED
                assert "token" in err.value.details()
            channel.close()
        assert r.store.game_ids() == [] and r.servicer.buffer.num_games == 0
        assert health_status(r.runtime.port) == 1  # health needs no token (probes carry none)
        channel = connect(f"127.0.0.1:{r.runtime.port}", Security(token=TOKEN), 1 << 20)
        assert pb_grpc.ReplayStub(channel).AddGames(request, timeout=5).stored == 1
        channel.close()
        assert len(r.store.game_ids()) == 1
        refused = r.runtime.grpc_errors.labels(side="server", method="/muzero.v1.Replay/AddGames",
                                               code="UNAUTHENTICATED")
        assert refused._value.get() == 2


def make_certificate(directory: Path) -> tuple[Path, Path]:
    cert, key = directory / "cert.pem", directory / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj",
                    "/CN=localhost", "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
    return cert, key


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_tls_configured_set_of_services_trains_end_to_end(redis_server, tmp_path) -> None:
    cert, key = make_certificate(tmp_path)
    tls = ["--tls-cert", str(cert), "--tls-key", str(key)]
    env = {**os.environ, "MUZERO_TOKEN": TOKEN}
    prefix = "tls"
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix, extra=tls,
                           env=env)
    learner = start_service("learner", tmp_path, replay_port=replay.grpc_port, extra=tls, env=env)
    actor = start_service("actor", tmp_path, replay_port=replay.grpc_port, learner_port=learner.grpc_port,
                          extra=tls, env=env)
    secure = Security(token=TOKEN, tls_cert=cert, tls_ca=cert)
    try:
        for service in (replay, learner, actor):
            service.wait_serving(security=secure)
        wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") >= 20, 120,
                 "the learner to train on games the actor sent over TLS")
        assert metric(actor.metrics(), "muzero_actor_weights_version") >= 1
        # a plaintext client gets nowhere
        assert health_status(replay.grpc_port, Security()) is None
    finally:
        for service in (actor, learner, replay):
            service.terminate()
        RedisReplayStore(redis_server.url, prefix, 500, 4, 2).clear()
    for service in (actor, learner, replay):
        assert "without TLS or a token" not in service.log()


def test_redis_with_a_password(tmp_path) -> None:
    redis = RedisServer(tmp_path / "redis", password="s3cr3t").start()
    try:
        rng = np.random.default_rng(1)
        with replay_server(redis.url, ["min_replay_positions=1"]) as r:
            assert r.stub.AddGames(add_request(r.fingerprint, [("g", make_game(5, 0.0, rng))]),
                                   timeout=5).stored == 1
        wrong = redis.url.replace("s3cr3t", "nope")
        replay = start_service("replay", tmp_path, redis_url=wrong, redis_prefix="pw")
        try:
            wait_for(lambda: "waiting for Redis" in replay.log(), 60, "the replay to report the bad password")
            assert "AuthenticationError" in replay.log() or "password" in replay.log().lower()
            assert replay.process.poll() is None  # waits for Redis rather than crash-looping
        finally:
            replay.terminate()
    finally:
        redis.stop()


def test_unprotected_bind_beyond_loopback_is_logged(caplog) -> None:
    with caplog.at_level(logging.WARNING, logger="muzero.runtime"):
        ServiceRuntime("replay", "0.0.0.0", 0, None, Security(), 1 << 20).stop(0)
        assert "without TLS or a token" in caplog.text
        caplog.clear()
        ServiceRuntime("replay", "0.0.0.0", 0, None, Security(token=TOKEN), 1 << 20).stop(0)
        ServiceRuntime("replay", "127.0.0.1", 0, None, Security(), 1 << 20).stop(0)
        assert "without TLS or a token" not in caplog.text


def test_a_second_server_on_a_taken_port_fails_instead_of_sharing_it() -> None:
    # gRPC's default SO_REUSEPORT would let it bind and take half of the first server's calls
    first = ServiceRuntime("replay", "127.0.0.1", 0, None, Security(), 1 << 20)
    first.server.start()
    try:
        with pytest.raises(OSError, match=f"learner: cannot bind gRPC to 127.0.0.1:{first.port}"):
            ServiceRuntime("learner", "127.0.0.1", first.port, None, Security(), 1 << 20)
    finally:
        first.stop(0)
    ports = [free_port() for _ in range(500)]
    assert len(set(ports)) == len(ports)  # never the same port twice, though the OS may offer it


class Payload:
    def __reduce__(self):
        return (os.system, ("echo pwned > /tmp/pwned-by-checkpoint",))


def test_checkpoints_are_read_without_unpickling_code(tmp_path: Path) -> None:
    save_checkpoint(tmp_path, 1, {"learner": {"step": 1}})
    assert load_latest(tmp_path)[0]["learner"]["step"] == 1
    torch.save({"learner": Payload()}, tmp_path / "step_2.pt")
    # refused like a corrupt one: the newest checkpoint that reads is the previous one
    assert load_latest(tmp_path)[0]["learner"]["step"] == 1
    (tmp_path / "step_1.pt").unlink()
    with pytest.raises(CheckpointError, match="step_2.pt: .*([Ww]eights only load failed|Unsupported)"):
        load_latest(tmp_path)
    assert not Path("/tmp/pwned-by-checkpoint").exists()


def test_an_unauthenticated_body_is_refused_before_it_is_parsed(redis_server) -> None:
    with replay_server(redis_server.url, security=Security(token=TOKEN), client_security=Security()) as r:
        channel = grpc.insecure_channel(f"127.0.0.1:{r.runtime.port}")
        raw = channel.unary_unary("/muzero.v1.Replay/AddGames", request_serializer=None,
                                  response_deserializer=None)
        with pytest.raises(grpc.RpcError) as err:
            raw(b"\xff\xff\xff\xff not a protobuf", timeout=5)  # a parse would fail (INTERNAL)
        assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED, err.value.details()
        channel.close()
        assert r.store.game_ids() == []


def _echo_server(max_request_bytes: int | None) -> ServiceRuntime:
    """A token-protected server with one method that takes raw bytes."""
    runtime = ServiceRuntime("learner", "127.0.0.1", 0, None, Security(token=TOKEN), 64 << 20,
                             max_request_bytes=max_request_bytes)
    handler = grpc.method_handlers_generic_handler("test.Echo", {
        "Echo": grpc.unary_unary_rpc_method_handler(lambda request, context: b"ok")})
    runtime.server.add_generic_rpc_handlers((handler,))
    runtime.server.start()
    return runtime


def test_services_that_take_only_small_requests_hold_no_big_unauthenticated_body() -> None:
    """An unauthenticated body is refused before it is read, whatever its size and the limit
    (the learner, evaluator, actors and reanalysis take SMALL_REQUEST_BYTES, replay keeps
    --max-message-mb for games)."""
    from services.serve import SMALL_REQUEST_BYTES

    body = b"\0" * (3 * SMALL_REQUEST_BYTES)
    for limit, expected in ((SMALL_REQUEST_BYTES, grpc.StatusCode.UNAUTHENTICATED),
                            (None, grpc.StatusCode.UNAUTHENTICATED)):
        runtime = _echo_server(limit)
        channel = grpc.insecure_channel(f"127.0.0.1:{runtime.port}",
                                        options=[("grpc.max_send_message_length", 64 << 20)])
        echo = channel.unary_unary("/test.Echo/Echo")
        try:
            with pytest.raises(grpc.RpcError) as err:
                echo(body, timeout=10)
            assert err.value.code() == expected, (limit, err.value.details())
            with pytest.raises(grpc.RpcError) as err:  # a small unauthenticated call: the token
                echo(b"x", timeout=10)
            assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED
        finally:
            channel.close()
            runtime.stop(0)


def test_half_protected_links_beyond_loopback_are_logged(tmp_path, caplog) -> None:
    cert, key = make_certificate(tmp_path)
    with caplog.at_level(logging.WARNING, logger="muzero.runtime"):
        ServiceRuntime("replay", "0.0.0.0", 0, None, Security(tls_cert=cert, tls_key=key), 1 << 20).stop(0)
        assert "with TLS but no token: the certificate is public" in caplog.text
        caplog.clear()
        ServiceRuntime("replay", "0.0.0.0", 0, None, Security(token=TOKEN), 1 << 20).stop(0)
        assert "with a token but without TLS: the token crosses the network in plaintext" in caplog.text
        caplog.clear()
        connect("10.11.12.13:50051", Security(token=TOKEN), 1 << 20).close()
        assert "the token goes to 10.11.12.13:50051 in plaintext" in caplog.text
        caplog.clear()
        ServiceRuntime("replay", "0.0.0.0", 0, None,
                       Security(token=TOKEN, tls_cert=cert, tls_key=key), 1 << 20).stop(0)
        ServiceRuntime("replay", "127.0.0.1", 0, None, Security(token=TOKEN), 1 << 20).stop(0)
        connect("127.0.0.1:50051", Security(token=TOKEN), 1 << 20).close()
        assert caplog.text == ""


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_unauthenticated_bodies_over_many_connections_cost_a_bounded_amount_of_memory(
        redis_server, tmp_path) -> None:
    """Six connections of unauthenticated bodies just under the transport limit (AddGames, four
    at once on each) and two of health checks (which need no token) with such bodies: the
    replay process's RSS grows by at most runtime.unauthenticated_bound (one health body at a
    time, the others never read); the calls are refused, the service serves on. (Before: the
    24 bodies were all taken in, 19 MB each.)"""
    from services.runtime.grpc_runtime import transport_limit, unauthenticated_bound

    max_mb = 16
    limit = transport_limit(max_mb << 20)
    bound_mb = unauthenticated_bound(max_mb << 20) / 2**20  # at --max-message-mb 16: 128 MiB
    prefix = f"mem-{uuid.uuid4().hex[:8]}"
    replay = start_service("replay", tmp_path, redis_url=redis_server.url, redis_prefix=prefix,
                           extra=["--max-message-mb", str(max_mb)], env={**os.environ, "MUZERO_TOKEN": TOKEN})
    body = b"\1" * (limit - (1 << 20))
    peak = [0.0]
    done = threading.Event()
    codes: collections.Counter[str] = collections.Counter()
    try:
        replay.wait_serving()
        for _ in range(3):  # settled: the first calls' one-off allocations are in the baseline
            health_status(replay.grpc_port)
        time.sleep(1.0)
        baseline = rss_mb(replay.process.pid)

        def watch() -> None:
            while not done.wait(0.02):
                peak[0] = max(peak[0], rss_mb(replay.process.pid))

        def attack(method: str, calls: int) -> None:
            channel = grpc.insecure_channel(f"127.0.0.1:{replay.grpc_port}", options=[
                ("grpc.max_send_message_length", 1 << 30), ("grpc.use_local_subchannel_pool", 1)])
            call = channel.unary_unary(method)
            futures = [call.future(body, timeout=120) for _ in range(calls)]
            for future in futures:
                try:
                    future.result()
                    codes["OK"] += 1
                except grpc.RpcError as exc:
                    codes[exc.code().name] += 1
            channel.close()

        watcher = threading.Thread(target=watch)
        watcher.start()
        attackers = [threading.Thread(target=attack, args=("/muzero.v1.Replay/AddGames", 4))
                     for _ in range(6)]
        attackers += [threading.Thread(target=attack, args=("/grpc.health.v1.Health/Check", 3))
                      for _ in range(2)]
        for t in attackers:
            t.start()
        for t in attackers:
            t.join(300)
        done.set()
        watcher.join()
        assert codes["UNAUTHENTICATED"] == 24 and codes["OK"] == 0, codes
        assert peak[0] - baseline <= bound_mb, (baseline, peak[0], bound_mb, codes)
        assert health_status(replay.grpc_port) == 1  # and it serves on
    finally:
        done.set()
        replay.terminate()
        RedisReplayStore(redis_server.url, prefix, 500, 4, 2).clear()
