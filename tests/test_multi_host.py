"""The services across hosts: three network namespaces on this machine (netns_hosts), Redis,
replay, learner and evaluator on the first, one actor on each of the other two, every gRPC link
with TLS and the token, Redis with a password. It trains; then the second host's link is cut for
20 s (the machine drops off the network: its calls fail at once) and the third host is silently
partitioned from the first for 20 s (its packets to and from the first vanish: calls hang until
their deadline); both actors come back by themselves, and at the end every game an actor says
it pushed is in Redis exactly once, none is stored twice, and none is left unacknowledged.
Skipped, saying why, only where namespaces cannot be made."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest
import redis
from netns_hosts import Host, HostNetwork, sh, skip_without_namespaces
from service_helpers import REPO, SERVING, TINY, ServiceProcess, health_status, metric, wait_for

from services.launcher import ACTOR_SUMMARY
from services.runtime.grpc_runtime import Security
from services.runtime.ports import free_port

# long multi-process: services across three network-namespace hosts, one xdist worker for all such
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("host")]

TOKEN = "multi-host-token-3f9c"
REDIS_PASSWORD = "multi-host-redis-7a21"
PREFIX = "mh"
OUTAGE_S = 20.0
# TINY, with no eviction (every game an actor pushed must still be there at the end) and no
# reanalysis process (replay hands out nothing; not what this test is about)
CONFIG = [*TINY, "replay_buffer_size=100000", "reanalyze=false", "eval_interval=200"]
# every stored game's key and actor, and the key index's size, in one atomic step
GAME_KEYS = """
local out = {tostring(redis.call('HLEN', KEYS[1] .. ':keys'))}
for _, id in ipairs(redis.call('LRANGE', KEYS[1] .. ':order', 0, -1)) do
  local g = redis.call('HMGET', KEYS[1] .. ':game:' .. id, 'key', 'actor_id')
  table.insert(out, (g[1] or '?') .. ' ' .. (g[2] or '?'))
end
return out
"""


def certificate(directory: Path, hosts: list[Host]) -> tuple[Path, Path]:
    """One certificate naming every host's address (a test's shortcut for one per host)."""
    cert, key = directory / "cert.pem", directory / "key.pem"
    names = ",".join(["DNS:localhost", "IP:127.0.0.1", *(f"IP:{h.address}" for h in hosts)])
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-subj", "/CN=muzero-test", "-addext", f"subjectAltName={names}",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
    return cert, key


def in_host(host: Host, command: list[str]) -> list[str]:
    return ["ip", "netns", "exec", host.name, *command]


@pytest.fixture
def network():
    skip_without_namespaces("hosts cannot be made here")
    net = HostNetwork(3).open()
    try:
        yield net
    finally:
        net.close()


def partition(host: Host, peer: Host, on: bool) -> None:
    """Packets between `host` and `peer` silently dropped (or again let through), by the
    firewall inside `host`'s namespace: no reset, no unreachable, nothing."""
    action = "-A" if on else "-D"
    for chain, direction in (("OUTPUT", "-d"), ("INPUT", "-s")):
        sh(*in_host(host, ["iptables", action, chain, direction, peer.address, "-j", "DROP"]))


def counter_of(service: ServiceProcess, name: str) -> float | None:
    try:
        return metric(service.metrics(), name)
    except (OSError, KeyError):
        return None


def recovery_time(actor: ServiceProcess, before: float, timeout: float) -> float:
    """Seconds until the actor's acknowledged games grow past `before`."""
    started = time.monotonic()
    wait_for(lambda: (counter_of(actor, "muzero_actor_games_pushed_total") or 0) > before, timeout,
             f"{actor.kind} to push again", interval=0.5, problem=lambda: actor.log()[-3000:])
    return round(time.monotonic() - started, 1)


def test_services_across_hosts_with_tls_and_token_survive_a_cut_link_and_a_partition(
        network: HostNetwork, tmp_path: Path) -> None:
    central, cut_host, partitioned_host = network.hosts
    cert, key = certificate(tmp_path, network.hosts)
    token_file = tmp_path / "token"
    token_file.write_text(TOKEN)
    secure = Security(token=TOKEN, tls_cert=cert, tls_ca=cert)
    redis_port = free_port()
    redis_dir = tmp_path / "redis"
    redis_dir.mkdir()
    redis_server = subprocess.Popen(in_host(central, [
        "redis-server", "--port", str(redis_port), "--bind", central.address, "--save", "",
        "--requirepass", REDIS_PASSWORD, "--appendonly", "yes", "--appendfsync", "always",
        "--dir", str(redis_dir), "--logfile", str(redis_dir / "redis.log")]),
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    redis_url = f"redis://:{REDIS_PASSWORD}@{central.address}:{redis_port}/0"
    client = redis.Redis.from_url(redis_url, socket_timeout=5)
    ports = {"replay": free_port(), "learner": free_port(), "evaluator": free_port()}
    links = ["--replay-address", f"{central.address}:{ports['replay']}",
             "--learner-address", f"{central.address}:{ports['learner']}"]
    started: list[ServiceProcess] = []

    def launch(name: str, kind: str, host: Host, extra: list[str], grpc_port: int | None = None,
               ) -> ServiceProcess:
        grpc_port = grpc_port or free_port()
        metrics_port = free_port()
        command = [sys.executable, "-m", "muzero_cli.main", "serve", kind, "--preset", "cartpole",
                   "--bind", host.address, "--grpc-port", str(grpc_port),
                   "--metrics-port", str(metrics_port), "--token-file", str(token_file),
                   "--tls-cert", str(cert), "--tls-key", str(key), *links, *extra]
        for item in CONFIG:
            command += ["--set", item]
        log_path = tmp_path / f"{name}.log"
        with open(log_path, "ab") as log_file:
            process = subprocess.Popen(in_host(host, command), stdout=log_file,
                                       stderr=subprocess.STDOUT, cwd=REPO)
        # kind: its name here (two actors)
        service = ServiceProcess(name, process, grpc_port, metrics_port, log_path, host.address)
        started.append(service)
        return service

    def serving(service: ServiceProcess) -> Callable[[], bool]:
        def check() -> bool:
            if service.process.poll() is not None:
                raise AssertionError(f"{service.kind} exited with {service.process.returncode}:\n"
                                     f"{service.log()[-3000:]}")
            return health_status(service.grpc_port, secure, service.host) == SERVING
        return check

    figures: dict[str, float] = {}
    t0 = time.monotonic()
    try:
        wait_for(lambda: _pings(client), 20, "Redis on the first host")
        replay = launch("replay", "replay", central,
                        ["--redis-url", redis_url, "--redis-prefix", PREFIX], ports["replay"])
        learner = launch("learner", "learner", central,
                         ["--checkpoint-dir", str(tmp_path / "checkpoints"), "--out", str(tmp_path)],
                         ports["learner"])
        evaluator = launch("evaluator", "evaluator", central, ["--out", str(tmp_path)],
                           ports["evaluator"])
        actors = [launch(f"actor-{h.index}", "actor", h, ["--actor-id", f"actor-{h.index}"])
                  for h in (cut_host, partitioned_host)]
        for service in started:
            wait_for(serving(service), 90, f"{service.kind} SERVING over TLS with the token")
        # a client without the token, or without TLS, gets nothing from any of them
        assert health_status(replay.grpc_port, Security(), central.address) is None
        wait_for(lambda: (counter_of(learner, "muzero_learner_training_step") or 0) >= 30, 180,
                 "the learner to train on the actors' games", interval=0.5)
        figures["trained_after_s"] = round(time.monotonic() - t0, 1)

        # the second host drops off the network for 20 s
        cut_actor, partitioned_actor = actors
        cut_host.cut_link()
        time.sleep(OUTAGE_S)
        step_during = counter_of(learner, "muzero_learner_training_step")
        cut_host.restore_link()
        before = counter_of(cut_actor, "muzero_actor_games_pushed_total")
        if before is None:  # its metrics page not reachable yet either: count from what it said
            wait_for(lambda: counter_of(cut_actor, "muzero_actor_games_pushed_total") is not None,
                     30, "the cut host's metrics again")
            before = counter_of(cut_actor, "muzero_actor_games_pushed_total")
        figures["cut_link_recovery_s"] = recovery_time(cut_actor, before, 90)
        assert cut_actor.process.poll() is None and partitioned_actor.process.poll() is None
        assert step_during is not None and step_during >= 30  # training went on meanwhile

        # the third host and the first silently lose each other for 20 s
        partition(partitioned_host, central, on=True)
        before = counter_of(partitioned_actor, "muzero_actor_games_pushed_total") or 0
        time.sleep(OUTAGE_S)
        during = counter_of(partitioned_actor, "muzero_actor_games_pushed_total") or 0
        partition(partitioned_host, central, on=False)
        assert during == before, (before, during)  # nothing crossed while the packets vanished
        figures["partition_recovery_s"] = recovery_time(partitioned_actor, during, 90)
        for service in started:
            wait_for(serving(service), 60, f"{service.kind} SERVING after the outages")
        step_end = counter_of(learner, "muzero_learner_training_step") or 0
        assert step_end > step_during, (step_during, step_end)

        # stop the actors: each drains what it finished and says what replay acknowledged
        pushed = {}
        for actor in actors:
            assert actor.stop(40) == 0, actor.log()[-3000:]
            (actor_id, acknowledged, unacknowledged, _), = ACTOR_SUMMARY.findall(actor.log())
            assert unacknowledged == "0", actor.log()[-3000:]
            pushed[actor_id] = int(acknowledged)
        index_size, *games = [x.decode() for x in client.eval(GAME_KEYS, 1, PREFIX)]
        keys = Counter(g.split()[0] for g in games)
        by_actor = Counter(g.split()[1] for g in games)
        assert max(keys.values()) == 1 and int(index_size) == len(games)  # none stored twice
        assert dict(by_actor) == pushed  # every acknowledged game there, and nothing else
        figures.update({"games": len(games), "learner_step": step_end,
                        "wall_s": round(time.monotonic() - t0, 1)})
        print("multi-host:", json.dumps(figures), flush=True)
        for service in (evaluator, learner, replay):
            assert service.stop(40) == 0, service.log()[-3000:]
    finally:
        for service in reversed(started):
            service.stop(10)
        client.close()
        redis_server.terminate()
        redis_server.wait(10)
    for service in started:
        assert "without TLS or a token" not in service.log()


def _pings(client: redis.Redis) -> bool:
    try:
        return bool(client.ping())
    except redis.RedisError:
        return False
