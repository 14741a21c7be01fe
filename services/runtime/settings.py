"""`muzero serve NAME` flags. Every flag has a MUZERO_* environment variable (for containers):
--grpc-port is MUZERO_GRPC_PORT, --set is MUZERO_SET (space-separated key=value items)."""

from __future__ import annotations

import argparse
import os
import shlex
from dataclasses import dataclass
from pathlib import Path

from muzero_core.config import ConfigError, MuZeroConfig, load_config
from services.runtime.grpc_runtime import Security
from services.shards.shard_assignment import replay_addresses

SERVICES = ("replay", "learner", "actor", "reanalyze", "evaluator")
DEFAULT_PORTS = {"replay": 50051, "learner": 50052, "evaluator": 50053, "actor": 50054, "reanalyze": 50055}
DEFAULT_METRICS_PORTS = {"replay": 9101, "learner": 9102, "evaluator": 9103, "actor": 9104,
                         "reanalyze": 9105}


def _env(name: str, default: str | None = None) -> str | None:
    return os.environ.get(f"MUZERO_{name.upper().replace('-', '_')}", default)


@dataclass(frozen=True)
class ServiceSettings:
    service: str
    config: MuZeroConfig
    bind: str
    grpc_port: int
    metrics_port: int | None
    security: Security
    max_message_bytes: int
    redis_url: str
    redis_prefix: str
    replay_address: str
    learner_address: str
    checkpoint_dir: Path
    out_dir: Path
    actor_id: str
    num_envs: int
    publish_interval: int


def add_serve_arguments(parser: argparse.ArgumentParser) -> None:
    a = parser.add_argument
    a("service", choices=SERVICES, help="which service this process runs")
    a("--preset", default=_env("preset", "cartpole"),
      help="config preset or YAML file (MUZERO_PRESET; default cartpole)")
    a("--set", action="append", default=None, metavar="KEY=VALUE",
      help="config override, repeatable (MUZERO_SET: space-separated items)")
    a("--bind", default=_env("bind", "127.0.0.1"),
      help="address to listen on (MUZERO_BIND; default loopback only)")
    a("--grpc-port", type=int, default=None, help="gRPC port, 0 for any free one (MUZERO_GRPC_PORT; "
      "defaults: replay 50051, learner 50052, evaluator 50053, actor 50054, reanalyze 50055)")
    a("--metrics-port", type=int, default=None,
      help="Prometheus /metrics port, 0 for any free one (MUZERO_METRICS_PORT; defaults 9101-9105)")
    a("--token-file", default=_env("token_file"),
      help="file holding the shared token every call must carry (MUZERO_TOKEN_FILE; or MUZERO_TOKEN)")
    a("--tls-cert", default=_env("tls_cert"),
      help="PEM certificate: serve and connect over TLS (MUZERO_TLS_CERT)")
    a("--tls-key", default=_env("tls_key"), help="PEM private key of --tls-cert (MUZERO_TLS_KEY)")
    a("--tls-ca", default=_env("tls_ca"),
      help="PEM certificates clients trust (MUZERO_TLS_CA; default: --tls-cert itself)")
    a("--max-message-mb", type=float, default=float(_env("max_message_mb", "64")),
      help="largest gRPC message accepted or sent (MUZERO_MAX_MESSAGE_MB; default 64)")
    a("--redis-url", default=_env("redis_url", "redis://127.0.0.1:6379/0"),
      help="replay's Redis, e.g. redis://:password@host:6379/0 (MUZERO_REDIS_URL)")
    a("--redis-prefix", default=_env("redis_prefix", "muzero"),
      help="key prefix of this run in Redis (MUZERO_REDIS_PREFIX)")
    a("--replay-address", default=_env("replay_address", "127.0.0.1:50051"),
      help="host:port of replay, or of its shards as a comma-separated list, the same list in "
      "the same order for every service: an actor pushes to one by its actor id's hash, the "
      "learner samples across all, reanalysis takes turns (MUZERO_REPLAY_ADDRESS)")
    a("--learner-address", default=_env("learner_address", "127.0.0.1:50052"),
      help="host:port of the learner (MUZERO_LEARNER_ADDRESS)")
    a("--checkpoint-dir", default=_env("checkpoint_dir", "runs/services/checkpoints"),
      help="learner checkpoints (MUZERO_CHECKPOINT_DIR)")
    a("--out", default=_env("out", "runs/services"),
      help="evaluator's eval.csv goes here (MUZERO_OUT)")
    a("--actor-id", default=_env("actor_id"), help="actor name in logs (MUZERO_ACTOR_ID; default host-pid)")
    a("--num-envs", type=int, default=None,
      help="actor environments (MUZERO_NUM_ENVS; default config num_envs)")
    a("--publish-interval", type=int, default=int(_env("publish_interval", "1")),
      help="learner publishes weights every this many steps (MUZERO_PUBLISH_INTERVAL)")


def _int_env(name: str) -> int | None:
    value = _env(name)
    return int(value) if value not in (None, "") else None


def settings_from_args(args: argparse.Namespace) -> ServiceSettings:
    overrides = args.set if args.set is not None else shlex.split(_env("set", "") or "")
    config = load_config(args.preset, overrides)
    service = args.service
    grpc_port = args.grpc_port if args.grpc_port is not None else _int_env("grpc_port")
    metrics_port = args.metrics_port if args.metrics_port is not None else _int_env("metrics_port")
    token = _env("token")
    if args.token_file:
        path = Path(args.token_file)
        if not path.is_file():
            raise ConfigError(f"--token-file {path}: no such file")
        token = path.read_text().strip()
        if not token:
            raise ConfigError(f"--token-file {path}: the file is empty")
    if bool(args.tls_cert) != bool(args.tls_key) and service in ("replay", "learner", "evaluator"):
        raise ConfigError("--tls-cert and --tls-key go together")
    for flag in ("tls_cert", "tls_key", "tls_ca"):
        value = getattr(args, flag)
        if value and not Path(value).is_file():
            raise ConfigError(f"--{flag.replace('_', '-')} {value}: no such file")
    security = Security(token=token or None,
                        tls_cert=Path(args.tls_cert) if args.tls_cert else None,
                        tls_key=Path(args.tls_key) if args.tls_key else None,
                        tls_ca=Path(args.tls_ca) if args.tls_ca else None)
    try:
        replay_addresses(args.replay_address)
    except ValueError as exc:
        raise ConfigError(f"--replay-address: {exc}") from None
    num_envs = args.num_envs if args.num_envs is not None else _int_env("num_envs")
    return ServiceSettings(
        service=service, config=config, bind=args.bind,
        grpc_port=DEFAULT_PORTS[service] if grpc_port is None else grpc_port,
        metrics_port=DEFAULT_METRICS_PORTS[service] if metrics_port is None else metrics_port,
        security=security, max_message_bytes=int(args.max_message_mb * 1024 * 1024),
        redis_url=args.redis_url, redis_prefix=args.redis_prefix,
        replay_address=args.replay_address, learner_address=args.learner_address,
        checkpoint_dir=Path(args.checkpoint_dir), out_dir=Path(args.out),
        actor_id=args.actor_id or f"{os.uname().nodename}-{os.getpid()}",
        num_envs=num_envs or config.num_envs, publish_interval=max(1, args.publish_interval))
