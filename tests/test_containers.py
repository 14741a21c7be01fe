"""The container stack for real, on this machine's Docker engine: `muzero images` builds every
image offline, then docker-compose.yml runs with 8 actors (and, shorter, the same stack on a
one-node Swarm). Checked through the stack's own health checks, its own Prometheus (DNS service
discovery of every replica) and its own Redis; the learner, Redis and an actor are killed or
restarted on the way. Skipped, with the reason, only where no engine can be started."""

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
    Engine,
    NoEngine,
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

# the container tier: image builds, a compose stack and a one-node Swarm on a Docker engine
pytestmark = pytest.mark.slow

BIN = Path(sys.executable).parent
ACTORS = 8
PREFIX = "muzero"
SERVICES = ("redis", "replay", "learner", "evaluator", "reanalyze", "actor", "prometheus")
# CartPole with a small search and network work: training starts within a minute of the actors;
# a window far larger than the games of the test, so that nothing is evicted while we count
SMALL_SET = ("num_simulations=8 num_envs=2 batch_size=32 unroll_steps=5 td_steps=10 "
             "min_replay_positions=200 eval_interval=50 eval_episodes=1 checkpoint_interval=50 "
             "max_episode_steps=100 training_steps=1000000 replay_buffer_size=1000000")
OFFLINE_OVERRIDE = REPO / "deploy" / "compose.offline.yml"
RESUMED = re.compile(r"resumed from checkpoint: step (\d+), weights version (\d+)")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def measured(timings: dict[str, float], name: str, since: float) -> None:
    timings[name] = round(time.monotonic() - since, 1)
    print(f"containers: {name}: {timings[name]} s", flush=True)


@pytest.fixture(scope="module")
def engine(tmp_path_factory):
    try:
        engine = Engine.obtain(tmp_path_factory.mktemp("dockerd"))
    except NoEngine as exc:
        pytest.skip(f"no Docker engine can be started here: {exc}")
    yield engine
    engine.stop()


@pytest.fixture(scope="module")
def image_variables(engine, tmp_path_factory) -> dict[str, str]:
    """`muzero images`, the project's own command, builds (or keeps) every image."""
    env_file = tmp_path_factory.mktemp("images") / "images.env"
    started = time.monotonic()
    # ~6 minutes on a fresh quiet machine; a bound, not a target: a loaded one took over 20
    result = subprocess.run([str(BIN / "muzero"), "images", "--env-file", str(env_file)],
                            capture_output=True, text=True, timeout=2700)
    if result.returncode != 0 and "need root" in result.stdout:
        pytest.skip(f"the offline images are not built and cannot be here: {result.stdout.strip()}")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    print(f"containers: muzero images took {time.monotonic() - started:.0f} s: {result.stdout}", flush=True)
    variables = dict(line.split("=", 1) for line in env_file.read_text().split())
    assert set(variables) == {"MUZERO_IMAGE", "MUZERO_BASE_IMAGE", "REDIS_IMAGE", "PROMETHEUS_IMAGE"}
    for tag in variables.values():
        docker("image", "inspect", tag)
    return variables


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


def healthy_stack(project: ComposeProject, services: tuple[str, ...], actors: int) -> bool:
    current = inspect(project.containers())
    names = [s["Config"]["Labels"]["com.docker.compose.service"] for s in current]
    return (sorted(set(names)) == sorted(services) and names.count("actor") == actors
            and all(health(s) == "healthy" for s in current))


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


def kill_an_actor_mid_game(actor: dict, redis: str) -> None:
    """SIGKILL while it plays: every game replay acknowledged to it is in Redis."""
    host = actor["Config"]["Hostname"]  # the actor's id in Redis is "<hostname>-<pid>"
    wait_until(lambda: metric_in_container(actor["Id"], 9104, "muzero_actor_games_pushed_total") >= 3,
               120, "the actor's acknowledged games")
    steps = metric_in_container(actor["Id"], 9104, "muzero_actor_env_steps_total")
    wait_until(lambda: metric_in_container(actor["Id"], 9104, "muzero_actor_env_steps_total") > steps, 60,
               "the actor playing")
    acknowledged = metric_in_container(actor["Id"], 9104, "muzero_actor_games_pushed_total")
    docker("kill", "--signal", "KILL", actor["Id"])
    stored = sum(n for name, n in games_by_actor(redis, PREFIX).items() if name.startswith(f"{host}-"))
    print(f"containers: actor {host} SIGKILLed: {acknowledged:.0f} games acknowledged, {stored} in Redis",
          flush=True)
    assert stored >= acknowledged >= 3


def kill_the_learner(project: ComposeProject, up: list[str]) -> None:
    """SIGKILL, `up -d`: it resumes from its checkpoint volume, step and version going on."""
    (learner,) = project.containers("learner")
    wait_until(lambda: checkpoint_steps(learner), 180, "a learner checkpoint")
    step_before = metric_in_container(learner, 9102, "muzero_learner_training_step")
    version_before = metric_in_container(learner, 9102, "muzero_learner_weights_version")
    newest = max(checkpoint_steps(learner))
    killed_at = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    project.run("kill", "-s", "SIGKILL", "learner")
    project.run(*up, timeout=600)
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
    """Its append-only file on the volume keeps every game; replay stores new ones after."""
    before = int(redis_cli(redis, "LLEN", f"{PREFIX}:order"))
    project.run("restart", "redis", timeout=120)
    wait_until(lambda: health(inspect([redis])[0]) == "healthy", 120, "redis healthy again")
    after = int(redis_cli(redis, "LLEN", f"{PREFIX}:order"))
    print(f"containers: redis restarted: {before} games before, {after} after", flush=True)
    assert after >= before > 0
    wait_until(lambda: int(redis_cli(redis, "LLEN", f"{PREFIX}:order")) > after, 180,
               "new games after the restart")


def test_compose_stack_with_8_actors_trains_survives_kills_and_leaves_nothing(image_variables) -> None:
    timings: dict[str, float] = {}
    prometheus_port = free_port()
    project = ComposeProject(f"muzero-test-{uuid.uuid4().hex[:6]}",
                             stack_env(image_variables, PROMETHEUS_PORT=str(prometheus_port)),
                             files=[OFFLINE_OVERRIDE])
    up = ["up", "-d", "--no-build", "--scale", f"actor={ACTORS}"]
    try:
        started = time.monotonic()
        project.run(*up, timeout=600)
        measured(timings, "up returned", started)
        wait_until(lambda: healthy_stack(project, SERVICES, ACTORS), 480,
                   "every container healthy by its health check",
                   problem=lambda: not_healthy(project.containers()))
        measured(timings, "every container healthy", started)
        actor_states = inspect(project.containers("actor"))
        actor_ips = set().union(*(container_ip(s, f"{project.name}_default") for s in actor_states))
        assert len(actor_ips) == ACTORS
        wait_for_training(prometheus_port, actor_ips, timings, started)

        # only Prometheus publishes a port, on 127.0.0.1 alone
        published = published_ports(project.containers())
        assert [n for n, b in published.items() if b] == [n for n in published if "prometheus" in n]
        assert {b["HostIp"] for bindings in published.values() for b in bindings} == {"127.0.0.1"}

        (redis,) = project.containers("redis")
        assert int(redis_cli(redis, "LLEN", f"{PREFIX}:order")) > 0, "no game in Redis"
        kill_an_actor_mid_game(actor_states[0], redis)
        kill_the_learner(project, up)
        restart_redis(project, redis)
        print(f"containers: compose timings {json.dumps(timings)}", flush=True)
    finally:
        down = project.run("down", "-v", "--remove-orphans", "--timeout", "20", check=False, timeout=300)
    assert down.returncode == 0, down.stderr
    leftovers = project_leftovers(f"com.docker.compose.project={project.name}")
    assert leftovers == {"container": [], "network": [], "volume": []}, leftovers


# Swarm -------------------------------------------------------------------------------------------

SWARM_ACTORS = 8


def swarm_state() -> str:
    return docker("info", "--format", "{{.Swarm.LocalNodeState}}").stdout.strip()


def stack_containers(stack: str) -> list[str]:
    label = f"label=com.docker.stack.namespace={stack}"
    return docker("ps", "-aq", "--no-trunc", "--filter", label).stdout.split()


def services_converged(stack: str, wanted: dict[str, int]) -> bool:
    """Every service has its replicas running, and each running task's container is healthy."""
    listing = docker("service", "ls", "--filter", f"label=com.docker.stack.namespace={stack}",
                     "--format", "{{.Name}} {{.Replicas}}").stdout.split("\n")
    replicas = {line.split()[0].removeprefix(f"{stack}_"): line.split()[1] for line in listing if line}
    if replicas != {name: f"{n}/{n}" for name, n in wanted.items()}:
        return False
    running = [s for s in inspect(stack_containers(stack)) if s["State"]["Running"]]
    return len(running) == sum(wanted.values()) and all(health(s) == "healthy" for s in running)


@pytest.fixture
def swarm(engine):
    """A one-node Swarm for the test, left again afterwards, with the networks it made."""
    if swarm_state() != "inactive":
        pytest.skip(f"this engine is already in a Swarm ({swarm_state()}): the test will not touch it")
    networks_before = set(docker("network", "ls", "-q").stdout.split())
    docker("swarm", "init", "--advertise-addr", "127.0.0.1")
    try:
        yield
    finally:
        docker("swarm", "leave", "--force", check=False)
        for network in set(docker("network", "ls", "-q").stdout.split()) - networks_before:
            docker("network", "rm", network, check=False)  # docker_gwbridge, made by `swarm init`


def test_swarm_stack_converges_with_8_actor_replicas_and_trains(image_variables, swarm, tmp_path) -> None:
    sys.path.insert(0, str(REPO / "deploy"))
    try:
        import swarm_stack
    finally:
        sys.path.remove(str(REPO / "deploy"))
    stack_file = tmp_path / "stack.yml"
    swarm_stack.write_stack_file(stack_file, without=["grafana"])
    stack = f"mzswarm{uuid.uuid4().hex[:6]}"
    prometheus_port = free_port()
    env = stack_env(image_variables, PROMETHEUS_PORT=str(prometheus_port), MUZERO_ACTORS=str(SWARM_ACTORS))
    timings: dict[str, float] = {}
    wanted = {name: 1 for name in SERVICES} | {"actor": SWARM_ACTORS}
    try:
        started = time.monotonic()
        docker("stack", "deploy", "--resolve-image", "never", "-c", str(stack_file), stack, env=env)
        wait_until(lambda: services_converged(stack, wanted), 300, "the stack converged, every task healthy",
                   problem=lambda: docker("service", "ls").stdout + not_healthy(stack_containers(stack)))
        measured(timings, "swarm: converged and healthy", started)
        actors = [s for s in inspect(stack_containers(stack)) if s["State"]["Running"]
                  and s["Config"]["Labels"].get("com.docker.swarm.service.name") == f"{stack}_actor"]
        actor_ips = set().union(*(container_ip(s, f"{stack}_default") for s in actors))
        assert len(actor_ips) == SWARM_ACTORS
        wait_until(lambda: actors_scraped(prometheus_port, actor_ips), 180,
                   "Prometheus scraping the 8 actor tasks through DNS (dnsrr)")
        measured(timings, "swarm: 8 actors scraped", started)

        def version() -> float:
            return prometheus_value(prometheus_port, "muzero_learner_weights_version") or 0

        first = wait_until(version, 300, "a weights version")
        wait_until(lambda: version() > first and (prometheus_value(
            prometheus_port, "muzero_learner_training_step") or 0) > 0, 400, "training: the version growing")
        measured(timings, "swarm: training", started)
        (redis,) = [s["Id"] for s in inspect(stack_containers(stack)) if s["State"]["Running"]
                    and s["Config"]["Labels"].get("com.docker.swarm.service.name") == f"{stack}_redis"]
        assert int(redis_cli(redis, "LLEN", f"{PREFIX}:order")) > 0, "no game in Redis"
        print(f"containers: swarm timings {json.dumps(timings)}", flush=True)
    finally:
        docker("stack", "rm", stack, check=False)
        label = f"com.docker.stack.namespace={stack}"
        wait_until(lambda: not any(project_leftovers(label)[k] for k in ("container", "network")), 180,
                   "the stack's containers and network gone", interval=2)
        volumes = project_leftovers(label)["volume"]  # `stack rm` keeps them
        if volumes:
            docker("volume", "rm", *volumes)
    assert project_leftovers(label) == {"container": [], "network": [], "volume": []}
