"""Issue 32 item 4 in containers: `docker compose up --scale actor=8 --scale replay=2`, nothing
else set, runs two replay shards. Each replica holds a slot in Redis (0 and 1: games under
`muzero` and `muzero-shard1`), both get games and serve batches, Prometheus scrapes both and
`muzero status --prometheus` lists both; the learner trains. One shard is SIGKILLed mid-run:
training goes on from the other; kept down past GONE_AFTER_S, its actors move to the other
shard (a game in flight sent on only if it had not landed); brought back (the same container),
it holds its slot again, with its games, and gets games and serves batches again. Every game an actor had
acknowledged is stored, and no game key is stored in both shards.

In the container tier of tests/test_containers.py (its fixtures: `muzero images`, the engine)."""

from __future__ import annotations

import json
import subprocess
import time
import uuid

import pytest
from container_helpers import (
    ComposeProject,
    container_ip,
    docker,
    health,
    inspect,
    metric_in_container,
    prometheus_query,
    prometheus_value,
    redis_cli,
    wait_until,
)
from test_containers import (  # noqa: F401 (engine, image_variables: fixtures)
    ACTORS,
    BIN,
    OFFLINE_OVERRIDE,
    PREFIX,
    SERVICES,
    engine,
    free_port,
    image_variables,
    job_scraped,
    measured,
    not_healthy,
    project_leftovers,
    stack_env,
    wait_for_training,
)

from services.shards.shard_registry import GONE_AFTER_S

pytestmark = pytest.mark.slow

SHARDS = 2
PREFIXES = {0: PREFIX, 1: f"{PREFIX}-shard1"}


def healthy_sharded_stack(project: ComposeProject) -> bool:
    current = inspect(project.containers())
    names = [s["Config"]["Labels"]["com.docker.compose.service"] for s in current]
    return (sorted(set(names)) == sorted(SERVICES) and names.count("actor") == ACTORS
            and names.count("replay") == SHARDS and all(health(s) == "healthy" for s in current))


def slot_of(replay: str) -> int:
    return int(metric_in_container(replay, 9101, "muzero_replay_shard_slot"))


def sampled(replay: str) -> float:
    return metric_in_container(replay, 9101, "muzero_replay_batches_sampled_total")


def stored(redis: str, slot: int) -> int:
    return int(redis_cli(redis, "LLEN", f"{PREFIXES[slot]}:order"))


def game_keys(redis: str, slot: int) -> set[str]:
    return set(redis_cli(redis, "HKEYS", f"{PREFIXES[slot]}:keys").split())


def learner_problem(learner: str, reason: str) -> float:
    return metric_in_container(learner, 9102, f'muzero_health_problem{{reason="{reason}"}}')


def actor_logs(project: ComposeProject, tail: str = "all") -> dict[str, str]:
    """Each actor container's log, stdout and stderr together."""
    logs = {}
    for actor in project.containers("actor"):
        done = docker("logs", "--tail", tail, actor, check=False)
        logs[actor] = done.stdout + done.stderr
    return logs


def shard_problem(project: ComposeProject, redis: str, slots) -> str:
    """What each shard stores and where each actor sends its games (its log's last pick)."""
    lines = [f"stored: { {s: stored(redis, s) for s in slots} }"]
    for actor, log in actor_logs(project, tail="400").items():
        picks = [line for line in log.splitlines()
                 if "replay shard" in line or "replay unavailable" in line or "Error" in line]
        lines.append(f"actor {actor[:12]}: " + " | ".join(picks[-4:]))
    return "\n".join(lines)


def moved_actors(project: ComposeProject) -> int:
    """How many actors logged leaving shard 1 for good (shard_registry.ShardPicker)."""
    return sum("shard 1 is gone" in log for log in actor_logs(project).values())


def test_two_replay_shards_by_scale_train_and_survive_a_killed_shard(image_variables) -> None:  # noqa: F811
    timings: dict[str, float] = {}
    prometheus_port = free_port()
    project = ComposeProject(f"muzero-shards-{uuid.uuid4().hex[:6]}",
                             stack_env(image_variables, PROMETHEUS_PORT=str(prometheus_port)),
                             files=[OFFLINE_OVERRIDE])
    up = ["up", "-d", "--no-build", "--scale", f"actor={ACTORS}", "--scale", f"replay={SHARDS}"]
    try:
        started = time.monotonic()
        project.run(*up, timeout=600)
        wait_until(lambda: healthy_sharded_stack(project), 480, "every container healthy",
                   problem=lambda: not_healthy(project.containers()))
        measured(timings, "every container healthy", started)
        replays = project.containers("replay")
        by_slot = {slot_of(r): r for r in replays}
        assert sorted(by_slot) == [0, 1]
        (redis,) = project.containers("redis")
        assert set(redis_cli(redis, "SMEMBERS", f"{PREFIX}:shard-slots").split()) == {"0", "1"}
        network = f"{project.name}_default"
        actor_ips = set().union(*(container_ip(s, network) for s in inspect(project.containers("actor"))))
        wait_for_training(prometheus_port, actor_ips, timings, started)

        # both shards: games from the actors, batches for the learner, scraped, listed
        wait_until(lambda: all(stored(redis, s) > 0 for s in by_slot), 240, "games in both shards",
                   problem=lambda: shard_problem(project, redis, by_slot))
        wait_until(lambda: all(sampled(r) > 0 for r in replays), 240, "batches from both shards")
        replay_ips = set().union(*(container_ip(s, network) for s in inspect(replays)))
        assert len(replay_ips) == SHARDS
        wait_until(lambda: job_scraped(prometheus_port, "replay", replay_ips), 120,
                   "Prometheus scraping both replay shards",
                   problem=lambda: json.dumps(prometheus_query(prometheus_port, 'up{job="replay"}')))
        status = subprocess.run([str(BIN / "muzero"), "status", "--prometheus",
                                 f"http://127.0.0.1:{prometheus_port}"], capture_output=True, text=True,
                                timeout=60)
        assert all(ip in status.stdout for ip in replay_ips), status.stdout + status.stderr
        measured(timings, "both shards serving", started)

        # SIGKILL the shard of slot 1 mid-run: training goes on from slot 0
        victim = by_slot[1]
        games_before = stored(redis, 1)
        docker("kill", "--signal", "KILL", victim)
        killed = time.monotonic()
        (learner,) = project.containers("learner")
        wait_until(lambda: learner_problem(learner, "replay_shard_away") == 1, 120,
                   "the learner naming shard 1 away")
        def training_step() -> float:
            return prometheus_value(prometheus_port, "muzero_learner_training_step") or 0

        step = training_step()
        wait_until(lambda: training_step() > step + 20, 240, "training going on while shard 1 is down")
        measured(timings, "trained on without shard 1", started)
        # away past GONE_AFTER_S: its actors move to shard 0, each asking Redis whether its game
        # in flight had landed in shard 1 before sending it on (else it would be stored twice)
        time.sleep(max(0.0, killed + GONE_AFTER_S + 5 - time.monotonic()))
        wait_until(lambda: moved_actors(project) > 0, 60, "an actor of shard 1 moving to shard 0")

        # back (the same container, whatever address it gets): its slot, its games, serving again.
        # `docker start`, not `up`: compose's `up` refuses while the learner, which names the shard
        # away (degraded), may be unhealthy; a no-op where the restart policy was first
        docker("start", victim)
        wait_until(lambda: health(inspect([victim])[0]) == "healthy", 300, "shard 1 healthy again")
        assert slot_of(victim) == 1
        assert metric_in_container(victim, 9101, "muzero_replay_games") >= games_before
        after = stored(redis, 1)
        wait_until(lambda: stored(redis, 1) > after, 240, "new games in shard 1 after its restart")
        wait_until(lambda: sampled(victim) > 0, 240, "shard 1 serving batches again")
        measured(timings, "shard 1 back", started)

        # acknowledged games first, then what is stored: every acknowledged game is there, once
        acknowledged = sum(metric_in_container(a, 9104, "muzero_actor_games_pushed_total")
                           for a in project.containers("actor"))
        keys = {slot: game_keys(redis, slot) for slot in by_slot}
        print(f"containers: shards: {acknowledged:.0f} games acknowledged, stored "
              f"{ {s: len(k) for s, k in keys.items()} }; timings {json.dumps(timings)}", flush=True)
        both = keys[0] & keys[1]
        if both:
            sample = sorted(both)[:5]
            detail = []
            for key in sample:
                for slot in by_slot:
                    gid = redis_cli(redis, "HGET", f"{PREFIXES[slot]}:keys", key).strip()
                    fields = redis_cli(redis, "HMGET", f"{PREFIXES[slot]}:game:{gid}", "actor_id",
                                       "training_step", "weights_version", "length").split()
                    detail.append(f"{key} slot {slot} id {gid}: {fields}")
            print("DUPLICATES", len(both), "\n".join(detail), flush=True)
            print(shard_problem(project, redis, by_slot), flush=True)
        assert not both, f"{len(both)} games stored in both shards"
        assert len(keys[0]) + len(keys[1]) >= acknowledged > 0
    finally:
        down = project.run("down", "-v", "--remove-orphans", "--timeout", "20", check=False, timeout=300)
    assert down.returncode == 0, down.stderr
    leftovers = project_leftovers(f"com.docker.compose.project={project.name}")
    assert leftovers == {"container": [], "network": [], "volume": []}, leftovers
