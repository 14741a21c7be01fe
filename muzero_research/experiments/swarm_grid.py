"""`muzero experiment GRID --swarm`: the grid's runs as Docker Swarm jobs, driven from the manager.

The docker CLI talks to the Swarm manager that DOCKER_HOST names (or this machine's engine). For
a grid it creates, all labelled `muzero.grid=<id>`:

- an overlay network `mzg-<id>`, and on it the grid's Redis (`mzg-<id>-redis`, on a manager, its
  AOF on a volume there, its port published on that node only) which holds each run's config,
  state and last snapshot (grid_store);
- per run and attempt, a one-task service (`mzg-<id>-<run>-a<N>`) of the project image running
  swarm_job: the run's own `muzero train` command and seed, placed on the workers by Swarm, at
  most --parallel at once.

This process polls the jobs' tasks, the nodes and the store every couple of seconds. A run whose
outcome reached the store is collected: its folder, as the job pushed it, swapped into the same
place as the local mode's (OUT/runs/...), so `muzero report`, `--status` and the resume logic read
it unchanged. A run whose task is on a node the manager marks down (or whose task ended without
an outcome) gets a new attempt: a new job, which resumes from the last snapshot that reached the
manager, or starts again if none did; the store fences the old attempt off, so nothing is counted
twice. Ctrl-C stops every job (each checkpoints and sends its folder back); when the invocation
ends, its network, Redis and volume are removed: everything a later invocation needs is in OUT.
If this process is killed instead, the jobs go on and the next invocation adopts them."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import redis
import yaml

from muzero_core.config import ConfigError
from muzero_research.experiments import grid_store, run_snapshot
from muzero_research.experiments.grid import RunSpec
from muzero_research.experiments.grid_progress import DONE, QUEUED, RUNNING, GridProgress
from muzero_research.experiments.run_process import checkpoint_step, prepare_fresh

if TYPE_CHECKING:
    from muzero_research.experiment_command import GridOutcome

LABEL = "muzero.grid"
STATE_FILE = "swarm.yaml"  # in OUT: the grid's id and where its Redis is, for --status and reruns
POLL_S = 2.0
MAX_ATTEMPTS = 5
STOP_GRACE_S = 120
POLL_FAILURES = 15  # polls in a row that may fail (30 s) before the client gives up
PLACEMENT_WAIT_S = 60.0  # a job not placed for this long is said, with Swarm's reason
SILENT_S = 30.0  # a job pushes every couple of seconds: this long without a word, it is gone
REDIS_START_S = 180.0
ENDED = ("complete", "failed", "rejected", "shutdown", "orphaned", "remove")


class SwarmError(ConfigError):
    """A docker command against the manager failed; the message has its output (a ConfigError:
    the command ends with that one line, exit status 2)."""


@dataclass(frozen=True)
class SwarmOptions:
    parallel: int
    image: str
    redis_image: str
    constraint: str
    port: int
    address: str | None = None  # where this machine reaches the manager's published port


class Docker:
    """The docker CLI, against the engine DOCKER_HOST names (as every docker command here)."""

    def __init__(self) -> None:
        found = shutil.which("docker")
        if found is None:
            raise ConfigError("--swarm: no `docker` command on PATH (the grid drives the Swarm "
                              "manager through it; DOCKER_HOST names the manager)")
        self.executable = found

    def __call__(self, *args: str, check: bool = True, timeout: float = 120) -> str:
        try:
            done = subprocess.run([self.executable, *args], capture_output=True, text=True,
                                  timeout=timeout)
        except subprocess.TimeoutExpired as exc:
            raise SwarmError(f"docker {' '.join(args[:3])}: no answer in {timeout:.0f} s") from exc
        if check and done.returncode:
            raise SwarmError(f"docker {' '.join(args[:3])}: {(done.stderr or done.stdout).strip()[-800:]}")
        return done.stdout

    def exists(self, kind: str, name: str) -> bool:
        try:
            return subprocess.run([self.executable, kind, "inspect", name], capture_output=True,
                                  timeout=60).returncode == 0
        except subprocess.TimeoutExpired as exc:
            raise SwarmError(f"docker {kind} inspect {name}: no answer in 60 s") from exc


def grid_id(out: Path) -> str:
    """A short id of the grid's output folder: two grids on one Swarm never share a name."""
    return hashlib.sha1(str(out.absolute()).encode()).hexdigest()[:10]


def run_key(spec: RunSpec, runs_root: Path) -> str:
    return spec.run_dir.relative_to(runs_root).as_posix()


@dataclass
class GridServices:
    """The grid's network, Redis and jobs on the Swarm."""
    docker: Docker
    id: str
    options: SwarmOptions

    @property
    def network(self) -> str:
        return f"mzg-{self.id}"

    @property
    def redis_service(self) -> str:
        return f"mzg-{self.id}-redis"

    @property
    def job_url(self) -> str:
        return f"redis://{self.redis_service}:6379/0"

    def job_name(self, run: str, attempt: int) -> str:
        return f"mzg-{self.id}-{hashlib.sha1(run.encode()).hexdigest()[:8]}-a{attempt}"

    def check_manager(self) -> None:
        try:
            state = self.docker("info", "--format",
                                "{{.Swarm.LocalNodeState}} {{.Swarm.ControlAvailable}}").split()
        except SwarmError as exc:
            raise ConfigError(f"--swarm: no Docker engine answers where DOCKER_HOST points "
                              f"({os.environ.get('DOCKER_HOST') or 'this machine'}): {exc}") from exc
        if state != ["active", "true"]:
            raise ConfigError("--swarm: the engine DOCKER_HOST names is not a Swarm manager "
                              f"(swarm state {' '.join(state) or 'unknown'}): point DOCKER_HOST at a "
                              "manager, or `docker swarm init` here")

    def redis_address(self) -> str | None:
        """The address of the node that runs the grid's Redis (its port is published there)."""
        if self.options.address:
            return self.options.address
        task = self.tasks([self.redis_service]).get(self.redis_service)
        if not task or task["Status"]["State"] != "running":
            return None
        (node,) = json.loads(self.docker("node", "inspect", task["NodeID"]))
        # a manager's Status.Addr may read 0.0.0.0 or 127.0.0.1; its Raft address is the one
        # the other nodes reach it at
        address = (node.get("ManagerStatus") or {}).get("Addr", "").rsplit(":", 1)[0]
        if address in ("", "0.0.0.0", "127.0.0.1"):
            address = node.get("Status", {}).get("Addr", "")
        return address if address not in ("", "0.0.0.0") else None

    def start(self) -> str:
        """The network and Redis (created if missing); returns the URL this machine reaches it at."""
        self.check_manager()
        for image in (self.options.image, self.options.redis_image):
            if not self.docker.exists("image", image):
                print(f"--swarm: this manager has no image {image}: every node that runs a task of "
                      "it must have it or pull it (`muzero images`, or a registry)", file=sys.stderr)
        labels = ["--label", f"{LABEL}={self.id}"]
        if not self.docker.exists("network", self.network):
            self.docker("network", "create", "--driver", "overlay", "--attachable", *labels, self.network)
        if not self.docker.exists("service", self.redis_service):
            # published on its node only and resolved by name without a virtual IP: a kernel
            # without IPVS runs it too (deploy/swarm_stack.py makes the same two choices)
            self.docker("service", "create", "--detach", "--no-resolve-image", "--name",
                        self.redis_service, *labels, "--network", self.network, "--endpoint-mode", "dnsrr",
                        "--constraint", "node.role == manager",
                        "--publish", f"mode=host,target=6379,published={self.options.port}",
                        "--mount", f"type=volume,source={self.redis_service},target=/data",
                        self.options.redis_image, "redis-server", "--appendonly", "yes",
                        "--appendfsync", "everysec", "--save", "", "--dir", "/data",
                        "--protected-mode", "no")
        deadline = time.monotonic() + REDIS_START_S
        problem: object = "its task is not running yet"
        while time.monotonic() < deadline:
            task = self.tasks([self.redis_service]).get(self.redis_service)
            if task and task["Status"]["State"] in ("failed", "rejected"):
                problem = task["Status"].get("Err") or task["Status"]["State"]
                raise SwarmError(f"the grid's Redis ({self.redis_service}) could not start: {problem}")
            address = self.redis_address()
            if address is not None:
                url = f"redis://{address}:{self.options.port}/0"
                try:
                    redis.Redis.from_url(url, socket_timeout=10, socket_connect_timeout=5).ping()
                    return url
                except redis.RedisError as exc:
                    problem = f"{url}: {exc}"
            time.sleep(1)
        raise SwarmError(f"the grid's Redis ({self.redis_service}) did not answer in "
                         f"{REDIS_START_S:.0f} s ({problem})")

    def start_job(self, run: str, attempt: int) -> str:
        name = self.job_name(run, attempt)
        self.docker(
            # the image as the nodes have it: a registry is asked only where a node must pull it
            # one replica that Swarm never restarts (a new attempt is this process's decision, fenced
            # in Redis); not --mode replicated-job, whose containers Docker 20.10 leaves on the
            # workers after `service rm` (moby issues 42789, 44312): a replicated service's go
            "service", "create", "--detach", "--no-resolve-image", "--name", name, "--mode", "replicated",
            "--replicas", "1", "--restart-condition", "none",
            "--label", f"{LABEL}={self.id}", "--label", f"{LABEL}.run={run}",
            "--label", f"{LABEL}.attempt={attempt}", "--network", self.network, "--endpoint-mode", "dnsrr",
            "--constraint", self.options.constraint, "--init", "--no-healthcheck",
            "--stop-grace-period", f"{STOP_GRACE_S}s",
            "--env", "MUZERO_TASK_ID={{.Task.ID}}", "--env", "MUZERO_NODE={{.Node.Hostname}}",
            "--entrypoint", "python", self.options.image, "-m", "muzero_research.experiments.swarm_job",
            "--redis", self.job_url, "--grid", self.id, "--run", run, "--attempt", str(attempt))
        return name

    def jobs(self) -> dict[str, dict[str, str]]:
        """The grid's job services: name -> labels."""
        names = self.docker("service", "ls", "--filter", f"label={LABEL}={self.id}",
                            "--format", "{{.Name}}").split()
        names = [n for n in names if n != self.redis_service]
        if not names:
            return {}
        found = json.loads(self.docker("service", "inspect", *names))
        return {s["Spec"]["Name"]: s["Spec"].get("Labels") or {} for s in found}

    def tasks(self, services: list[str]) -> dict[str, dict[str, Any]]:
        """Each service's newest task (services with none yet are left out)."""
        if not services:
            return {}
        listed = self.docker("service", "inspect", "--format", "{{.ID}} {{.Spec.Name}}", *services,
                             check=False).split()
        names = dict(zip(listed[::2], listed[1::2]))
        ids = self.docker("service", "ps", "-q", "--no-trunc", *names.values(), check=False).split()
        tasks = json.loads(self.docker("inspect", "--type", "task", *ids, check=False) or "[]") if ids else []
        newest: dict[str, dict[str, Any]] = {}
        for task in tasks:
            name = names.get(task.get("ServiceID", ""))
            if name and (name not in newest or task["Meta"]["CreatedAt"] > newest[name]["Meta"]["CreatedAt"]):
                newest[name] = task
        return newest

    def nodes(self) -> dict[str, tuple[str, str]]:
        """Node id -> (hostname, state: ready / down / ...)."""
        lines = self.docker("node", "ls", "--format", "{{.ID}} {{.Hostname}} {{.Status}}").splitlines()
        found = {}
        for line in lines:
            parts = line.split()
            if len(parts) >= 3:
                found[parts[0]] = (parts[1], parts[2].lower())
        return found

    def logs(self, service: str, lines: int = 15) -> str:
        """The end of a job's output (the manager fetches it from the node that ran it)."""
        try:  # the job logs to stderr, which `docker service logs` passes on as its own
            text = subprocess.run([self.docker.executable, "service", "logs", "--raw", "--tail", str(lines),
                                   service], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  timeout=30).stdout
        except subprocess.TimeoutExpired:
            return ""
        return "\n".join(f"    {line}" for line in text.strip().splitlines())

    def remove(self, *services: str) -> None:
        if services:
            self.docker("service", "rm", *services, check=False)

    def stop_all(self) -> None:
        """The jobs, Redis, the network and Redis's volume: nothing of the grid stays."""
        self.remove(*self.jobs())
        if self.docker.exists("service", self.redis_service):
            self.remove(self.redis_service)
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            self.docker("network", "rm", self.network, check=False)
            self.docker("volume", "rm", "-f", self.redis_service, check=False)
            if not (self.docker.exists("network", self.network)
                    or self.docker.exists("volume", self.redis_service)):
                return
            time.sleep(1)


# the grid's state in OUT ---------------------------------------------------------------------
def read_state(out: Path) -> dict[str, Any]:
    path = out / STATE_FILE
    try:
        data = yaml.safe_load(path.read_text()) if path.is_file() else None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not readable as YAML ({exc}): remove it (the runs are kept)") from exc
    return data if isinstance(data, dict) else {}


def write_state(out: Path, **values: Any) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / STATE_FILE).write_text(yaml.safe_dump({**read_state(out), **values}, sort_keys=False))


# the scheduler -------------------------------------------------------------------------------
@dataclass
class _Job:
    spec: RunSpec
    run: str
    attempt: int
    service: str
    started: float = field(default_factory=time.monotonic)
    node: str = ""


def _local_snapshot(spec: RunSpec) -> tuple[int, bytes] | None:
    """What the local folder gives a new job to resume from (a stopped or collected run's)."""
    step = checkpoint_step(spec.run_dir)
    if step is None:
        return None
    found = run_snapshot.consistent_snapshot(spec.run_dir, spec.config)
    return found or (step, run_snapshot.pack(spec.run_dir, step, spec.config.pretrain_steps))


def _config_yaml(spec: RunSpec) -> str:
    """The run's config as its job trains it: this invocation's (its --steps and --set)."""
    return yaml.safe_dump(spec.config.to_dict(), sort_keys=False)


class SwarmGrid:
    def __init__(self, specs: list[RunSpec], runs_root: Path, out: Path, options: SwarmOptions,
                 quiet: bool) -> None:
        from muzero_research.experiment_command import GridOutcome

        self.specs, self.runs_root, self.out, self.options = specs, runs_root, out, options
        self.id = read_state(out).get("grid_id") or grid_id(out)
        self.services = GridServices(Docker(), self.id, options)
        self.outcome = GridOutcome()
        self.quiet = quiet
        self.running: dict[str, _Job] = {}
        self.pending: list[tuple[RunSpec, str]] = []
        self.attempts: dict[str, int] = {}
        self.pending_since: dict[str, float] = {}  # job -> when its task was first seen unplaced
        self.progress: GridProgress  # once the Swarm answers
        self.store: grid_store.GridStore

    def run(self) -> GridOutcome:
        from muzero_research.experiment_command import plan

        plans = {spec.key: plan(spec) for spec in self.specs}  # a config mismatch before anything starts
        if all(how == "finished" for how in plans.values()) and not read_state(self.out).get("redis_url"):
            self.outcome.skipped.extend(self.specs)  # nothing for the Swarm to do, nothing of it left
            print(f"all {len(self.specs)} runs already finished: skipped", file=sys.stderr)
            return self.outcome
        url = self.services.start()  # the Swarm and its images checked before anything is said
        self.progress = GridProgress([s.key for s in self.specs], sum(s.total_steps for s in self.specs),
                                     self.quiet)
        write_state(self.out, grid_id=self.id, redis_service=self.services.redis_service,
                    redis_url=url, image=self.options.image)
        self.store = grid_store.GridStore.connect(url, self.id)
        try:
            self._schedule(plans)
        except KeyboardInterrupt:
            self.outcome.interrupted = True
            self.progress.say(f"interrupted: stopping {len(self.running)} jobs (each writes a checkpoint "
                              "and sends its folder back; run the same command again to continue)")
            self._stop_all()
        except (SwarmError, redis.RedisError) as exc:
            # the jobs go on, their snapshots in the grid's Redis: the next invocation adopts them
            raise SwarmError(f"{exc} (the grid's jobs and Redis are left running: the same command "
                             "again adopts them)") from exc
        finally:
            self.progress.close()
        if not self.running:
            self.services.stop_all()
            write_state(self.out, redis_url=None)
        return self.outcome

    def _schedule(self, plans: dict[str, str]) -> None:
        from muzero_research.experiment_command import finish, is_finished

        jobs = self.services.jobs()
        adopted: set[str] = set()
        for spec in self.specs:
            run = run_key(spec, self.runs_root)
            if plans[spec.key] == "finished":
                self.outcome.skipped.append(spec)
                self.progress.states[spec.key] = DONE
                self.progress.advance(spec.key, spec.total_steps)
                continue
            record = self.store.record(run)
            if record.state in grid_store.FINAL_STATES and record.attempt:
                # an outcome the last invocation did not see (it was killed): a finished run is
                # counted now; a stopped or failed one resumes from its folder, as locally
                blob = self.store.snapshot(run)
                if blob:
                    run_snapshot.unpack(blob, spec.run_dir)
                if record.state == grid_store.FINISHED and is_finished(spec):
                    finish(self.outcome, self.progress, spec, 0.0, f" on {record.node}")
                    continue
            job = next((name for name, labels in jobs.items() if labels.get(f"{LABEL}.run") == run
                        and labels.get(f"{LABEL}.attempt") == str(record.attempt)), None)
            if job is not None and record.state in (grid_store.QUEUED, grid_store.RUNNING):
                adopted.add(job)
                self.running[run] = _Job(spec, run, record.attempt, job)
                self.progress.change(spec.key, RUNNING, f"running {spec.key}: adopted attempt "
                                     f"{record.attempt} (step {record.step})")
                continue
            self._register(spec, run)
            self.pending.append((spec, run))
        self.services.remove(*(name for name in jobs if name not in adopted))  # of runs no longer wanted
        if self.outcome.skipped:
            self.progress.say(f"{len(self.outcome.skipped)} of {len(self.specs)} runs already "
                              "finished: skipped")
        failures = 0
        while self.pending or self.running:
            while self.pending and len(self.running) < self.options.parallel:
                spec, run = self.pending.pop(0)
                self._start(spec, run)
            time.sleep(POLL_S)
            try:
                self._poll()
                failures = 0
            except (SwarmError, redis.RedisError) as exc:
                failures += 1  # a manager or Redis busy for a moment: the next poll tries again
                if failures >= POLL_FAILURES:
                    raise SwarmError(f"{failures} polls in a row failed, the last: {exc}") from exc
                self.progress.say(f"the Swarm or the grid's Redis did not answer ({exc}): trying again")

    def _register(self, spec: RunSpec, run: str) -> None:
        from muzero_research.experiment_command import plan

        if plan(spec) == "fresh":
            prepare_fresh(spec.run_dir, spec.config)  # seed<S>.yaml beside the folder, as locally
            snapshot = None
        else:
            snapshot = _local_snapshot(spec)
        self.store.register(run, _config_yaml(spec), spec.total_steps, snapshot)
        self.progress.advance(spec.key, snapshot[0] if snapshot else 0)

    def _start(self, spec: RunSpec, run: str, why: str = "") -> None:
        attempt = self.store.new_attempt(run)
        if not attempt:  # its outcome came in after the last look: collected at the next poll
            self.running[run] = _Job(spec, run, self.store.record(run).attempt, "")
            return
        self.attempts[run] = self.attempts.get(run, 0) + 1
        service = self.services.start_job(run, attempt)
        self.running[run] = _Job(spec, run, attempt, service)
        record = self.store.record(run)
        start = f"from step {record.snapshot_step}" if record.snapshot_step else "from the start"
        self.progress.change(spec.key, QUEUED, f"queued {spec.key} as job {service} ({start}){why}")

    def _poll(self) -> None:
        jobs = list(self.running.values())
        # the tasks first, then the store: a task that has ended pushed its outcome before
        tasks = self.services.tasks([j.service for j in jobs if j.service])
        nodes = self.services.nodes()
        records = self.store.records([j.run for j in jobs])
        for job in jobs:
            record = records[job.run]
            self.progress.advance(job.spec.key, min(record.step, job.spec.total_steps))
            if record.attempt == job.attempt and record.state in grid_store.FINAL_STATES:
                self._ended(job, record)
                continue
            task = tasks.get(job.service)
            if task is None:
                continue
            host, node_state = nodes.get(task.get("NodeID", ""), ("", ""))
            state = task["Status"]["State"]
            if host and node_state == "down":
                self._retry(job, f"node {host} lost")
            elif state in ENDED:
                error = task["Status"].get("Err") or task["Status"].get("Message") or state
                logs = self.services.logs(job.service)
                self._retry(job, f"its task {state} without an outcome ({error})"
                            + (f"; the end of its log:\n{logs}" if logs else ""))
            elif state in ("new", "pending", "assigned"):
                since = self.pending_since.setdefault(job.service, time.monotonic())
                if time.monotonic() - since > PLACEMENT_WAIT_S and job.node != "?":
                    job.node = "?"  # said once
                    why = task["Status"].get("Err") or task["Status"].get("Message") or state
                    self.progress.say(f"{job.spec.key}: its job is not placed after "
                                      f"{PLACEMENT_WAIT_S:.0f} s ({why}); --constraint is "
                                      f"{self.options.constraint!r}")
            elif state == "running" and record.state == grid_store.RUNNING and job.node != host:
                job.node = host
                self.progress.change(job.spec.key, RUNNING, f"running {job.spec.key} on {host} "
                                     f"(attempt {job.attempt})")

    def _retry(self, job: _Job, why: str) -> None:
        self.running.pop(job.run)
        self.services.remove(job.service)
        self._again(job, f"; attempt {job.attempt} ended: {why}", why)

    def _again(self, job: _Job, line: str, why: str) -> None:
        """A new attempt at the run, up to MAX_ATTEMPTS (then it has failed)."""
        from muzero_research.experiment_command import fail

        if self.attempts.get(job.run, 1) >= MAX_ATTEMPTS:
            fail(self.outcome, self.progress, job.spec, why,
                 f"FAILED {job.spec.key}: {why}, after {MAX_ATTEMPTS} attempts")
            return
        self._start(job.spec, job.run, line)

    def _ended(self, job: _Job, record: grid_store.RunRecord) -> None:
        """The job's outcome reached the store: its folder into OUT/runs, the run counted once."""
        from muzero_research.experiment_command import fail, finish, is_finished

        self.running.pop(job.run, None)
        if job.service:
            self.services.remove(job.service)
        blob = self.store.snapshot(job.run)
        if blob:
            run_snapshot.unpack(blob, job.spec.run_dir)
        where = f" on {record.node}" if record.node else ""
        wall = time.monotonic() - job.started
        if record.state == grid_store.FINISHED and is_finished(job.spec):
            finish(self.outcome, self.progress, job.spec, wall, where)
        elif record.state == grid_store.STOPPED and not self.outcome.interrupted:
            # stopped, but not by this grid (a node drained, its engine restarted): again
            self._again(job, f"; attempt {job.attempt}{where} was {record.detail}", record.detail)
        elif record.state == grid_store.STOPPED:
            self.progress.change(job.spec.key, QUEUED, f"stopped {job.spec.key}{where} at step "
                                 f"{checkpoint_step(job.spec.run_dir)}: its folder is back, to resume")
        else:
            log_path = job.spec.run_dir / "train.log"
            first = (record.detail.splitlines()[0] if record.detail
                     else f"{record.state} at step {record.step}")
            fail(self.outcome, self.progress, job.spec, f"{first}; log {log_path}",
                 f"FAILED {job.spec.key}{where}: {record.detail or first}")

    def _stop_all(self) -> None:
        jobs = list(self.running.values())
        self.services.remove(*(j.service for j in jobs if j.service))  # SIGTERM each: a checkpoint
        deadline = time.monotonic() + STOP_GRACE_S + 30
        while self.running and time.monotonic() < deadline:
            time.sleep(POLL_S)
            records = self.store.records(list(self.running))
            now = self.store.now()
            for job in list(self.running.values()):
                record = records[job.run]
                if record.attempt == job.attempt and record.state in grid_store.FINAL_STATES:
                    self._ended(_Job(job.spec, job.run, job.attempt, ""), record)
                elif now - record.updated > SILENT_S:
                    # gone without a word (its node lost too): its last snapshot comes here
                    self.running.pop(job.run)
                    blob = self.store.snapshot(job.run)
                    if blob:
                        run_snapshot.unpack(blob, job.spec.run_dir)
        if self.running:
            self.progress.say(f"{len(self.running)} jobs still stopping after {STOP_GRACE_S + 30} s: "
                              "they and the grid's Redis are left; the same command again adopts them")


def run_swarm_grid(specs: list[RunSpec], runs_root: Path, out: Path, options: SwarmOptions,
                   quiet: bool = False) -> GridOutcome:
    """The grid on the Swarm."""
    if options.parallel < 1:
        raise ConfigError("--parallel must be at least 1")
    return SwarmGrid(specs, runs_root, out, options, quiet).run()


def live_records(specs: list[RunSpec], out: Path) -> dict[str, grid_store.RunRecord]:
    """spec.key -> the run's record in the grid's Redis, for a Swarm grid whose invocation is
    going (OUT/swarm.yaml names its Redis); {} for a local grid or one whose Redis is gone."""
    state = read_state(out)
    if not state.get("redis_url") or not state.get("grid_id"):
        return {}
    store = grid_store.GridStore(redis.Redis.from_url(state["redis_url"], socket_timeout=5,
                                                      socket_connect_timeout=3), state["grid_id"])
    keys = {s.key: run_key(s, out / "runs") for s in specs}
    try:
        records = store.records(list(keys.values()))
    except redis.RedisError:
        return {}
    return {key: records[run] for key, run in keys.items() if records[run].attempt}
