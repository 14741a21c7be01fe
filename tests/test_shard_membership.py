"""Issue 32 item 4: the learner's sampler over the registry's slots (real gRPC, real Redis): it
samples every live slot by its priority mass, with importance weights over all of them, leaves
out a slot whose lease expired (named, as the learner's health shows it) and follows a slot to
the new address of the replica that holds it after a restart; its list of stubs is grown in
place to every slot, so that the batch source's per-shard queues have room for each."""

from __future__ import annotations

import contextlib
import threading
import uuid

import numpy as np
from service_helpers import NO_SECURITY, add_request, make_game, replay_server, wait_for
from test_replay_shards import OVERRIDES

from services.runtime.grpc_runtime import connect
from services.shards.replay_shards import ShardedSampler
from services.shards.shard_registry import MAX_SLOTS, ShardLease, ShardMembership, ShardRegistry
from services.wire import muzero_pb2_grpc as pb_grpc


def stub_for(address: str) -> pb_grpc.ReplayStub:
    return pb_grpc.ReplayStub(connect(address, NO_SECURITY, 64 << 20))


def test_the_sampler_follows_the_registry(redis_server) -> None:
    rng = np.random.default_rng(0)
    registry = ShardRegistry(redis_server.url, f"members-{uuid.uuid4().hex[:8]}", ttl_s=1.0)
    with contextlib.ExitStack() as stack:
        shards = [stack.enter_context(replay_server(redis_server.url, OVERRIDES)) for _ in range(3)]
        for i, shard in enumerate(shards):  # shard i holds one game of 10 (i + 1) positions
            shard.stub.AddGames(add_request(shard.fingerprint, [(f"g{i}", make_game(10 * (i + 1), i, rng))]),
                                timeout=10)
        address = [f"127.0.0.1:{s.runtime.port}" for s in shards]
        leases = []
        for slot, (holder, where) in enumerate([("a", address[0]), ("b", address[1])]):
            lease = ShardLease(registry, holder, where)
            assert lease.claim(threading.Event()) == slot
            dies = threading.Event()
            stack.callback(dies.set)
            lease.keep(dies, lambda why: None)
            leases.append(dies)
        membership = ShardMembership(registry, poll_s=0.1).start()
        stack.callback(membership.close)
        stubs: list = []
        away: list[dict[int, str]] = []
        sampler = ShardedSampler(stubs, shards[0].fingerprint, 512, 1.0, seed=0, on_away=away.append,
                                 membership=membership, stub_for=stub_for)
        assert len(stubs) == MAX_SLOTS  # the batch source sizes its queues by it

        def tags(drawn) -> dict[int, set[float]]:
            """Each slot's rows by the game they came from (observations carry the game's tag)."""
            return {int(s): set(drawn.batch.observations[drawn.shards == s, 0, 0].tolist())
                    for s in np.unique(drawn.shards)}

        drawn = sampler.sample(0.0)
        assert tags(drawn) == {0: {0.0}, 1: {1.0}}
        # each slot gives rows in proportion to its priority mass, as its replay reports it
        rows = np.zeros(2)
        for _ in range(20):
            drawn = sampler.sample(0.0)
            rows += np.bincount(drawn.shards, minlength=2)
        mass = sampler.totals[:2] / sampler.totals[:2].sum()
        assert abs(rows[1] / rows.sum() - mass[1]) < 0.03
        assert sampler.positions[:2].tolist() == [10, 20]

        # slot 1's replica dies: its lease is renewed no more and expires
        leases[1].set()
        wait_for(lambda: 1 not in membership.view.live, 10, "slot 1's lease to expire")
        drawn = sampler.sample(0.0)
        assert tags(drawn) == {0: {0.0}}
        assert "no replica serves it" in away[-1][1]
        # slot 1 is held again, by a replica at another address (shard 2's server stands in)
        again = ShardLease(registry, "b2", address[2])
        assert again.claim(threading.Event()) == 1
        back = threading.Event()
        stack.callback(back.set)
        again.keep(back, lambda why: None)
        wait_for(lambda: membership.view.live.get(1) == address[2], 10, "slot 1's new address")
        drawn = sampler.sample(0.0)
        assert tags(drawn) == {0: {0.0}, 1: {2.0}}
        assert away[-1] == {}
        assert sampler.addresses[1] == address[2]
