"""The container stack for real, on this machine's Docker engine: `muzero images` builds every
image offline, then docker-compose.yml runs with 8 actors and 2 replay shards (`--scale actor=8
--scale replay=2`, nothing else set). Checked through the stack's own health checks, its own
Prometheus (DNS service discovery of every replica) and its own Redis; an actor, the learner, a
shard and Redis are killed or restarted on the way. The same stack on Swarm: the three-node test
(test_swarm_nodes.py). The images: `muzero images`, once for the suite (conftest.py's
`image_variables`). Skipped, with the reason, only where no engine can be started."""

from __future__ import annotations

import json
import re
import socket
import subprocess
import sys
import time
import uuid
from datetime import UTC, datetime
from pathlib import Path

import pytest
from container_helpers import (
    REPO,
    ComposeProject,
    compose_env,
    container_ip,
    docker,
    games_by_actor,
    health,
    inspect,
    metric_in_container,
    prometheus_query,
    prometheus_value,
    redis_cli,
    wait_until,
)

# the container tier: image builds and a compose stack on a Docker engine
# the host's engine, its networks and firewall: under xdist one worker runs every such test
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("host")]

BIN = Path(sys.executable).parent
ACTORS = 8
PREFIX = "muzero"
SHARDS = 2
PREFIXES = {0: PREFIX, 1: f"{PREFIX}-shard1"}  # the games of slot 0 and slot 1 in Redis
# an actor's shard away this long is given up (the default, 60 s, would make the test wait)
GONE_AFTER_S = 20.0
SERVICES = ("redis", "replay", "learner", "evaluator", "reanalyze", "actor", "prometheus")
# CartPole with a small search and network work: training starts within a minute of the actors;
# a window far larger than the games of the test, so that nothing is evicted while we count
SMALL_SET = ("num_simulations=8 num_envs=2 batch_size=32 unroll_steps=5 td_steps=10 "
             "min_replay_positions=200 eval_interval=50 eval_episodes=1 checkpoint_interval=50 "
             "max_episode_steps=100 training_steps=1000000 replay_buffer_size=1000000 "
             f"shard_gone_after_s={GONE_AFTER_S:g}")
OFFLINE_OVERRIDE = REPO / "deploy" / "compose.offline.yml"
RESUMED = re.compile(r"resumed from checkpoint: step (\d+), weights version (\d+)")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def measured(timings: dict[str, float], name: str, since: float) -> None:
    timings[name] = round(time.monotonic() - since, 1)
    print(f"containers: {name}: {timings[name]} s", flush=True)


def stack_env(image_variables: dict[str, str], **extra: str) -> dict[str, str]:
    return compose_env({**image_variables, "MUZERO_SET": SMALL_SET, **extra})


def project_leftovers(label: str) -> dict[str, list[str]]:
    found = {}
    for kind in ("container", "network", "volume"):
        args = [kind, "ls", "-q", "--filter", f"label={label}"]
        if kind == "container":
            args = ["ps", "-aq", "--filter", f"label={label}"]
        found[kind] = docker(*args).stdout.split()
    return found


def job_scraped(port: int, job: str, ips: set[str]) -> bool:
    """Prometheus scrapes exactly the containers at `ips` for `job`, each one `up`."""
    try:
        result = prometheus_query(port, f'up{{job="{job}"}}')
    except OSError:
        return False
    up = {r["metric"]["instance"].rsplit(":", 1)[0] for r in result if r["value"][1] == "1"}
    return up == ips


def actors_scraped(port: int, actor_ips: set[str]) -> bool:
    return job_scraped(port, "actor", actor_ips)


def learner_log_since(container: str, since: str) -> str:
    result = docker("logs", "--since", since, container)
    return result.stdout + result.stderr


def checkpoint_steps(learner: str) -> list[int]:
    listing = docker("exec", learner, "ls", "/data/checkpoints").stdout
    return [int(s) for s in re.findall(r"step_(\d+)\.pt", listing)]


def not_healthy(ids: list[str]) -> str:
    return "\n".join(f"{s['Name']}: {health(s)}" for s in inspect(ids) if health(s) != "healthy")


def published_ports(ids: list[str]) -> dict[str, list[dict]]:
    return {s["Name"]: [b for bindings in (s["NetworkSettings"]["Ports"] or {}).values()
                        for b in bindings or []] for s in inspect(ids)}


def wait_for_training(port: int, actor_ips: set[str], timings: dict[str, float], started: float) -> None:
    """8 actors scraped, a weights version > 0 that then grows, the evaluator's reward series."""
    wait_until(lambda: actors_scraped(port, actor_ips), 180,
               f"Prometheus scraping all {len(actor_ips)} actor containers `up` through DNS",
               problem=lambda: json.dumps(prometheus_query(port, 'up{job="actor"}')))
    measured(timings, f"{len(actor_ips)} actors scraped", started)

    def version() -> float:
        return prometheus_value(port, "muzero_learner_weights_version") or 0

    first = wait_until(version, 400, "a weights version > 0 in Prometheus")
    measured(timings, "first weights version > 0", started)
    wait_until(lambda: (prometheus_value(port, "muzero_learner_training_step") or 0) > 0, 400,
               "the learner's first training step in Prometheus")
    measured(timings, "first training step", started)
    wait_until(lambda: (prometheus_value(port, "muzero_evaluator_evaluations_total") or 0) >= 1, 400,
               "the evaluator's first evaluation in Prometheus")
    measured(timings, "first evaluation reward", started)
    (reward,) = prometheus_query(port, "muzero_evaluator_episode_reward")
    assert reward["metric"]["job"] == "evaluator"
    wait_until(lambda: version() > first, 120, "the weights version growing")


def all_games_by_actor(redis: str) -> dict[str, int]:
    """Games stored per actor id over every shard's prefix."""
    found: dict[str, int] = {}
    for prefix in PREFIXES.values():
        for name, n in games_by_actor(redis, prefix).items():
            found[name] = found.get(name, 0) + n
    return found


def kill_an_actor_mid_game(actor: dict, redis: str) -> None:
    """SIGKILL while it plays: every game replay acknowledged to it is in Redis (in either shard)."""
    host = actor["Config"]["Hostname"]  # the actor's id in Redis is "<hostname>-<pid>"
    wait_until(lambda: metric_in_container(actor["Id"], 9104, "muzero_actor_games_pushed_total") >= 3,
               120, "the actor's acknowledged games")
    steps = metric_in_container(actor["Id"], 9104, "muzero_actor_env_steps_total")
    wait_until(lambda: metric_in_container(actor["Id"], 9104, "muzero_actor_env_steps_total") > steps, 60,
               "the actor playing")
    acknowledged = metric_in_container(actor["Id"], 9104, "muzero_actor_games_pushed_total")
    docker("kill", "--signal", "KILL", actor["Id"])
    stored = sum(n for name, n in all_games_by_actor(redis).items() if name.startswith(f"{host}-"))
    print(f"containers: actor {host} SIGKILLed: {acknowledged:.0f} games acknowledged, {stored} in Redis",
          flush=True)
    assert stored >= acknowledged >= 3
    docker("start", actor["Id"])  # back to 8 (a no-op where the restart policy was first)


def kill_the_learner(project: ComposeProject) -> None:
    """SIGKILL, `docker start`: it resumes from its checkpoint volume, step and version going on.
    (Not `up -d`, which waits for every healthy dependency again: a minute on 2 cores.)"""
    (learner,) = project.containers("learner")
    wait_until(lambda: checkpoint_steps(learner), 180, "a learner checkpoint")
    step_before = metric_in_container(learner, 9102, "muzero_learner_training_step")
    version_before = metric_in_container(learner, 9102, "muzero_learner_weights_version")
    newest = max(checkpoint_steps(learner))
    killed_at = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    project.run("kill", "-s", "SIGKILL", "learner")
    docker("start", learner)  # the same container, its volume
    resumed = wait_until(lambda: RESUMED.findall(learner_log_since(learner, killed_at)), 180,
                         "the learner's resume line", problem=lambda: learner_log_since(learner, killed_at))
    step, version = map(int, resumed[-1])
    print(f"containers: learner SIGKILLed at step {step_before:.0f}, version {version_before:.0f} (newest "
          f"checkpoint step {newest}); resumed at step {step}, version {version}", flush=True)
    assert step >= newest > 0
    assert version >= version_before

    def going_on() -> bool:
        return (metric_in_container(learner, 9102, "muzero_learner_training_step") > step
                and metric_in_container(learner, 9102, "muzero_learner_weights_version") > version_before)

    wait_until(going_on, 240, "training going on after the resume")


def restart_redis(project: ComposeProject, redis: str) -> None:
    """Its append-only file on the volume keeps every shard's games; both store new ones after."""
    before = {slot: stored(redis, slot) for slot in PREFIXES}
    project.run("restart", "redis", timeout=120)
    wait_until(lambda: health(inspect([redis])[0]) == "healthy", 120, "redis healthy again")
    after = {slot: stored(redis, slot) for slot in PREFIXES}
    print(f"containers: redis restarted: games per shard {before} before, {after} after", flush=True)
    assert all(after[slot] >= before[slot] > 0 for slot in PREFIXES), (before, after)
    wait_until(lambda: sum(stored(redis, slot) for slot in PREFIXES) > sum(after.values()), 180,
               "new games after the restart")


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


def shard_problem(project: ComposeProject, redis: str) -> str:
    """What each shard stores and where each actor sends its games (its log's last pick)."""
    lines = [f"stored: { {s: stored(redis, s) for s in PREFIXES} }"]
    for actor, log in actor_logs(project, tail="400").items():
        picks = [line for line in log.splitlines()
                 if "replay shard" in line or "replay unavailable" in line or "Error" in line]
        lines.append(f"actor {actor[:12]}: " + " | ".join(picks[-4:]))
    return "\n".join(lines)


def moved_actors(project: ComposeProject) -> int:
    """How many actors logged leaving shard 1 for good (shard_registry.ShardPicker)."""
    return sum("shard 1 is gone" in log for log in actor_logs(project).values())


def both_shards_serve(project: ComposeProject, redis: str, prometheus_port: int, network: str) -> None:
    """Games in both, batches from both, Prometheus scraping both, `muzero status` listing both."""
    replays = project.containers("replay")
    wait_until(lambda: all(stored(redis, s) > 0 for s in PREFIXES), 240, "games in both shards",
               problem=lambda: shard_problem(project, redis))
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


def kill_a_shard(project: ComposeProject, redis: str, prometheus_port: int, victim: str) -> None:
    """SIGKILL the replica of slot 1: the learner names it away and trains on from slot 0; away
    past shard_gone_after_s its actors move to slot 0 (a game in flight sent on only if it had
    not landed in slot 1); `docker start` brings the same container back, on whatever address:
    it holds slot 1 again, with its games, and gets games and serves batches again."""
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
    time.sleep(max(0.0, killed + GONE_AFTER_S + 5 - time.monotonic()))
    wait_until(lambda: moved_actors(project) > 0, 60, "an actor of shard 1 moving to shard 0",
               problem=lambda: shard_problem(project, redis))
    # `docker start`, not `up`: compose's `up` refuses while the learner, which names the shard
    # away (degraded), may be unhealthy; a no-op where the restart policy was first
    docker("start", victim)
    wait_until(lambda: health(inspect([victim])[0]) == "healthy", 300, "shard 1 healthy again")
    assert slot_of(victim) == 1
    assert metric_in_container(victim, 9101, "muzero_replay_games") >= games_before
    after = stored(redis, 1)
    wait_until(lambda: stored(redis, 1) > after, 240, "new games in shard 1 after its restart",
               problem=lambda: shard_problem(project, redis))
    wait_until(lambda: sampled(victim) > 0, 240, "shard 1 serving batches again")
    wait_until(lambda: learner_problem(learner, "replay_shard_away") == 0, 120,
               "the learner taking shard 1 back")


def every_acknowledged_game_stored_once(project: ComposeProject, redis: str) -> None:
    """Acknowledged first, then what is stored: every acknowledged game is there, in one shard."""
    acknowledged = sum(metric_in_container(a, 9104, "muzero_actor_games_pushed_total")
                       for a in project.containers("actor"))
    keys = {slot: game_keys(redis, slot) for slot in PREFIXES}
    print(f"containers: {acknowledged:.0f} games acknowledged by the running actors, stored "
          f"{ {s: len(k) for s, k in keys.items()} }", flush=True)
    both = keys[0] & keys[1]
    if both:
        print(shard_problem(project, redis), flush=True)
    assert not both, f"{len(both)} games stored in both shards, e.g. {sorted(both)[:5]}"
    assert len(keys[0]) + len(keys[1]) >= acknowledged > 0


def test_compose_stack_with_8_actors_and_2_shards_trains_survives_kills_and_leaves_nothing(
        image_variables) -> None:
    """`docker compose up --scale actor=8 --scale replay=2`, nothing else set: every container
    healthy, Prometheus scraping every replica, training; both shards get games and serve
    batches; an actor, the learner, a shard and Redis killed or restarted in turn, each coming
    back as it should; then every game an actor had acknowledged is stored, in one shard only,
    and `down -v` leaves nothing of the project."""
    timings: dict[str, float] = {}
    prometheus_port = free_port()
    project = ComposeProject(f"muzero-test-{uuid.uuid4().hex[:6]}",
                             stack_env(image_variables, PROMETHEUS_PORT=str(prometheus_port)),
                             files=[OFFLINE_OVERRIDE])
    up = ["up", "-d", "--no-build", "--scale", f"actor={ACTORS}", "--scale", f"replay={SHARDS}"]
    try:
        started = time.monotonic()
        project.run(*up, timeout=600)
        measured(timings, "up returned", started)
        wait_until(lambda: healthy_sharded_stack(project), 480, "every container healthy by its health check",
                   problem=lambda: not_healthy(project.containers()))
        measured(timings, "every container healthy", started)
        by_slot = {slot_of(r): r for r in project.containers("replay")}
        assert sorted(by_slot) == [0, 1]
        (redis,) = project.containers("redis")
        assert set(redis_cli(redis, "SMEMBERS", f"{PREFIX}:shard-slots").split()) == {"0", "1"}
        network = f"{project.name}_default"
        actor_states = inspect(project.containers("actor"))
        actor_ips = set().union(*(container_ip(s, network) for s in actor_states))
        assert len(actor_ips) == ACTORS
        wait_for_training(prometheus_port, actor_ips, timings, started)

        # only Prometheus publishes a port, on 127.0.0.1 alone
        published = published_ports(project.containers())
        assert [n for n, b in published.items() if b] == [n for n in published if "prometheus" in n]
        assert {b["HostIp"] for bindings in published.values() for b in bindings} == {"127.0.0.1"}

        both_shards_serve(project, redis, prometheus_port, network)
        measured(timings, "both shards serving", started)
        kill_an_actor_mid_game(actor_states[0], redis)
        kill_the_learner(project)
        measured(timings, "learner resumed", started)
        kill_a_shard(project, redis, prometheus_port, by_slot[1])
        measured(timings, "shard 1 back", started)
        restart_redis(project, redis)
        measured(timings, "redis restarted", started)
        every_acknowledged_game_stored_once(project, redis)
        print(f"containers: compose timings {json.dumps(timings)}", flush=True)
    finally:
        down = project.run("down", "-v", "--remove-orphans", "--timeout", "20", check=False, timeout=300)
    assert down.returncode == 0, down.stderr
    leftovers = project_leftovers(f"com.docker.compose.project={project.name}")
    assert leftovers == {"container": [], "network": [], "volume": []}, leftovers


def test_the_services_image_leaves_torch_out_and_the_learners_has_it(image_variables) -> None:
    """The compose test runs replay, the actors, the evaluator and reanalysis from the search
    image; here: torch is not in it (half the size to pull) and is in the learner's, and the
    learner started from the wrong one says which image to take."""
    probe = "import importlib.util; print(importlib.util.find_spec('torch') is not None)"
    for variable, has in (("MUZERO_SEARCH_IMAGE", "False"), ("MUZERO_IMAGE", "True")):
        found = docker("run", "--rm", "--entrypoint", "python", image_variables[variable], "-c", probe)
        assert found.stdout.strip() == has, variable
    search = image_variables["MUZERO_SEARCH_IMAGE"]
    refused = docker("run", "--rm", search, "learner", check=False, timeout=180)
    assert refused.returncode == 2, refused.stderr[-2000:]
    assert "`muzero serve learner` needs PyTorch" in refused.stderr and "Traceback" not in refused.stderr
