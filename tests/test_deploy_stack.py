"""The deploy files against running services, without Docker: every compose service's own command
and environment started as a local process reaches SERVING (checked by its compose health check);
and a real Prometheus server, with the repository's scrape configuration adapted only in its
targets, scrapes a local stack with 2 actors and answers every PromQL expression of the Grafana
dashboard with data."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
import uuid
from pathlib import Path

import pytest
import yaml
from service_helpers import REPO, SERVING, TINY, free_port, health_status, wait_for
from test_deploy_files import (
    BIN,
    COMPOSE_ENV,
    DASHBOARD,
    DEPLOY,
    MUZERO_SERVICES,
    compose_config,
    entrypoint,
    healthcheck_script,
    image_env,
)

from services.launcher import LocalStack

sys.path.insert(0, str(DEPLOY / "grafana"))
import render_reward_panels  # noqa: E402

# long multi-process: every compose service as a local process, a real Prometheus
pytestmark = pytest.mark.slow

sys.path.remove(str(DEPLOY / "grafana"))


def start_waves(services: dict) -> list[list[str]]:
    """The MuZero services in the waves `depends_on` starts them: each wave needs only earlier ones."""
    waves: list[list[str]] = []
    started: set[str] = set()
    while len(started) < len(MUZERO_SERVICES):
        wave = [name for name in MUZERO_SERVICES if name not in started
                and set(services[name].get("depends_on", {})) & set(MUZERO_SERVICES) <= started]
        assert wave, "depends_on has a cycle"
        waves.append(wave)
        started |= set(wave)
    return waves


def grace_s(service: dict) -> float:
    """The service's stop_grace_period in seconds (compose prints Go durations, "1m0s"): how long
    `docker compose stop` waits after SIGTERM before it kills; 10 s where none is set."""
    text = service.get("stop_grace_period") or "10s"
    parts = re.fullmatch(r"(?:(\d+)h)?(?:(\d+)m)?(?:([\d.]+)s)?", text)
    assert parts, f"stop_grace_period {text!r}"
    hours, minutes, seconds = (float(g) if g else 0.0 for g in parts.groups())
    return hours * 3600 + minutes * 60 + seconds


def local_command(argv: list[str]) -> list[str]:
    """A container command with `muzero` (on the image's PATH) as this venv's script."""
    return [str(BIN / "muzero") if argv[0] == "muzero" else argv[0], *argv[1:]]


def test_compose_commands_start_every_service(redis_server, tmp_path) -> None:
    """Each compose service's command (the image's entry point + `command`) with its environment
    (the image's ENV + compose's `environment`), adapted only where a container differs from a
    local process: service names and ports become loopback and free ports, /data a folder here,
    redis the test's own. Started in depends_on order, each wave once the one before serves (as
    `condition: service_healthy` waits); then every compose health check command, and the image's
    HEALTHCHECK script, must pass against the running services."""
    config = compose_config(env={**COMPOSE_ENV, "MUZERO_SET": " ".join(TINY)})
    services = config["services"]
    grpc = {name: free_port() for name in MUZERO_SERVICES}
    prefix = f"deploy-{uuid.uuid4().hex[:8]}"

    def adapt(name: str, value: str) -> str:
        def address(match: re.Match) -> str:
            host, port = match.group(1), int(match.group(2))
            if host in grpc and int(services[host]["environment"]["MUZERO_GRPC_PORT"]) == port:
                return f"127.0.0.1:{grpc[host]}"
            return match.group(0)
        if value.startswith("redis://"):
            return redis_server.url
        if value == "0.0.0.0":
            return "127.0.0.1"  # a container's every interface is loopback here
        if value.startswith(("/data", "/tmp")):
            return str(tmp_path / name / value.lstrip("/"))
        return re.sub(r"^([a-z]+):(\d+)$", address, value)

    processes: dict[str, subprocess.Popen] = {}
    logs: dict[str, Path] = {}
    waves: list[list[str]] = []
    try:
        redis_cli = shutil.which("redis-cli")
        if redis_cli:  # compose's health check of redis, against the test's redis-server
            test = services["redis"]["healthcheck"]["test"][1:]
            assert subprocess.run([test[0], "-p", str(redis_server.port), *test[1:]], capture_output=True,
                                  text=True, timeout=10).stdout.strip() == "PONG"
        waves[:] = start_waves(services)
        assert waves == [["replay"], ["learner"], ["evaluator", "reanalyze", "actor"]]
        for wave in waves:
            for name in wave:
                service = services[name]
                env = {k: v for k, v in os.environ.items() if not k.startswith("MUZERO_")}
                # not NUMBA_CACHE_DIR: the image's points at the cache its build warmed; mapped to a
                # fresh folder here, every service compiled the search from nothing at once (tens of
                # seconds on 2 loaded cores, past even the grace period). The package's own cache,
                # warmed by the tests before, stands in for the image's.
                env.update({k: adapt(name, v) for k, v in image_env().items()
                            if k not in ("PATH", "NUMBA_CACHE_DIR")})
                env.update({k: adapt(name, v) for k, v in service["environment"].items()})
                env["MUZERO_GRPC_PORT"] = str(grpc[name])
                env["MUZERO_METRICS_PORT"] = str(free_port())
                env["MUZERO_REDIS_PREFIX"] = prefix
                for key in ("MUZERO_CHECKPOINT_DIR", "MUZERO_OUT"):
                    Path(env[key]).mkdir(parents=True, exist_ok=True)
                command = local_command(entrypoint() + service["command"])
                logs[name] = tmp_path / f"{name}.log"
                (tmp_path / name).mkdir(exist_ok=True)
                with open(logs[name], "wb") as log:
                    processes[name] = subprocess.Popen(command, env=env, cwd=tmp_path / name, stdout=log,
                                                       stderr=subprocess.STDOUT, start_new_session=True)
            for name in wave:
                def serving(name=name) -> bool:
                    if processes[name].poll() is not None:
                        raise AssertionError(f"{name} exited with {processes[name].returncode}:\n"
                                             f"{logs[name].read_text()[-3000:]}")
                    return health_status(grpc[name]) == SERVING
                wait_for(serving, 120, f"{name} to serve", interval=0.3)
            # compose's own health check commands pass (what service_healthy waits for), and so
            # does the image's HEALTHCHECK script
            checks = {}
            for name in wave:
                service = services[name]
                health = local_command(service["healthcheck"]["test"][1:])
                health[-1] = health[-1].replace(f":{service['environment']['MUZERO_GRPC_PORT']}",
                                                f":{grpc[name]}")
                checks[name] = subprocess.Popen(health, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                text=True)
            if "actor" in wave:
                script = healthcheck_script(tmp_path / "muzero-healthcheck")
                checks["image HEALTHCHECK"] = subprocess.Popen(
                    ["sh", str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                    env={"PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}",
                         "MUZERO_GRPC_PORT": str(grpc["actor"])})
            for name, check in checks.items():
                out, err = check.communicate(timeout=90)
                assert check.returncode == 0 and "SERVING" in out, (name, out, err)
    finally:
        codes = {}
        # as compose stops them: dependents first, each given its stop_grace_period after SIGTERM
        # (a cold numba cache can hold a service in its first compile for half a minute on CI)
        for wave in reversed(waves):
            started = [name for name in wave if name in processes]
            for name in started:
                if processes[name].poll() is None:
                    processes[name].send_signal(signal.SIGTERM)
            for name in started:
                try:
                    codes[name] = processes[name].wait(30)
                except subprocess.TimeoutExpired:
                    processes[name].kill()
                    codes[name] = processes[name].wait()
        client = redis_server.client()
        client.delete(*client.keys(f"{prefix}:*") or [b"none"])
    assert set(processes) == set(MUZERO_SERVICES)
    tails = {n: p.read_text()[-2000:] for n, p in logs.items()}
    assert all(code == 0 for code in codes.values()), (codes, tails)


# Prometheus ---------------------------------------------------------------------------------------------

def adapt_scrape_config(config: dict, targets: dict[str, list[str]]) -> dict:
    """The repository's Prometheus configuration with each job's service discovery replaced by
    the addresses of the local processes; everything else is kept as it is."""
    adapted = json.loads(json.dumps(config))
    for job in adapted["scrape_configs"]:
        for key in [k for k in job if k.endswith("_sd_configs") or k == "static_configs"]:
            del job[key]
        job["static_configs"] = [{"targets": targets[job["job_name"]]}]
    return adapted


class Prometheus:
    def __init__(self, directory: Path, config: dict) -> None:
        self.binary = shutil.which("prometheus")
        if self.binary is None:
            pytest.skip("prometheus is not installed (apt-get install prometheus)")
        self.directory = directory
        self.port = free_port()
        self.config = config
        self.process: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self) -> Prometheus:
        self.directory.mkdir(parents=True, exist_ok=True)
        # the rule files beside the config, as in the container's /etc/prometheus
        for rule_file in self.config.get("rule_files", []):
            shutil.copy(DEPLOY / "prometheus" / rule_file, self.directory / rule_file)
        (self.directory / "prometheus.yml").write_text(yaml.safe_dump(self.config, sort_keys=False))
        self.log = open(self.directory / "prometheus.log", "wb")
        self.process = subprocess.Popen(
            [self.binary, f"--config.file={self.directory / 'prometheus.yml'}",
             f"--storage.tsdb.path={self.directory / 'data'}", f"--web.listen-address=127.0.0.1:{self.port}"],
            stdout=self.log, stderr=subprocess.STDOUT)

        def ready() -> bool:
            if self.process.poll() is not None:
                raise AssertionError(f"prometheus exited: {(self.directory / 'prometheus.log').read_text()}")
            try:
                return urllib.request.urlopen(f"{self.url}/-/ready", timeout=2).status == 200
            except (urllib.error.URLError, OSError):
                return False
        wait_for(ready, 60, "Prometheus to be ready", 0.3)
        return self

    def api(self, path: str, **params) -> dict:
        query = f"?{urllib.parse.urlencode(params)}" if params else ""
        body = json.load(urllib.request.urlopen(f"{self.url}/api/v1/{path}{query}", timeout=10))
        assert body["status"] == "success", body
        return body["data"]

    def query(self, expr: str) -> list[dict]:
        return self.api("query", query=expr)["result"]

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            self.process.wait(20)
        self.log.close()


STACK = [*TINY[:-1], "training_steps=100000", "reconstruction_weight=1", "consistency_weight=1"]


def test_prometheus_scrapes_the_stack_and_every_dashboard_query_has_data(redis_server, tmp_path) -> None:
    if shutil.which("prometheus") is None:
        pytest.skip("prometheus is not installed (apt-get install prometheus)")
    prefix = f"prom-{uuid.uuid4().hex[:8]}"
    stack = LocalStack("cartpole", actors=2, out=tmp_path / "stack", redis_url=redis_server.url,
                       redis_prefix=prefix, overrides=STACK)
    repository_config = yaml.safe_load((DEPLOY / "prometheus" / "prometheus.yml").read_text())
    jobs = {job["job_name"] for job in repository_config["scrape_configs"]}
    assert jobs == {*MUZERO_SERVICES, "prometheus"}
    prometheus = None
    stack.start()
    try:
        targets = {kind: [f"127.0.0.1:{x.metrics_port}" for x in stack.launched if x.kind == kind]
                   for kind in MUZERO_SERVICES}
        assert len(targets["actor"]) == 2
        prometheus = Prometheus(tmp_path / "prometheus", {})
        targets["prometheus"] = [f"127.0.0.1:{prometheus.port}"]
        prometheus.config = adapt_scrape_config(repository_config, targets)
        prometheus.start()

        def targets_down() -> str:
            """Which targets Prometheus does not see up, why, and whether their processes live."""
            down = [f"{t['labels'].get('job')} {t['scrapeUrl']}: {t['health']} {t.get('lastError', '')!r}"
                    for t in prometheus.api("targets")["activeTargets"] if t["health"] != "up"]
            alive = [f"{x.kind}:{x.metrics_port} {'alive' if x.process.poll() is None else 'exited'}"
                     for x in stack.launched]
            return f"targets not up: {down}; processes: {alive}"

        wait_for(lambda: len(prometheus.query("up == 1")) == 7, 180, "every target up (5 services, 2 actors, "
                 "Prometheus)", 1.0, problem=targets_down)
        # real evaluations, after training began, scraped
        wait_for(lambda: prometheus.query("muzero_evaluator_evaluations_total >= 2")
                 and prometheus.query("max_over_time(muzero_evaluator_training_step[5m]) > 0"), 180,
                 "two evaluations scraped", 1.0)

        # `muzero status --prometheus`: the operator's view of a stack whose services publish no ports
        status = subprocess.run([sys.executable, "-m", "muzero_cli.main", "status", "--prometheus",
                                 prometheus.url], capture_output=True, text=True, timeout=60, cwd=REPO)
        assert status.returncode == 0, status.stdout + status.stderr
        for x in stack.launched:
            row = rf"^{x.kind}@127\.0\.0\.1:{x.metrics_port}\s+SCRAPED\s+-\s+\S"
            assert re.search(row, status.stdout, re.M), status.stdout
        assert re.search(r"actors 2/2 serving at [\d,]+ env steps/s", status.stdout), status.stdout

        dashboard = json.loads(DASHBOARD.read_text())
        exprs = sorted({t["expr"] for p in dashboard["panels"] for t in p.get("targets", [])})
        assert len(exprs) >= 20

        def all_have_data() -> bool:
            return not [e for e in exprs if not prometheus.query(e)]
        try:
            wait_for(all_have_data, 60, "data for every dashboard expression", 2.0)
        except AssertionError:
            empty = [e for e in exprs if not prometheus.query(e)]
            raise AssertionError(f"dashboard expressions without data: {empty}") from None

        lag = prometheus.query("muzero_actor_weights_version_lag")
        assert len({r["metric"]["instance"] for r in lag}) == 2, "one version-lag series per actor"
        terms = {r["metric"]["term"] for r in prometheus.query("muzero_learner_loss")}
        assert terms == {"total", "reward", "value", "policy", "reconstruction", "consistency"}

        # the alert rules load and evaluate without error
        groups = prometheus.api("rules")["groups"]
        rules = [rule for group in groups for rule in group["rules"]]
        assert len(rules) == 8 and all(rule["health"] == "ok" for rule in rules), rules
        firing = prometheus.api("alerts")["alerts"]
        assert not [a for a in firing if a["state"] == "firing"], firing

        # the reward panels, rendered from this run's data
        end = time.time()
        png = tmp_path / "reward-panels.png"
        counts = render_reward_panels.render(prometheus.url, png, end - 600, end, step=2.0)
        assert counts["joined"] >= 2 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png.stat().st_size > 10_000
    finally:
        if prometheus is not None and prometheus.process is not None:
            prometheus.stop()
        stack.stop()
        client = redis_server.client()
        client.delete(*client.keys(f"{prefix}:*") or [b"none"])
