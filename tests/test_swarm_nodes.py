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
import os
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from cli_helpers import muzero, rows
from container_helpers import REPO, compose_env, docker, prometheus_query, wait_until
from netns_hosts import skip_without_namespaces
from swarm_nodes import NodeEngine, SwarmNodes

# the container tier: a three-node Swarm in network namespaces, one xdist worker for all such
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("host")]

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


@pytest.fixture(scope="module")
def nodes():
    skip_without_namespaces("no network namespaces here for the nodes")
    cluster = SwarmNodes(3).open()
    try:
        yield cluster
    finally:
        cluster.close()


@pytest.fixture(scope="module")
def swarm(nodes: SwarmNodes, image_variables) -> SwarmNodes:
    """The three nodes as one Swarm, with the images: the workers get the two project images
    (actors run the one without PyTorch, a grid's jobs the learner's), the manager every image;
    one `docker save` stream each (the layers the two project images share go once), both at
    the same time. Shared by this module's tests: forming it and loading the images is most of
    a test's set-up."""
    started = time.monotonic()
    nodes.form_swarm()
    print(f"swarm nodes: swarm formed (3 nodes ready): {time.monotonic() - started:.1f} s", flush=True)
    loading = time.monotonic()
    projects = [image_variables[name] for name in ("MUZERO_SEARCH_IMAGE", "MUZERO_IMAGE")]
    everything = [*projects, image_variables["REDIS_IMAGE"], image_variables["PROMETHEUS_IMAGE"]]
    with ThreadPoolExecutor(2) as pool:
        loads = [pool.submit(nodes.load_images, projects, nodes.workers),
                 pool.submit(nodes.load_images, everything, [nodes.manager])]
        for load in loads:
            load.result()
    print(f"swarm nodes: images loaded into the nodes: {time.monotonic() - loading:.1f} s", flush=True)
    return nodes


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


# a grid of `muzero experiment`: 2 variants x 2 seeds of tiny deterministic CartPole runs, each a
# Swarm job; a run's snapshot goes to the manager every couple of seconds (swarm_job)
# (~20 s a run in a container here: long enough for the cut to come mid-run)
GRID_SETTINGS = {"num_simulations": 8, "batch_size": 16, "num_envs": 4, "min_replay_positions": 64,
                 "eval_interval": 100, "eval_episodes": 2, "checkpoint_interval": 100, "unroll_steps": 3,
                 "td_steps": 5, "max_episode_steps": 60, "training_steps": 1500, "deterministic": True}
GRID = """name: swarm-tiny
base: cartpole
seeds: 2
set: {settings}
variants:
  - {{name: muzero, label: MuZero, group: default, weight: 0.0}}
  - {{name: lg-lc, label: l^g + l^c, group: hybrid, weight: 1.0,
      set: {{reconstruction_weight: 1.0, consistency_weight: 1.0}}}}
"""
GRID_PORT = 6479
TIMING_COLUMNS = {"wall_s", "steps_per_s"}


def run_files(run: Path) -> dict[str, object]:
    """What a rerun of a deterministic run repeats: eval.csv, metrics.csv without its timing
    columns, the config without its run_info (when and where it ran)."""
    config = yaml.safe_load((run / "config.yaml").read_text())
    config.pop("run_info")
    metrics = [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows(run / "metrics.csv")]
    return {"eval.csv": (run / "eval.csv").read_text(), "metrics.csv": metrics, "config.yaml": config}


def grid_leftovers(manager: NodeEngine) -> list[str]:
    """What of a grid is still on the manager: services, networks, volumes (labels and names)."""
    found = manager.docker("service", "ls", "-q", "--filter", "label=muzero.grid").stdout.split()
    found += manager.docker("network", "ls", "-q", "--filter", "label=muzero.grid").stdout.split()
    found += manager.docker("volume", "ls", "-q", "--filter", "name=mzg-").stdout.split()
    return found


def bring_back(nodes: SwarmNodes, victim: NodeEngine) -> None:
    """A lost node's engine again on the same state, its link up; it rejoins as the same node."""
    victim.host.restore_link()
    victim.start()
    wait_until(lambda: nodes.nodes_ready() == nodes.count, 120, "the node ready again", interval=1,
               problem=lambda: nodes.manager.docker("node", "ls").stdout)


def test_a_grid_on_the_swarm_gives_the_local_files_and_survives_losing_a_worker(
        swarm: SwarmNodes, image_variables, tmp_path: Path) -> None:
    from muzero_research.experiments.grid_store import RUNNING, GridStore
    from muzero_research.experiments.swarm_grid import read_state

    grid = tmp_path / "swarm-tiny.yaml"
    grid.write_text(GRID.format(settings=json.dumps(GRID_SETTINGS)))
    started = time.monotonic()
    local = muzero("experiment", str(grid), "--out", str(tmp_path / "local"), "--jobs", "2", "--quiet",
                   timeout=900)
    assert local.returncode == 0, local.stderr[-3000:]
    local_wall = time.monotonic() - started

    out, client_log = tmp_path / "swarm", tmp_path / "client.log"
    command = [sys.executable, "-m", "muzero_cli.main", "experiment", str(grid), "--out", str(out),
               "--swarm", "--parallel", "2", "--image", image_variables["MUZERO_IMAGE"],
               "--redis-image", image_variables["REDIS_IMAGE"], "--swarm-port", str(GRID_PORT), "--quiet"]
    env = {**os.environ, "DOCKER_HOST": f"unix://{swarm.manager.socket}"}
    workers = {w.host.name: w for w in swarm.workers}
    started = time.monotonic()
    victim = None
    with open(client_log, "wb") as log:
        client = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=log)
    try:
        state = wait_until(lambda: read_state(out).get("redis_url") and read_state(out), 240,
                           "the grid's Redis answering", interval=1,
                           problem=lambda: client_log.read_text()[-2000:])
        store = GridStore.connect(state["redis_url"], state["grid_id"])
        keys = [f"{group}/CartPole-v1/lr{tag}/seed{seed}"
                for group, tag in (("default", "0.0"), ("hybrid", "1.0")) for seed in (0, 1)]

        def snapshotted_on_a_worker():  # and well before its end: the cut comes mid-run
            assert client.poll() is None, "the grid ended before a job on a worker had a snapshot"
            return next((r for r in store.records(keys).values() if r.state == RUNNING and r.node in workers
                         and r.snapshot_step and r.step <= GRID_SETTINGS["training_steps"] * 0.6), None)

        record = wait_until(snapshotted_on_a_worker, 400, "a job on a worker with a snapshot on the manager",
                            interval=0.5, problem=lambda: client_log.read_text()[-2000:])
        # the worker is lost as in the stack test below: off the network, then SIGKILLed
        victim = workers[record.node]
        victim.host.cut_link()
        victim.kill()
        # the manager has not marked the node down yet (14 s or more): the store still has the
        # run there, and --status says so
        status = muzero("experiment", str(grid), "--out", str(out), "--status")
        assert f"running on {victim.host.name}, attempt 1" in status.stdout, status.stdout
        summary_line = status.stdout.splitlines()[-1]  # "D done, R running, Q queued, U unfinished"
        assert int(summary_line.split(" running")[0].split()[-1]) in (1, 2), status.stdout
        stdout, _ = client.communicate(timeout=900)
        swarm_wall = time.monotonic() - started
    finally:
        if client.poll() is None:
            client.kill()
            client.wait()
        if victim is not None:  # the next test's Swarm has its three nodes again
            bring_back(swarm, victim)
    log_text = client_log.read_text()
    assert client.returncode == 0, log_text[-3000:]
    summary = json.loads(stdout.strip().splitlines()[-1])
    assert (summary["finished"], summary["failed"]) == (4, []), summary
    assert f"node {victim.host.name} lost" in log_text, log_text[-3000:]
    print(f"swarm nodes: grid wall time: local (--jobs 2, this machine) {local_wall:.1f} s, Swarm "
          f"(--parallel 2, two workers, one lost) {swarm_wall:.1f} s", flush=True)
    print(f"swarm nodes: grid log:\n{log_text}", flush=True)

    # the moved run resumed once, from a snapshot at least as new as the one seen before the cut
    moved = (out / "runs" / record.key / "train.log").read_text()
    resumed = [int(line.split("resumed at step ")[1].split()[0]) for line in moved.splitlines()
               if "resumed at step " in line]
    assert len(resumed) == 1 and resumed[0] >= record.snapshot_step, resumed
    # every run once, with the local mode's files
    assert [row["status"] for row in rows(out / "status.csv")] == ["finished"] * 4
    for key in keys:
        assert run_files(out / "runs" / key) == run_files(tmp_path / "local" / "runs" / key), key
    curves = sorted(p.relative_to(tmp_path / "local" / "results") for p in
                    (tmp_path / "local" / "results").rglob("*.csv"))
    assert len(curves) >= 6
    for curve in curves:
        assert (out / "results" / curve).read_text() == (tmp_path / "local" / "results" / curve).read_text()
    assert (out / "results" / "report.md").is_file()
    # the grid's Redis, network, volume and jobs are gone from the manager, its containers from
    # the worker that ran them (its agent removes them once the services are gone)
    assert grid_leftovers(swarm.manager) == []
    survivor = next(w for w in swarm.workers if w is not victim)
    wait_until(lambda: not survivor.docker("ps", "-aq", "--filter", "label=com.docker.swarm.service.name")
               .stdout.split(), 60, "the grid's containers gone from the other worker", interval=1,
               problem=lambda: survivor.docker("ps", "-a", "--format", "{{.Names}} {{.Status}}").stdout
               + survivor.docker("info", "--format", "{{json .Swarm}}").stdout)
    # a second invocation finds every run finished in OUT: nothing runs again
    again = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout.strip().splitlines()[-1])["skipped"] == 4


def test_stack_on_three_swarm_nodes_survives_losing_a_worker(swarm: SwarmNodes, image_variables,
                                                             tmp_path) -> None:
    nodes = swarm
    timings: dict[str, float] = {}
    figures: dict[str, object] = {}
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
    bring_back(nodes, victim)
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
