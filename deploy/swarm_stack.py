"""docker-compose.yml as a Docker Swarm stack file.

    python deploy/swarm_stack.py stack.yml [--without grafana] [--constraint SERVICE=EXPR]...
        [--scale SERVICE=N]...
    docker stack deploy --resolve-image never -c stack.yml muzero

`docker stack deploy` reads the compose file except for what Swarm has not: start order
(`depends_on` with conditions, refused: each service waits for its peers and retries by itself),
`build` (ignored: the image must already be on the nodes, or pushed) and `restart` (Swarm restarts
tasks itself). This writes the same file without those, with the config files' paths made
absolute, and with two choices that let a stack run on a kernel without IPVS (Swarm's virtual
IPs and routing mesh need it): every service is `endpoint_mode: dnsrr` (its name resolves to its
tasks' addresses, which is also what Prometheus's DNS discovery of the actors needs), and the
published ports are `mode: host` (bound on the node that runs the task: the manager, by the
placement constraint). ${VARIABLES} stay for `docker stack deploy` to fill in.

`--constraint SERVICE=EXPR` adds a placement constraint to one service, e.g. the actors on the
workers only (`actor=node.role == worker`) and reanalyze beside the state (`reanalyze=node.role ==
manager`): what tests/test_swarm_nodes.py deploys on three nodes.

`--scale SERVICE=N` sets a service's replicas, as `docker compose up --scale` does: `--scale
replay=2` runs two replay shards (each task claims a shard slot in Redis; a task Swarm replaces
adopts its predecessor's slot, and games, once that lease expires), and so does `docker service
scale muzero_replay=2` on a running stack."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
COMPOSE_FILE = REPO / "docker-compose.yml"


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


def host_port(spec: str) -> dict:
    """A short port spec as Swarm's long syntax, published on the task's node only."""
    published, target = split_port(spec)[-2:]
    return {"target": int(target), "published": published, "protocol": "tcp", "mode": "host"}


def parse_constraint(text: str) -> tuple[str, str]:
    """"SERVICE=EXPR" (the expression may hold "==" itself: split at the first "=")."""
    service, sep, expression = text.partition("=")
    if not sep or not service.strip() or not expression.strip():
        raise argparse.ArgumentTypeError(f"not SERVICE=EXPR: {text!r}")
    return service.strip(), expression.strip()


def parse_scale(text: str) -> tuple[str, int]:
    """"SERVICE=N", N >= 0."""
    service, sep, count = text.partition("=")
    if not sep or not service.strip() or not count.strip().isdigit():
        raise argparse.ArgumentTypeError(f"not SERVICE=N (N a whole number): {text!r}")
    return service.strip(), int(count)


def add_constraints(services: dict, constraints: Sequence[tuple[str, str]]) -> None:
    for name, expression in constraints:
        if name not in services:
            raise KeyError(f"no service {name!r} to constrain")
        placement = services[name]["deploy"].setdefault("placement", {})
        placement["constraints"] = [*placement.get("constraints", []), expression]


def stack_file(compose_path: Path = COMPOSE_FILE, without: Sequence[str] = (),
               constraints: Sequence[tuple[str, str]] = (),
               scale: Sequence[tuple[str, int]] = ()) -> dict:
    # safe_load resolves the x- anchors; the JSON round trip unshares what they shared
    document = json.loads(json.dumps(yaml.safe_load(compose_path.read_text())))
    for key in [k for k in document if k.startswith("x-")]:
        del document[key]
    for name in without:
        if name not in document["services"]:
            raise KeyError(f"no service {name!r} in {compose_path}")
        del document["services"][name]
    used_configs = set()
    for service in document["services"].values():
        service.pop("depends_on", None)
        service.pop("build", None)
        service.pop("restart", None)
        service["deploy"] = {**service.get("deploy", {}), "endpoint_mode": "dnsrr"}
        if "ports" in service:
            service["ports"] = [host_port(str(p)) for p in service["ports"]]
        used_configs |= {c["source"] for c in service.get("configs", [])}
    add_constraints(document["services"], constraints)
    for name, count in scale:
        if name not in document["services"]:
            raise KeyError(f"no service {name!r} to scale")
        document["services"][name]["deploy"]["replicas"] = count
    configs = document.get("configs", {})
    for name in list(configs):
        if name not in used_configs:
            del configs[name]  # a left-out service's files
        elif "file" in configs[name]:
            configs[name]["file"] = str((compose_path.parent / configs[name]["file"]).resolve())
    return document


def write_stack_file(path: Path, without: Sequence[str] = (),
                     constraints: Sequence[tuple[str, str]] = (),
                     scale: Sequence[tuple[str, int]] = ()) -> None:
    header = ("# Generated by `python deploy/swarm_stack.py` from docker-compose.yml:\n"
              f"#   docker stack deploy --resolve-image never -c {path.name} muzero\n")
    path.write_text(header + yaml.safe_dump(stack_file(without=without, constraints=constraints,
                                                       scale=scale), sort_keys=False))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     epilog="See deploy/README.md, 'Docker Swarm'.")
    parser.add_argument("path", type=Path, help="the stack file to write")
    parser.add_argument("--without", action="append", default=[], metavar="SERVICE",
                        help="leave a service out (grafana, where its image cannot be had)")
    parser.add_argument("--constraint", action="append", default=[], type=parse_constraint,
                        metavar="SERVICE=EXPR",
                        help="add a placement constraint to a service, e.g. 'actor=node.role == worker'")
    parser.add_argument("--scale", action="append", default=[], type=parse_scale, metavar="SERVICE=N",
                        help="a service's replicas, e.g. 'replay=2' (two replay shards) or 'actor=8'")
    args = parser.parse_args(argv)
    write_stack_file(args.path, args.without, args.constraint, args.scale)
    print(f"wrote {args.path}: docker stack deploy --resolve-image never -c {args.path} muzero")
    return 0


if __name__ == "__main__":
    sys.exit(main())
