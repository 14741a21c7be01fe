"""`muzero status`: the picture `muzero up` shows, printed once, for any running system."""

from __future__ import annotations

import argparse
import dataclasses
import json
from dataclasses import asdict
from pathlib import Path

from muzero_core.config import ConfigError
from services.runtime.system_view import (
    HEALTHY,
    SERVICES_FILE,
    ServiceState,
    collect,
    collect_through_prometheus,
    figures,
    format_table,
    parse_address,
    read_endpoints,
)

DESCRIPTION = """Health and rates of every service of a running system, as a table.

Where the services are:
  --out DIR              the run folder of a `muzero up` (it lists its services in DIR/services.json)
  --address NAME=HOST:GRPC_PORT[,METRICS_URL]
                         one service (repeatable), e.g. replay=10.0.0.5:50051,http://10.0.0.5:9100/metrics;
                         NAME starts with its kind (replay, learner, evaluator, reanalyze, actor-3)
  --prometheus URL       every service a Prometheus scrapes (a compose or Swarm stack: its services
                         publish no ports, its Prometheus does); HEALTH is then the scrape's health

Exits 0 when every service answered SERVING (or, through Prometheus, was scraped), 1 otherwise."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--out", metavar="DIR", help="a `muzero up` run folder")
    where.add_argument("--address", action="append", metavar="NAME=HOST:PORT[,METRICS_URL]",
                       help="a service to ask (repeatable)")
    where.add_argument("--prometheus", metavar="URL", help="a Prometheus that scrapes the services")
    parser.add_argument("--timeout", type=float, default=2.0, help="seconds each service gets to answer")
    parser.add_argument("--tls-ca", help="PEM certificates to trust when the services use TLS")
    parser.add_argument("--json", action="store_true", help="print the figures and services as JSON")


def with_shard_names(states: list[ServiceState]) -> list[ServiceState]:
    """A replay found through Prometheus (`replay@ADDRESS`) named by the shard slot it holds
    (services/shards/shard_registry.py), `replay-shard1@ADDRESS`: the replicas of a scaled replay are
    otherwise only addresses. Slot 0 keeps `replay@` (it is what one replay always was, its
    games under the run's own prefix), named services (`muzero up`'s, --address) their names."""
    named = []
    for state in states:
        slot = state.value("muzero_replay_shard_slot") or 0
        if state.endpoint.kind == "replay" and slot > 0 and state.endpoint.name.startswith("replay@"):
            kind_part, at, where = state.endpoint.name.partition("@")
            name = f"{kind_part}-shard{int(slot)}{at}{where}"
            state = dataclasses.replace(state, endpoint=dataclasses.replace(state.endpoint, name=name))
        named.append(state)
    return named


def run(args: argparse.Namespace) -> int:
    try:
        if args.prometheus:
            states = collect_through_prometheus(args.prometheus, args.timeout)
        else:
            if args.out:
                endpoints = read_endpoints(Path(args.out) / SERVICES_FILE)
            else:
                endpoints = [parse_address(spec) for spec in args.address]
            tls_ca = Path(args.tls_ca).read_bytes() if args.tls_ca else None
            states = collect(endpoints, args.timeout, tls_ca)
        states = with_shard_names(states)
    except (ValueError, FileNotFoundError) as exc:
        raise ConfigError(str(exc)) from exc
    except OSError as exc:
        raise ConfigError(f"--prometheus {args.prometheus}: {exc}") from exc
    if args.json:
        print(json.dumps({"figures": asdict(figures(states)),
                          "services": [{"name": s.endpoint.name, "kind": s.endpoint.kind, "health": s.health,
                                        "problem": s.problem} for s in states]}, indent=1))
    else:
        print(format_table(states))
    healthy = bool(states) and all(s.health in HEALTHY for s in states)
    return 0 if healthy else 1
