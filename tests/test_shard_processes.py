"""Issue 32 item 4 with real processes: two `muzero serve replay` started identically (one Redis,
one prefix, no shard named anywhere) claim two slots; the learner's sampler, given the registry,
samples both; one is SIGKILLed and restarted on another port: it takes its own slot and finds its
own games again (a game pushed again is stored once), and the sampler follows it to its new
address while it was drawing from the other meanwhile."""

from __future__ import annotations

import os
import uuid

import numpy as np
import pytest
from service_helpers import NO_SECURITY, TINY, add_request, make_game, metric, start_service, wait_for
from test_health_truth import serve

from muzero_core.config import load_config
from muzero_core.networks import MuZeroNetwork, NetworkShape
from services.learner import ParametersServicer
from services.runtime.grpc_runtime import connect
from services.shards.replay_shards import DrawnBatch, ShardedSampler
from services.shards.shard_registry import ShardMembership, ShardRegistry, slot_prefix
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint


def stub_for(address: str) -> pb_grpc.ReplayStub:
    return pb_grpc.ReplayStub(connect(address, NO_SECURITY, 64 << 20))


def slot_of(replay) -> int:
    return int(metric(replay.metrics(), "muzero_replay_shard_slot"))


def games_of(replay) -> int:
    return stub_for(f"127.0.0.1:{replay.grpc_port}").GetStats(pb.StatsRequest(), timeout=10).games


def drawn_from(sampler: ShardedSampler) -> set[int]:
    """The slots one batch came from (asked until the shards give one)."""
    found: list[set[int]] = []

    def one() -> bool:
        drawn = sampler.sample(0.0)
        if isinstance(drawn, DrawnBatch):
            found.append({int(s) for s in np.unique(drawn.shards)})
        return bool(found)
    wait_for(one, 30, "a batch", interval=0.2)
    return found[0]


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_replicas_started_alike_shard_and_a_killed_one_comes_back_with_its_games(
        tmp_path, redis_server) -> None:
    prefix = f"procs-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
    replicas = {name: start_service("replay", tmp_path / name, redis_url=redis_server.url,
                                    redis_prefix=prefix, name=name) for name in ("a", "b")}
    membership = None
    try:
        for replica in replicas.values():
            replica.wait_serving(timeout=180)
        slots = {name: slot_of(r) for name, r in replicas.items()}
        assert sorted(slots.values()) == [0, 1]
        rng = np.random.default_rng(0)
        pushed: dict[str, list] = {}
        for name, replica in replicas.items():
            pushed[name] = [(f"{name}-g{g}", make_game(40, float(g), rng)) for g in range(10)]
            stub_for(f"127.0.0.1:{replica.grpc_port}").AddGames(add_request(fingerprint, pushed[name]),
                                                                 timeout=30)
            assert games_of(replica) == 10
        membership = ShardMembership(ShardRegistry(redis_server.url, prefix), poll_s=0.2).start()
        wait_for(lambda: sorted(membership.view.live) == [0, 1], 10, "both shards serving in the registry")
        sampler = ShardedSampler([], fingerprint, 32, 1.0, seed=0, membership=membership, stub_for=stub_for)
        assert drawn_from(sampler) == {0, 1}

        victim = next(name for name, slot in slots.items() if slot == 1)
        survivor = next(name for name in replicas if name != victim)
        replicas[victim].kill()  # SIGKILL: its lease is left to expire
        wait_for(lambda: 1 not in membership.view.live, 30, "the killed shard's lease to expire")
        assert drawn_from(sampler) == {0}  # training goes on from the other
        # restarted identically but on another port (a new address and a new instance id): it
        # adopts the slot whose lease expired, not a new one, and rebuilds that slot's games
        back = start_service("replay", tmp_path / "back", redis_url=redis_server.url,
                             redis_prefix=prefix, name="back")
        replicas["back"] = back
        back.wait_serving(timeout=180)
        assert slot_of(back) == 1
        assert games_of(back) == 10
        stub_for(f"127.0.0.1:{back.grpc_port}").AddGames(add_request(fingerprint, pushed[victim][:3]),
                                                          timeout=30)
        assert games_of(back) == 10  # pushed again: stored once
        assert games_of(replicas[survivor]) == 10
        wait_for(lambda: membership.view.live.get(1) == f"127.0.0.1:{back.grpc_port}", 30,
                 "the registry to show the shard's new address")
        assert drawn_from(sampler) == {0, 1}
        assert sampler.addresses[1] == f"127.0.0.1:{back.grpc_port}"
        host = os.uname().nodename
        assert {r.holder for r in ShardRegistry(redis_server.url, prefix).slots().values()} == {
            f"{host}:{replicas[survivor].grpc_port}", f"{host}:{back.grpc_port}"}
        assert slot_prefix(prefix, 1) == f"{prefix}-shard1"
    finally:
        if membership is not None:
            membership.close()
        for replica in replicas.values():
            replica.stop(30)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_reanalysis_follows_the_registry_to_every_shard(tmp_path, redis_server) -> None:
    """A reanalyser given one replay address and the Redis URL in its environment (as compose,
    Swarm and k8s start it) refreshes games of both replicas, each written back to its own."""
    prefix = f"reanalyse-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    overrides = ["reanalyze=true", "reanalyze_fraction=0.5"]
    config = load_config("cartpole", [*TINY, *overrides])
    fingerprint = make_fingerprint(config, 4, 2)
    replicas = [start_service("replay", tmp_path / name, redis_url=redis_server.url, redis_prefix=prefix,
                              name=name, overrides=overrides) for name in ("a", "b")]
    params = ParametersServicer(fingerprint)
    # weights newer than the games (step 0): only games older than the weights are handed out
    params.publish(1, 100, 100, MuZeroNetwork(NetworkShape.from_config(config, 4, 2)).state_dict())
    learner = serve(params, pb_grpc.add_ParametersServicer_to_server)
    reanalyser = None
    try:
        rng = np.random.default_rng(1)
        for replica in replicas:
            replica.wait_serving(timeout=180)
            games = [(f"{replica.grpc_port}-g{g}", make_game(40, float(g), rng)) for g in range(8)]
            stub_for(f"127.0.0.1:{replica.grpc_port}").AddGames(add_request(fingerprint, games), timeout=30)
        env = {**os.environ, "MUZERO_REDIS_URL": redis_server.url, "MUZERO_REDIS_PREFIX": prefix}
        reanalyser = start_service("reanalyze", tmp_path / "reanalyze", replay_port=replicas[0].grpc_port,
                                   learner_port=learner.port, overrides=overrides, env=env)

        def updated(replica) -> float:
            return metric(replica.metrics(), "muzero_replay_targets_updated_total")
        wait_for(lambda: all(updated(r) >= 2 for r in replicas), 180,
                 "games of both replicas reanalysed and written back",
                 problem=lambda: f"targets updated: {[updated(r) for r in replicas]}")
    finally:
        if reanalyser is not None:
            reanalyser.stop(30)
        for replica in replicas:
            replica.stop(30)
        learner.stop(0)
