"""The stack across machines: a three-node Docker Swarm (a manager and two workers, each a network
namespace with its own Docker Engine, swarm_nodes), the project's own Swarm file
(deploy/swarm_stack.py) deployed with `docker stack deploy`: redis, replay, learner, evaluator,
reanalyze and Prometheus on the manager, 8 actors spread over the workers. Checked: every task
running and healthy, actors on both workers, Prometheus scraping every replica through Swarm's
DNS, training going on; then a worker is lost (its link cut, its engine and everything on it
SIGKILLed): its actors run again on the other worker, training goes on, no acknowledged game is
lost and none is stored twice; the node comes back, rejoins and takes new work. Skipped, saying
why, only where namespaces or an engine cannot be had."""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from container_helpers import REPO, compose_env, docker, prometheus_query, wait_until
from netns_hosts import skip_without_namespaces
from swarm_nodes import NodeEngine, SwarmNodes

pytestmark = pytest.mark.slow  # the container tier: a three-node Swarm in network namespaces

STACK = "mz"
ACTORS = 8
PREFIX = "muzero"
PROMETHEUS_PORT = 9090  # published on the manager's own address: nothing else binds there
# test_containers.py's small config (training within a minute of the actors, no eviction), with
# the learner held to 1 step per 20 env steps: unbounded, it and the evaluator that follows it
# take the CPU that three nodes share here, and starved health checks (8 s) fail
SMALL_SET = ("num_simulations=8 num_envs=2 batch_size=32 unroll_steps=5 td_steps=10 "
             "min_replay_positions=200 eval_interval=100 eval_episodes=1 checkpoint_interval=100 "
             "max_episode_steps=100 training_steps=1000000 replay_buffer_size=1000000 "
             "train_steps_per_env_step=0.05 reanalyze_fraction=0.1")
HEALTH_TIMEOUT = "40s"
ON_MANAGER = ("redis", "replay", "learner", "evaluator", "reanalyze", "prometheus")
CONSTRAINTS = [("actor", "node.role == worker"), ("reanalyze", "node.role == manager")]
# the size of the key index, then every game in Redis, oldest first, as "key actor_id": one
# script, so that no game arrives between the two
GAME_KEYS = """
local out = {tostring(redis.call('HLEN', KEYS[1] .. ':keys'))}
for _, id in ipairs(redis.call('LRANGE', KEYS[1] .. ':order', 0, -1)) do
  local g = redis.call('HMGET', KEYS[1] .. ':game:' .. id, 'key', 'actor_id')
  table.insert(out, (g[1] or '?') .. ' ' .. (g[2] or '?'))
end
return out
"""
ACKNOWLEDGED = ("import socket, urllib.request; text = urllib.request.urlopen("
                "'http://127.0.0.1:9104/metrics', timeout=5).read().decode(); print(socket.gethostname(), "
                "sum(float(l.split()[-1]) for l in text.splitlines() "
                "if l.startswith('muzero_actor_games_pushed_total ')))")


def measured(timings: dict[str, float], name: str, since: float) -> None:
    timings[name] = round(time.monotonic() - since, 1)
    print(f"swarm nodes: {name}: {timings[name]} s", flush=True)


@pytest.fixture
def nodes():
    skip_without_namespaces("no network namespaces here for the nodes")
    cluster = SwarmNodes(3).open()
    try:
        yield cluster
    finally:
        cluster.close()


class StackView:
    """The deployed stack as the manager sees it, and its containers on whichever node runs them."""

    def __init__(self, nodes: SwarmNodes) -> None:
        self.nodes = nodes
        self.hostnames = nodes.node_ids()

    def engine_of(self, task: dict) -> NodeEngine:
        name = self.hostnames[task["NodeID"]]
        return next(e for e in self.nodes.engines if e.host.name == name)

    def tasks(self, service: str) -> list[dict]:
        """The service's tasks that should be running (running or on their way)."""
        ids = self.nodes.manager.docker("service", "ps", "-q", "--no-trunc", "--filter",
                                        "desired-state=running", f"{STACK}_{service}").stdout.split()
        return json.loads(self.nodes.manager.docker("inspect", "--type", "task", *ids).stdout) if ids else []

    def running(self, service: str) -> list[dict]:
        return [t for t in self.tasks(service) if t["Status"]["State"] == "running"]

    def by_node(self, service: str) -> Counter:
        return Counter(self.hostnames[t["NodeID"]] for t in self.running(service))

    def healthy(self, task: dict) -> bool:
        container = task["Status"].get("ContainerStatus", {}).get("ContainerID")
        if not container:
            return False
        found = self.engine_of(task).docker("inspect", container, check=False)
        if found.returncode:
            return False
        return (json.loads(found.stdout)[0]["State"].get("Health") or {}).get("Status") == "healthy"

    def converged(self, wanted: dict[str, int]) -> bool:
        """Every service has its replicas running, each task's container healthy."""
        for service, count in wanted.items():
            running = self.running(service)
            if len(running) != count or not all(self.healthy(t) for t in running):
                return False
        return True

    def not_converged(self, wanted: dict[str, int]) -> str:
        listing = self.nodes.manager.docker("service", "ps", f"{STACK}_actor", check=False).stdout
        return listing + "\n".join(f"{s}: {len(self.running(s))}/{n} running" for s, n in wanted.items())

    @staticmethod
    def address(task: dict) -> str:
        (attachment,) = [a for a in task["NetworksAttachments"]
                         if a["Network"]["Spec"]["Name"] == f"{STACK}_default"]
        return attachment["Addresses"][0].split("/")[0]

    def container(self, service: str) -> tuple[NodeEngine, str]:
        (task,) = self.running(service)
        return self.engine_of(task), task["Status"]["ContainerStatus"]["ContainerID"]

    def exec(self, service: str, *command: str) -> str:
        engine, container = self.container(service)
        return engine.docker("exec", container, *command, timeout=60).stdout

    def redis(self, *args: str) -> str:
        return self.exec("redis", "redis-cli", *args).strip()

    def games(self) -> tuple[int, list[tuple[str, str]]]:
        """(keys in the index, [(game key, actor id)] in the order list)."""
        indexed, *lines = self.redis("EVAL", GAME_KEYS, "1", PREFIX).splitlines()
        return int(indexed), [tuple(line.split(" ", 1)) for line in lines if line]

    def evaluator_rows(self) -> int:
        return max(0, len(self.exec("evaluator", "cat", "/data/out/eval.csv").splitlines()) - 1)

    def prometheus(self, expr: str) -> list[dict]:
        return prometheus_query(PROMETHEUS_PORT, expr, host=self.nodes.manager.host.address)

    def value(self, expr: str) -> float:
        try:
            result = self.prometheus(expr)
        except OSError:
            return 0.0
        return float(result[0]["value"][1]) if result else 0.0

    def actors_scraped(self) -> bool:
        """Prometheus scrapes exactly the running actor tasks' addresses, each one `up`."""
        try:
            result = self.prometheus('up{job="actor"}')
        except OSError:
            return False
        up = {r["metric"]["instance"].rsplit(":", 1)[0] for r in result if r["value"][1] == "1"}
        return up == {self.address(t) for t in self.running("actor")} and len(up) == ACTORS

    def jobs_scraped(self, jobs: tuple[str, ...]) -> bool:
        """Prometheus scrapes one target of each job, and it is `up`."""
        try:
            return all([r["value"][1] for r in self.prometheus(f'up{{job="{job}"}}')] == ["1"]
                       for job in jobs)
        except OSError:
            return False

    def env_steps_per_worker(self) -> dict[str, float]:
        node_of = {self.address(t): self.hostnames[t["NodeID"]] for t in self.running("actor")}
        rates: Counter = Counter()
        for r in self.prometheus("muzero_actor_env_steps_per_second"):
            node = node_of.get(r["metric"]["instance"].rsplit(":", 1)[0])
            if node:
                rates[node] += round(float(r["value"][1]), 1)
        return dict(rates)


def deploy(nodes: SwarmNodes, image_variables: dict[str, str], tmp_path: Path) -> None:
    stack = swarm_stack_module().stack_file(without=["grafana"], constraints=CONSTRAINTS)
    for service in stack["services"].values():
        if "healthcheck" in service:
            # three nodes' services share this machine's 2 cores, beside other work: at nice 19
            # `muzero health` (0.5 s of CPU alone) was seen taking 15 to 18 s, past the file's 8 s,
            # and Swarm then replaced actors that were playing well
            service["healthcheck"]["timeout"] = HEALTH_TIMEOUT
    stack_file = tmp_path / "stack.yml"
    stack_file.write_text(yaml.safe_dump(stack, sort_keys=False))
    env = compose_env({**image_variables, "MUZERO_SET": SMALL_SET, "MUZERO_ACTORS": str(ACTORS),
                       "PROMETHEUS_PORT": str(PROMETHEUS_PORT)})
    docker("-H", f"unix://{nodes.manager.socket}", "stack", "deploy", "--resolve-image", "never",
           "-c", str(stack_file), STACK, env=env)


def acknowledged_by_actors(view: StackView, engine: NodeEngine) -> dict[str, float]:
    """Container hostname -> games replay acknowledged to it, for every actor on that node."""
    found = {}
    for task in view.running("actor"):
        if view.engine_of(task) is engine:
            container = task["Status"]["ContainerStatus"]["ContainerID"]
            hostname, pushed = engine.docker("exec", container, "python", "-c", ACKNOWLEDGED,
                                             timeout=60).stdout.split()
            found[hostname] = float(pushed)
    return found


def training(view: StackView) -> tuple[float, float]:
    return (view.value("muzero_learner_training_step"), view.value("muzero_learner_weights_version"))


def swarm_stack_module():
    sys.path.insert(0, str(REPO / "deploy"))
    try:
        import swarm_stack
    finally:
        sys.path.remove(str(REPO / "deploy"))
    return swarm_stack


def test_swarm_stack_constraints_add_to_the_state_constraint() -> None:
    swarm_stack = swarm_stack_module()
    stack = swarm_stack.stack_file(without=["grafana"], constraints=CONSTRAINTS)
    assert stack["services"]["actor"]["deploy"]["placement"]["constraints"] == ["node.role == worker"]
    assert stack["services"]["reanalyze"]["deploy"]["placement"]["constraints"] == ["node.role == manager"]
    assert stack["services"]["learner"]["deploy"]["placement"]["constraints"] == [
        "${MUZERO_STATE_CONSTRAINT:-node.role == manager}"]
    assert swarm_stack.parse_constraint("actor=node.labels.zone == b") == ("actor", "node.labels.zone == b")
    with pytest.raises(KeyError, match="nosuch"):
        swarm_stack.stack_file(constraints=[("nosuch", "node.role == worker")])


# nodes first: where namespaces cannot be had the test is skipped before any image is built
def test_stack_on_three_swarm_nodes_survives_losing_a_worker(nodes: SwarmNodes, image_variables,
                                                             tmp_path) -> None:
    timings: dict[str, float] = {}
    figures: dict[str, object] = {}
    started = time.monotonic()
    nodes.form_swarm()
    measured(timings, "swarm formed (3 nodes ready)", started)
    loading = time.monotonic()
    # the workers run actors only: the image without PyTorch; the manager every image (one
    # stream, the layers the two project images share once); both at the same time
    everything = [image_variables[name] for name in ("MUZERO_SEARCH_IMAGE", "MUZERO_IMAGE", "REDIS_IMAGE",
                                                     "PROMETHEUS_IMAGE")]
    with ThreadPoolExecutor(2) as pool:
        loads = [pool.submit(nodes.load_images, [image_variables["MUZERO_SEARCH_IMAGE"]], nodes.workers),
                 pool.submit(nodes.load_images, everything, [nodes.manager])]
        for load in loads:
            load.result()
    measured(timings, "images loaded into the nodes", loading)

    deployed = time.monotonic()
    deploy(nodes, image_variables, tmp_path)
    view = StackView(nodes)
    wanted = {name: 1 for name in ON_MANAGER} | {"actor": ACTORS}
    wait_until(lambda: view.converged(wanted), 360, "every task running and healthy",
               problem=lambda: view.not_converged(wanted))
    measured(timings, "stack converged, every task healthy", deployed)
    manager, (worker_a, worker_b) = nodes.manager.host.name, [w.host.name for w in nodes.workers]
    for service in ON_MANAGER:
        assert view.by_node(service) == {manager: 1}, service
    spread = view.by_node("actor")
    assert set(spread) == {worker_a, worker_b} and sum(spread.values()) == ACTORS, spread
    figures["actors per node"] = dict(spread)
    wait_until(view.actors_scraped, 180, "Prometheus scraping the 8 actor tasks through Swarm DNS",
               problem=lambda: json.dumps(view.prometheus('up{job="actor"}')))
    # each job's DNS discovery refreshes on its own 15 s timer: the actors' being scraped says
    # nothing of the learner's, whose first lookup may have come before its task had a record
    jobs = ON_MANAGER[1:5]
    wait_until(lambda: view.jobs_scraped(jobs), 60, f"Prometheus scraping {', '.join(jobs)}, one target each",
               problem=lambda: json.dumps({job: view.prometheus(f'up{{job="{job}"}}') for job in jobs}))
    measured(timings, "8 actors scraped", deployed)

    first_version = wait_until(lambda: training(view)[1], 240, "a weights version")
    wait_until(lambda: training(view)[0] > 0 and training(view)[1] > first_version, 300,
               "training: the step and the weights version growing")
    wait_until(view.evaluator_rows, 300, "a row in the evaluator's eval.csv")
    measured(timings, "training, evaluated", deployed)
    assert view.games()[1], "no game in Redis"
    time.sleep(6)  # a fresh env steps/s window on every actor
    figures["env steps/s per worker, 4 + 4 actors"] = view.env_steps_per_worker()

    # a worker is lost: off the network first (nothing it sends arrives any more), then its
    # engine and every process on it SIGKILLed, as a machine losing power
    victim, survivor = nodes.workers[1], nodes.workers[0]
    step_before, version_before = training(view)
    lost_at = time.monotonic()
    victim.host.cut_link()
    time.sleep(1)  # a reply in flight when the link went is not an acknowledgement
    acknowledged = acknowledged_by_actors(view, victim)
    victim.kill()
    _, keys_before = view.games()
    assert len(acknowledged) == spread[victim.host.name]
    wait_until(lambda: {n["Description"]["Hostname"]: n["Status"]["State"] for n in nodes.nodes()}
               [victim.host.name] == "down", 120, "the manager marking the lost node down", interval=1)
    measured(timings, "lost node marked down", lost_at)
    wait_until(lambda: view.by_node("actor") == {survivor.host.name: ACTORS}, 240,
               "all 8 actors running on the other worker", interval=1,
               problem=lambda: view.not_converged({"actor": ACTORS}))
    measured(timings, "its actors running on the other worker", lost_at)
    wait_until(view.actors_scraped, 240, "Prometheus scraping the 8 actors again")
    measured(timings, "8 actors scraped again", lost_at)
    new_actors = {t["Status"]["ContainerStatus"]["ContainerID"][:12] for t in view.running("actor")}

    def games_from_new_actors() -> int:
        return sum(1 for _, actor in view.games()[1] if actor.rsplit("-", 1)[0] in new_actors)

    wait_until(lambda: training(view)[0] > step_before and training(view)[1] > version_before
               and games_from_new_actors() > 0, 300, "training going on, with games of the moved actors")
    measured(timings, "training on after the loss", lost_at)
    time.sleep(6)
    figures["env steps/s per worker, 8 actors on one"] = view.env_steps_per_worker()
    step_after, version_after = training(view)
    indexed, keys_after = view.games()

    # nothing acknowledged is lost, nothing is stored twice
    counts = Counter(key for key, _ in keys_after)
    assert not [k for k, n in counts.items() if n > 1], "a game stored twice"
    assert indexed == len(keys_after)
    assert {k for k, _ in keys_before} <= set(counts), "games lost"
    stored = {host: sum(1 for _, actor in keys_after if actor.rsplit("-", 1)[0] == host)
              for host in acknowledged}
    for host, count in acknowledged.items():
        assert stored[host] >= count, (host, count, stored[host])
    figures["lost node's actors: acknowledged / stored"] = (sum(acknowledged.values()), sum(stored.values()))
    figures["learner step, version: before / after the loss"] = ((step_before, version_before),
                                                                  (step_after, version_after))
    figures["games in Redis: at the loss / after"] = (len(keys_before), len(keys_after))

    # the node comes back: its engine again on the same state, its link up; it rejoins the
    # Swarm as the same node and takes new work (Swarm does not move running tasks back)
    back = time.monotonic()
    victim.host.restore_link()
    victim.start()
    wait_until(lambda: nodes.nodes_ready() == 3, 120, "the node ready again", interval=1,
               problem=lambda: nodes.manager.docker("node", "ls").stdout)
    measured(timings, "lost node rejoined, ready", back)
    nodes.manager.docker("service", "scale", "--detach", f"{STACK}_actor={ACTORS + 1}")

    def started_on_victim() -> bool:  # its container started (health comes later: not waited for)
        return any(view.hostnames.get(t.get("NodeID", "")) == victim.host.name  # no node while pending
                   and t["Status"]["State"] in ("starting", "running") for t in view.tasks("actor"))

    wait_until(started_on_victim, 180, "a new actor started on the rejoined node",
               problem=lambda: view.not_converged({"actor": ACTORS + 1}))
    measured(timings, "a 9th actor started on it", back)
    print(f"swarm nodes: timings {json.dumps(timings)}", flush=True)
    print(f"swarm nodes: figures {json.dumps(figures)}", flush=True)
