"""Smoke test of the containers, for a machine with a Docker engine.

    python deploy/smoke.py [--timeout SECONDS] [--keep]

Builds the image (deploy/Dockerfile) with the Docker SDK, starts docker-compose.yml with 2 actors
under its own project name and free ports, waits until the evaluator has written a reward to
eval.csv and Prometheus has scraped that reward, prints both, and tears the stack down with its
volumes (unless --keep). Exit status: 0 when it worked, 1 when the stack did not get there,
2 when there is no Docker engine to use (the reason is printed).

    python deploy/smoke.py --write-stack-file stack.yml

writes docker-compose.yml as a Docker Swarm stack file (`docker stack deploy -c stack.yml muzero`)
and exits: see deploy/README.md.

Needs the `docker` Python SDK (`pip install docker`), and Docker Compose v2 (`docker compose`) or
`docker-compose` on PATH."""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request
from collections.abc import Callable, Sequence
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COMPOSE_FILE = REPO / "docker-compose.yml"
DOCKERFILE = "deploy/Dockerfile"
PROJECT = "muzero-smoke"
IMAGE = "muzero-ssl:smoke"
ACTORS = 2
# CartPole, small enough to reach a few evaluations in minutes on a laptop
SMOKE_SET = ("num_simulations=8 num_envs=4 batch_size=32 unroll_steps=5 td_steps=10 "
             "min_replay_positions=200 eval_interval=40 eval_episodes=2 checkpoint_interval=40 "
             "max_episode_steps=100")

Runner = Callable[..., subprocess.CompletedProcess]


class NoEngine(RuntimeError):
    """No Docker engine can be used here; the message says why."""


class SmokeFailed(RuntimeError):
    pass


def connect_engine(sdk=None):
    """A Docker SDK client that has answered a ping, or NoEngine with the reason."""
    if sdk is None:
        try:
            import docker as sdk
        except ImportError as exc:
            raise NoEngine("the docker Python SDK is not installed (pip install docker)") from exc
    where = os.environ.get("DOCKER_HOST", "unix:///var/run/docker.sock")
    try:
        client = sdk.from_env(timeout=15)
        client.ping()
    except Exception as exc:  # the SDK raises DockerException, requests' or urllib3's errors
        raise NoEngine(f"no Docker engine answers at {where}: {exc}") from exc
    return client


def compose_command(run: Runner = subprocess.run) -> list[str]:
    """`docker compose` (v2 plugin) when it works, else `docker-compose`."""
    if shutil.which("docker"):
        probe = run(["docker", "compose", "version"], capture_output=True, text=True)
        if probe.returncode == 0:
            return ["docker", "compose"]
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    raise NoEngine("neither `docker compose` nor `docker-compose` is installed")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def prometheus_query(port: int, expr: str) -> list[dict]:
    url = f"http://127.0.0.1:{port}/api/v1/query?" + urllib.parse.urlencode({"query": expr})
    with urllib.request.urlopen(url, timeout=5) as reply:
        body = json.load(reply)
    if body.get("status") != "success":
        raise SmokeFailed(f"Prometheus refused {expr!r}: {body}")
    return body["data"]["result"]


def service_containers(client, service: str) -> list:
    return client.containers.list(all=True, filters={"label": [f"com.docker.compose.project={PROJECT}",
                                                               f"com.docker.compose.service={service}"]})


def evaluator_rows(client) -> list[dict[str, str]]:
    """The rows of the evaluator's eval.csv, read inside its container."""
    containers = service_containers(client, "evaluator")
    if not containers:
        return []
    try:
        result = containers[0].exec_run(["cat", "/data/out/eval.csv"])
    except Exception:  # the SDK's APIError while the container (re)starts: not there yet
        return []
    if result.exit_code != 0:
        return []
    return list(csv.DictReader(io.StringIO(result.output.decode())))


def wait_for_reward(client, prometheus_port: int, timeout: float, *, query=prometheus_query,
                    sleep=time.sleep, clock=time.monotonic) -> dict:
    """Until eval.csv has a reward after training began and Prometheus holds the same training step."""
    deadline = clock() + timeout
    last_problem = "nothing yet"
    while clock() < deadline:
        for service in ("replay", "learner", "evaluator"):
            for container in service_containers(client, service):
                container.reload()
                if container.status in ("exited", "dead") or \
                        container.attrs.get("RestartCount", 0) > 3:
                    logs = container.logs(tail=40).decode(errors="replace")
                    raise SmokeFailed(f"{service} is {container.status} "
                                      f"(restarts: {container.attrs.get('RestartCount', 0)}):\n{logs}")
        rows = evaluator_rows(client)
        trained = [r for r in rows if int(float(r["training_step"])) > 0]
        if not trained:
            last_problem = f"eval.csv has {len(rows)} rows, none after training began"
        else:
            try:
                steps = query(prometheus_port, "muzero_evaluator_training_step")
                rewards = query(prometheus_port, "muzero_evaluator_episode_reward")
                actors = query(prometheus_port, 'count(up{job="actor"} == 1)')
            except (OSError, SmokeFailed) as exc:
                last_problem = f"Prometheus: {exc}"
            else:
                scraped = {int(float(r["training_step"])) for r in trained}
                if steps and rewards and int(float(steps[0]["value"][1])) in scraped:
                    return {"csv_training_step": int(float(trained[-1]["training_step"])),
                            "csv_reward": float(trained[-1]["reward"]),
                            "prometheus_training_step": int(float(steps[0]["value"][1])),
                            "prometheus_reward": float(rewards[0]["value"][1]),
                            "actors_scraped": int(float(actors[0]["value"][1])) if actors else 0}
                last_problem = "Prometheus has not scraped the newest evaluation yet"
        sleep(5)
    raise SmokeFailed(f"no scraped reward after {timeout:.0f} s: {last_problem}")


def smoke(client, run: Runner, timeout: float, keep: bool, *, query=prometheus_query, sleep=time.sleep,
          clock=time.monotonic) -> dict:
    compose = compose_command(run) + ["-p", PROJECT, "-f", str(COMPOSE_FILE)]
    prometheus_port, grafana_port = free_port(), free_port()
    env = {**os.environ, "MUZERO_IMAGE": IMAGE, "MUZERO_SET": SMOKE_SET,
           "GRAFANA_ADMIN_PASSWORD": secrets.token_urlsafe(18),
           "PROMETHEUS_PORT": str(prometheus_port), "GRAFANA_PORT": str(grafana_port)}
    print(f"building {IMAGE} from {DOCKERFILE} (the first build downloads torch: minutes)", flush=True)
    try:
        client.images.build(path=str(REPO), dockerfile=DOCKERFILE, tag=IMAGE, rm=True, pull=True)
    except Exception as exc:  # the SDK's BuildError or APIError, with the build's message
        raise SmokeFailed(f"building {IMAGE} failed: {exc}") from exc
    try:
        print(f"starting the stack with {ACTORS} actors (project {PROJECT})", flush=True)
        run([*compose, "up", "-d", "--no-build", "--scale", f"actor={ACTORS}"], env=env, check=True)
        result = wait_for_reward(client, prometheus_port, timeout, query=query, sleep=sleep, clock=clock)
        if result["actors_scraped"] != ACTORS:
            raise SmokeFailed(f"Prometheus scrapes {result['actors_scraped']} actors, not {ACTORS}")
        return result
    finally:
        if keep:
            print(f"--keep: the stack runs on; Prometheus http://127.0.0.1:{prometheus_port}, Grafana "
                  f"http://127.0.0.1:{grafana_port} (admin / {env['GRAFANA_ADMIN_PASSWORD']}); "
                  f"stop it with: {' '.join(compose)} down -v", flush=True)
        else:
            print("tearing the stack down", flush=True)
            run([*compose, "down", "-v", "--remove-orphans"], env=env, check=False)


# Swarm --------------------------------------------------------------------------------------------

def split_port(spec: str) -> list[str]:
    """"ADDRESS:PUBLISHED:TARGET" split on the colons outside ${...} (which may hold ":-")."""
    parts, current, depth, i = [], "", 0, 0
    while i < len(spec):
        if spec.startswith("${", i):
            depth += 1
            current += "${"
            i += 2
            continue
        char = spec[i]
        if char == "}" and depth:
            depth -= 1
        if char == ":" and not depth:
            parts.append(current)
            current = ""
        else:
            current += char
        i += 1
    return [*parts, current]


def stack_file(compose_path: Path = COMPOSE_FILE) -> dict:
    """docker-compose.yml as `docker stack deploy` reads it: no depends_on (Swarm has no start
    order, and refuses its conditions; each service waits and retries by itself), no build (push
    the image and set MUZERO_IMAGE), config files by absolute path, ports without a host address
    (Swarm publishes through its routing mesh on every node). ${VARIABLES} stay for
    `docker stack deploy` to fill in."""
    import yaml

    # safe_load resolves the x- anchors; the JSON round trip unshares what they shared
    document = json.loads(json.dumps(yaml.safe_load(compose_path.read_text())))
    for key in [k for k in document if k.startswith("x-")]:
        del document[key]
    for service in document["services"].values():
        service.pop("depends_on", None)
        service.pop("build", None)
        service.pop("restart", None)
        if "ports" in service:
            service["ports"] = [":".join(split_port(str(p))[-2:]) for p in service["ports"]]
    for config in document.get("configs", {}).values():
        if "file" in config:
            config["file"] = str((compose_path.parent / config["file"]).resolve())
    return document


def write_stack_file(path: Path) -> None:
    import yaml

    header = ("# Generated by `python deploy/smoke.py --write-stack-file` from docker-compose.yml:\n"
              "#   docker stack deploy -c " + path.name + " muzero\n")
    path.write_text(header + yaml.safe_dump(stack_file(), sort_keys=False))


def main(argv: Sequence[str] | None = None, *, client=None, run: Runner = subprocess.run, **waiting) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timeout", type=float, default=900.0,
                        help="seconds to wait for a scraped reward once the stack is up (default 900)")
    parser.add_argument("--keep", action="store_true", help="leave the stack running afterwards")
    parser.add_argument("--write-stack-file", type=Path, metavar="PATH",
                        help="write the Swarm stack file and exit (needs no engine)")
    args = parser.parse_args(argv)
    if args.write_stack_file:
        write_stack_file(args.write_stack_file)
        print(f"wrote {args.write_stack_file}: docker stack deploy -c {args.write_stack_file} muzero")
        return 0
    try:
        if client is None:
            client = connect_engine()
        result = smoke(client, run, args.timeout, args.keep, **waiting)
    except NoEngine as exc:
        print(f"smoke: cannot run: {exc}", file=sys.stderr)
        return 2
    except (SmokeFailed, subprocess.CalledProcessError) as exc:
        print(f"smoke: FAILED: {exc}", file=sys.stderr)
        return 1
    print(f"smoke: OK: the evaluator wrote reward {result['csv_reward']:.1f} at training step "
          f"{result['csv_training_step']}; Prometheus scraped training step "
          f"{result['prometheus_training_step']} (reward {result['prometheus_reward']:.1f}) and "
          f"{result['actors_scraped']} actors")
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
