"""Issue 32 item 4, the container test's run as local processes (what the deploy files start,
without Docker): two replays started identically on one Redis prefix, a learner and two actors
given one replay address and the Redis URL in their environment, as compose gives them. Both
shards get games and serve batches; one is SIGKILLed: the learner names it away and trains on
from the other; restarted on another port it takes its slot, and games, back, gets games and
serves batches again. Every game the actors had acknowledged is stored, none in both shards."""

from __future__ import annotations

import os
import uuid

import pytest
import redis
from service_helpers import metric, start_service, wait_for

from services.shards.shard_registry import slot_prefix

pytestmark = pytest.mark.slow  # five processes on two cores

COMMON = ["min_replay_positions=100", "replay_buffer_size=100000"]


def slot_of(replay) -> int:
    return int(metric(replay.metrics(), "muzero_replay_shard_slot"))


def sampled(replay) -> float:
    return metric(replay.metrics(), "muzero_replay_batches_sampled_total")


def problem(service, reason: str) -> float:
    try:
        return metric(service.metrics(), "muzero_health_problem", reason=reason)
    except KeyError:
        return 0.0


def test_two_shards_by_identical_replicas_train_and_survive_a_killed_shard(tmp_path, redis_server) -> None:
    prefix = f"stack-{os.getpid()}-{uuid.uuid4().hex[:6]}"
    client = redis.Redis.from_url(redis_server.url)
    replays = [start_service("replay", tmp_path / f"replay{i}", redis_url=redis_server.url,
                             redis_prefix=prefix, name=f"replay{i}", overrides=COMMON) for i in range(2)]
    services = list(replays)
    try:
        for replay in replays:
            replay.wait_serving(timeout=180)
        by_slot = {slot_of(r): r for r in replays}
        assert sorted(by_slot) == [0, 1]
        # the deploy files' clients: one replay address, the Redis URL in the environment
        env = {**os.environ, "MUZERO_REDIS_URL": redis_server.url, "MUZERO_REDIS_PREFIX": prefix}
        learner = start_service("learner", tmp_path / "learner", replay_port=replays[0].grpc_port,
                                overrides=COMMON, env=env)
        services.append(learner)
        # two actors: their tickets give them one slot each (shard_registry.ticket_slot)
        ids = [f"actor-{i}" for i in range(2)]
        actors = [start_service("actor", tmp_path / name, replay_port=replays[0].grpc_port,
                                learner_port=learner.grpc_port, overrides=COMMON, env=env,
                                extra=["--actor-id", name], name=name) for name in ids]
        services += actors
        for service in [learner, *actors]:
            service.wait_serving(timeout=240)

        def games(slot: int) -> int:
            return client.hlen(f"{slot_prefix(prefix, slot)}:keys")

        def step() -> float:
            return metric(learner.metrics(), "muzero_learner_training_step")

        wait_for(lambda: step() > 20, 300, "the learner training", problem=lambda: learner.log()[-2000:])
        wait_for(lambda: games(0) > 0 and games(1) > 0, 120, "games in both shards")
        wait_for(lambda: all(sampled(r) > 0 for r in replays), 120, "batches from both shards")

        victim = by_slot[1]
        victim.kill()  # SIGKILL
        wait_for(lambda: problem(learner, "replay_shard_away") == 1, 60, "the learner naming shard 1 away")
        before = step()
        wait_for(lambda: step() > before + 20, 120, "training going on from shard 0")
        games_before = games(1)

        back = start_service("replay", tmp_path / "back", redis_url=redis_server.url, redis_prefix=prefix,
                             name="back", overrides=COMMON)  # another port: a new address
        services.append(back)
        back.wait_serving(timeout=180)
        assert slot_of(back) == 1
        assert metric(back.metrics(), "muzero_replay_games") >= games_before
        wait_for(lambda: games(1) > games_before, 180, "new games in shard 1 after its restart",
                 problem=lambda: "\n".join(a.log()[-1000:] for a in actors))
        wait_for(lambda: sampled(back) > 0, 120, "shard 1 serving batches again")
        wait_for(lambda: problem(learner, "replay_shard_away") == 0, 60, "the learner taking shard 1 back")

        # acknowledged first, then stored: every acknowledged game is there, and once
        acknowledged = sum(metric(a.metrics(), "muzero_actor_games_pushed_total") for a in actors)
        keys = [set(client.hkeys(f"{slot_prefix(prefix, slot)}:keys")) for slot in (0, 1)]
        assert not keys[0] & keys[1], "a game stored in both shards"
        assert len(keys[0]) + len(keys[1]) >= acknowledged > 0
        assert all(a.process.poll() is None for a in actors)
    finally:
        for service in reversed(services):
            service.stop(30)
