"""One picture of a running system, from its services' own /metrics and gRPC health checks:
`muzero up` shows it as its progress bar, `muzero status` prints it as a table.

A service is an `Endpoint` (name, kind, gRPC address, metrics URL). `collect()` asks all of them
at once (in parallel, each with a short timeout) and returns what each said; `figures()` turns
that into the system's few numbers. Nothing here keeps state: every picture is fresh."""

from __future__ import annotations

import json
import math
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc
from prometheus_client.parser import text_string_to_metric_families

KINDS = ("replay", "learner", "evaluator", "reanalyze", "actor")
UNREACHABLE = "UNREACHABLE"
# SCRAPED: seen through Prometheus, whose scrape succeeded (gRPC health is not reachable there)
HEALTHY = ("SERVING", "SCRAPED")
SERVICES_FILE = "services.json"  # what `muzero up` writes into its run folder for `muzero status`


@dataclass(frozen=True)
class Endpoint:
    name: str  # actor-0, replay, ...
    kind: str  # one of KINDS
    grpc_address: str | None  # host:port of its gRPC server (health is asked there)
    metrics_url: str | None  # http://host:port/metrics


@dataclass
class ServiceState:
    endpoint: Endpoint
    health: str  # SERVING, NOT_SERVING, UNREACHABLE, ...
    samples: dict[str, float] = field(default_factory=dict)  # sample key (see sample_key) -> value
    problem: str | None = None  # why health or metrics could not be had

    def value(self, name: str, **labels: str) -> float | None:
        return self.samples.get(sample_key(name, labels))


def sample_key(name: str, labels: dict[str, str]) -> str:
    """`name` or `name{a="x",b="y"}` (labels sorted), the form Prometheus prints."""
    if not labels:
        return name
    inner = ",".join(f'{k}="{v}"' for k, v in sorted(labels.items()))
    return f"{name}{{{inner}}}"


def parse_metrics(text: str) -> dict[str, float]:
    samples = {}
    for family in text_string_to_metric_families(text):
        for sample in family.samples:
            samples[sample_key(sample.name, dict(sample.labels))] = float(sample.value)
    return samples


def kind_of(name: str) -> str:
    """`actor-3` -> actor; a name that is a kind is that kind."""
    for kind in KINDS:
        if name == kind or name.startswith(f"{kind}-") or name.startswith(f"{kind}_"):
            return kind
    raise ValueError(f"service name {name!r}: it should start with one of {', '.join(KINDS)}")


def parse_address(spec: str) -> Endpoint:
    """`NAME=HOST:GRPC_PORT[,METRICS_URL]`, e.g. `replay=10.0.0.5:50051,http://10.0.0.5:9100/metrics`."""
    name, sep, rest = spec.partition("=")
    if not sep or not name or not rest:
        raise ValueError(f"--address {spec!r}: expected NAME=HOST:GRPC_PORT[,METRICS_URL]")
    grpc_address, _, metrics_url = rest.partition(",")
    if metrics_url and not metrics_url.startswith(("http://", "https://")):
        raise ValueError(f"--address {spec!r}: the metrics URL must start with http:// or https://")
    return Endpoint(name, kind_of(name), grpc_address or None, metrics_url or None)


def write_endpoints(path: Path, endpoints: Sequence[Endpoint], extra: dict | None = None) -> None:
    path.write_text(json.dumps({**(extra or {}), "services": [asdict(e) for e in endpoints]}, indent=1))


def read_endpoints(path: Path) -> list[Endpoint]:
    try:
        data = json.loads(path.read_text())
        return [Endpoint(**item) for item in data["services"]]
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: not found (is this the --out folder of a `muzero up` run?)"
                                ) from None
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a services file written by `muzero up` ({exc})") from exc


def check_health(address: str, timeout: float, tls_ca: bytes | None = None) -> tuple[str, str | None]:
    """(SERVING / NOT_SERVING / UNREACHABLE ..., why it did not answer)."""
    if tls_ca is not None:
        channel = grpc.secure_channel(address, grpc.ssl_channel_credentials(root_certificates=tls_ca))
    else:
        channel = grpc.insecure_channel(address)
    try:
        reply = health_pb2_grpc.HealthStub(channel).Check(health_pb2.HealthCheckRequest(), timeout=timeout)
        return health_pb2.HealthCheckResponse.ServingStatus.Name(reply.status), None
    except grpc.RpcError as exc:
        return UNREACHABLE, f"health: {exc.code().name}"
    finally:
        channel.close()


def _scrape(url: str, timeout: float) -> tuple[dict[str, float], str | None]:
    try:
        with urllib.request.urlopen(url, timeout=timeout) as reply:
            return parse_metrics(reply.read().decode()), None
    except (OSError, urllib.error.URLError, ValueError) as exc:
        return {}, f"metrics: {exc}"


def _ask(endpoint: Endpoint, timeout: float, tls_ca: bytes | None) -> ServiceState:
    health, health_problem = ("UNKNOWN", None)
    if endpoint.grpc_address:
        health, health_problem = check_health(endpoint.grpc_address, timeout, tls_ca)
    samples, metrics_problem = ({}, None)
    if endpoint.metrics_url:
        samples, metrics_problem = _scrape(endpoint.metrics_url, timeout)
    problems = [p for p in (health_problem, metrics_problem) if p]
    return ServiceState(endpoint, health, samples, "; ".join(problems) or None)


def collect(endpoints: Sequence[Endpoint], timeout: float = 2.0,
            tls_ca: bytes | None = None) -> list[ServiceState]:
    """Every service's health and metrics, asked in parallel (a dead one costs `timeout`, once)."""
    if not endpoints:
        return []
    with ThreadPoolExecutor(max_workers=min(32, len(endpoints))) as pool:
        return list(pool.map(lambda e: _ask(e, timeout, tls_ca), endpoints))


@dataclass(frozen=True)
class SystemFigures:
    """The numbers of the progress bar; None where no service that exports it answered."""
    training_step: float | None
    reward: float | None  # newest greedy evaluation
    evaluated_step: float | None  # the training step that evaluation scored
    learner_steps_per_s: float | None
    env_steps_per_s: float | None  # summed over the actors that answered
    replay_games: float | None
    replay_positions: float | None
    weights_version: float | None  # the learner's newest
    weights_lag: float | None  # the most versions any actor is behind
    actors_serving: int
    actors: int


def _first(states: Sequence[ServiceState], kind: str, name: str) -> float | None:
    for state in states:
        if state.endpoint.kind == kind and (value := state.value(name)) is not None:
            return value
    return None


def _sum(states: Sequence[ServiceState], kind: str, name: str) -> float | None:
    """Over every service of a kind (the shards of replay) that reports it."""
    values = [v for s in states if s.endpoint.kind == kind and (v := s.value(name)) is not None]
    return sum(values) if values else None


def figures(states: Sequence[ServiceState]) -> SystemFigures:
    actors = [s for s in states if s.endpoint.kind == "actor"]
    rates = [v for s in actors if (v := s.value("muzero_actor_env_steps_per_second")) is not None]
    lags = [v for s in actors if (v := s.value("muzero_actor_weights_version_lag")) is not None]
    evaluations = _first(states, "evaluator", "muzero_evaluator_evaluations_total")
    evaluated = bool(evaluations)  # before the first evaluation the gauges read 0, not a reward
    return SystemFigures(
        training_step=_first(states, "learner", "muzero_learner_training_step"),
        reward=_first(states, "evaluator", "muzero_evaluator_episode_reward") if evaluated else None,
        evaluated_step=_first(states, "evaluator", "muzero_evaluator_training_step") if evaluated else None,
        learner_steps_per_s=_first(states, "learner", "muzero_learner_steps_per_second"),
        env_steps_per_s=sum(rates) if rates else None,
        replay_games=_sum(states, "replay", "muzero_replay_games"),
        replay_positions=_sum(states, "replay", "muzero_replay_positions"),
        weights_version=_first(states, "learner", "muzero_learner_weights_version"),
        weights_lag=max(lags) if lags else None,
        actors_serving=sum(1 for s in actors if s.health in HEALTHY),
        actors=len(actors))


def _number(value: float | None, digits: int = 0) -> str:
    if value is None or math.isnan(value):
        return "-"
    return f"{value:,.{digits}f}"


def progress_postfix(f: SystemFigures) -> dict[str, str]:
    """The progress bar's fields, in the order shown."""
    return {"reward": _number(f.reward, 1), "learner/s": _number(f.learner_steps_per_s, 1),
            "env/s": _number(f.env_steps_per_s), "games": _number(f.replay_games),
            "lag": _number(f.weights_lag), "actors": f"{f.actors_serving}/{f.actors}"}


def service_rate(state: ServiceState) -> str:
    """What this service is doing, in its own unit."""
    v = state.value
    kind = state.endpoint.kind
    if not state.samples:
        return "-"
    if kind == "actor":
        return (f"{_number(v('muzero_actor_env_steps_per_second'))} env steps/s, "
                f"{_number(v('muzero_actor_games_pushed_total'))} games pushed, "
                f"weights v{_number(v('muzero_actor_weights_version'))}")
    if kind == "learner":
        return (f"{_number(v('muzero_learner_steps_per_second'), 1)} steps/s, "
                f"step {_number(v('muzero_learner_training_step'))}, "
                f"weights v{_number(v('muzero_learner_weights_version'))}")
    if kind == "replay":
        return (f"{_number(v('muzero_replay_games'))} games, {_number(v('muzero_replay_positions'))} "
                f"positions, {_number(v('muzero_replay_batches_sampled_total'))} batches served")
    if kind == "evaluator":
        if not v("muzero_evaluator_evaluations_total"):
            return "no evaluation yet"
        return (f"reward {_number(v('muzero_evaluator_episode_reward'), 1)} at step "
                f"{_number(v('muzero_evaluator_training_step'))}")
    return (f"{_number(v('muzero_reanalyze_mcts_simulations_per_second'))} simulations/s, "
            f"{_number(v('muzero_reanalyze_games_total'))} games reanalysed")


def format_table(states: Sequence[ServiceState]) -> str:
    """A table a person reads in a terminal: one row per service, then the system's figures."""
    rows = [("SERVICE", "HEALTH", "ADDRESS", "DOING")]
    order = {kind: i for i, kind in enumerate(KINDS)}
    for s in sorted(states, key=lambda s: (order[s.endpoint.kind], s.endpoint.name)):
        doing = service_rate(s) if s.samples else (s.problem or "-")
        rows.append((s.endpoint.name, s.health, s.endpoint.grpc_address or "-", doing))
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r[:3], widths, strict=True)) + "  " + r[3] for r in rows]
    f = figures(states)
    lines.append("")
    lines.append(f"training step {_number(f.training_step)}, evaluation reward {_number(f.reward, 1)}"
                 f" (step {_number(f.evaluated_step)}), learner {_number(f.learner_steps_per_s, 1)} steps/s,"
                 f" actors {f.actors_serving}/{f.actors} serving at {_number(f.env_steps_per_s)} env steps/s,"
                 f" replay {_number(f.replay_games)} games / {_number(f.replay_positions)} positions,"
                 f" weights v{_number(f.weights_version)} (lag {_number(f.weights_lag)})")
    return "\n".join(lines)


def endpoints_from_prometheus(url: str, timeout: float = 5.0) -> list[tuple[Endpoint, str]]:
    """Every muzero target a Prometheus scrapes, with its scrape health (up/down): how an operator
    sees a compose or Swarm stack whose services publish no ports of their own."""
    with urllib.request.urlopen(urllib.parse.urljoin(url, "/api/v1/targets?state=active"),
                                timeout=timeout) as reply:
        data = json.loads(reply.read().decode())
    found = []
    for target in data["data"]["activeTargets"]:
        job = target["labels"].get("job", "")
        try:
            kind = kind_of(job)
        except ValueError:
            continue  # prometheus itself, grafana, ...
        instance = target["labels"].get("instance", target.get("scrapeUrl", ""))
        found.append((Endpoint(f"{kind}@{instance}", kind, None, target["scrapeUrl"]),
                      target.get("health", "unknown")))
    return found


def collect_through_prometheus(url: str, timeout: float = 5.0) -> list[ServiceState]:
    """Like `collect`, but every figure from Prometheus' own scrape (its query API): the health
    column is Prometheus' scrape health, since gRPC health is not reachable from outside."""
    targets = endpoints_from_prometheus(url, timeout)
    query = urllib.parse.urlencode({"query": '{__name__=~"muzero_.+"}'})
    query_url = urllib.parse.urljoin(url, f"/api/v1/query?{query}")
    with urllib.request.urlopen(query_url, timeout=timeout) as reply:
        series = json.loads(reply.read().decode())["data"]["result"]
    by_instance: dict[tuple[str, str], dict[str, float]] = {}
    for item in series:
        labels = dict(item["metric"])
        name = labels.pop("__name__")
        key = (labels.pop("job", ""), labels.pop("instance", ""))
        by_instance.setdefault(key, {})[sample_key(name, labels)] = float(item["value"][1])
    states = []
    for endpoint, health in targets:
        instance = endpoint.name.split("@", 1)[1]
        samples = next((v for (job, inst), v in by_instance.items()
                        if inst == instance and kind_of(job) == endpoint.kind), {})
        states.append(ServiceState(endpoint, "SCRAPED" if health == "up" else "DOWN", samples))
    return states
