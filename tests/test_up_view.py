"""What a person sees of a running `muzero up`: the live view's figures against the services' own
/metrics, `muzero status` on it, the run folder kept current, and Ctrl-C with nothing lost.

One `muzero up` (2 actors, real Redis, real gRPC) serves every test here; the last one stops it."""

from __future__ import annotations

import json
import logging
import re
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from service_helpers import REPO, wait_for
from test_up import children_alive, stop_up, up_command

from muzero_cli.up_command import LiveView
from muzero_core.config import load_config
from services.replay.replay_store import RedisReplayStore
from services.runtime.ports import free_port
from services.runtime.system_view import (
    SERVICES_FILE,
    UNREACHABLE,
    Endpoint,
    ServiceState,
    collect,
    figures,
    read_endpoints,
)

PNG = b"\x89PNG\r\n\x1a\n"


class RunningUp:
    def __init__(self, process: subprocess.Popen, out: Path, stderr_path: Path, prefix: str) -> None:
        self.process, self.out, self.stderr_path, self.prefix = process, out, stderr_path, prefix

    @property
    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace")

    def endpoints(self):
        return read_endpoints(self.out / SERVICES_FILE)


@pytest.fixture(scope="module")
def running_up(redis_server, tmp_path_factory):
    out = tmp_path_factory.mktemp("up-view")
    command = up_command(redis_server.url, out, 100_000)
    prefix = command[command.index("--redis-prefix") + 1]
    stderr_path = out.parent / f"{out.name}-stderr.txt"
    with open(stderr_path, "w") as stderr:
        process = subprocess.Popen(command, stderr=stderr, stdout=subprocess.DEVNULL, text=True, cwd=REPO)
    running = RunningUp(process, out, stderr_path, prefix)
    try:
        wait_for(lambda: (out / SERVICES_FILE).exists(), 60, "services.json")

        def trained_and_evaluated() -> bool:
            f = figures(collect(running.endpoints(), timeout=1.0))
            return bool(f.training_step and f.training_step >= 40 and f.reward is not None
                        and f.actors_serving == 2 and f.env_steps_per_s)

        wait_for(trained_and_evaluated, 180, "training steps, an evaluation and both actors playing",
                 interval=1.0, problem=lambda: running.stderr[-3000:])
        yield running
    finally:
        stop_up(process, lambda: running.stderr, 60)


def raw_samples(url: str) -> dict[str, float]:
    """The exposition text read line by line, without the parser the view uses."""
    with urllib.request.urlopen(url, timeout=5) as reply:
        text = reply.read().decode()
    samples = {}
    for line in text.splitlines():
        if line and not line.startswith("#"):
            name, value = line.rsplit(" ", 1)
            samples[name] = float(value)
    return samples


# (kind, metric, how it can move between two scrapes a few milliseconds apart)
WATCHED = [("learner", "muzero_learner_training_step", "grows"),
           ("learner", "muzero_learner_weights_version", "grows"),
           ("learner", "muzero_learner_steps_per_second", "either"),  # a gauge set every few steps
           ("replay", "muzero_replay_games", "grows"),  # until the window is full, then constant
           ("evaluator", "muzero_evaluator_episode_reward", "either"),
           ("evaluator", "muzero_evaluator_training_step", "grows"),
           ("actor", "muzero_actor_env_steps_per_second", "either"),  # set every 2 s
           ("actor", "muzero_actor_games_pushed_total", "grows")]
# the counter that moves each time this gauge is set: equal reads of the gauge mean it held still
# only if the counter held too (early CartPole evaluations repeat rewards: 9, 10, 9 reads as still)
SET_WITH = {"muzero_evaluator_episode_reward": "muzero_evaluator_evaluations_total"}
# the view's own health deadline is 2 s; what is tested here is its figures, not that deadline
# on a loaded CI machine
COLLECT_TIMEOUT_S = 10.0


def held_still(before: dict[str, float], after: dict[str, float], gauge: str) -> bool:
    counter = SET_WITH.get(gauge)
    return counter is None or before[counter] == after[counter]


def test_the_views_figures_are_the_services_metrics_at_that_moment(running_up) -> None:
    endpoints = running_up.endpoints()
    assert sorted(e.kind for e in endpoints) == ["actor", "actor", "evaluator", "learner", "reanalyze",
                                                 "replay"]
    # a gauge that changed between the two reads may have taken values neither read saw (two
    # evaluations in a slow collect): each gauge is checked in a round where it held still, and
    # every gauge must hold still in one of 20 rounds (on a loaded machine a collect is slow
    # enough that some gauge moves in almost every round, rarely the same one)
    gauges = {(e.name, metric) for e in endpoints for kind, metric, moves in WATCHED
              if kind == e.kind and moves == "either"}
    checked: set[tuple[str, str]] = set()
    for _ in range(20):
        before = {e.name: raw_samples(e.metrics_url) for e in endpoints}
        states = collect(endpoints, timeout=COLLECT_TIMEOUT_S)
        after = {e.name: raw_samples(e.metrics_url) for e in endpoints}
        for state in states:
            name = state.endpoint.name
            assert state.health == "SERVING", (name, state.problem)
            for kind, metric, moves in WATCHED:
                if kind != state.endpoint.kind:
                    continue
                seen, b, a = state.value(metric), before[name][metric], after[name][metric]
                if moves == "grows":
                    assert b <= seen <= a, (name, metric, b, seen, a)
                elif b == a and held_still(before[name], after[name], metric):
                    assert seen == b, (name, metric, b, seen, a)
                    checked.add((name, metric))
        if checked == gauges:
            break
    assert checked == gauges, f"these gauges changed during every one of 20 reads: {gauges - checked}"
    by_kind = {s.endpoint.kind: s for s in states}
    actors = [s for s in states if s.endpoint.kind == "actor"]
    f = figures(states)
    assert f.training_step == by_kind["learner"].value("muzero_learner_training_step") > 0
    assert f.weights_version == by_kind["learner"].value("muzero_learner_weights_version")
    assert f.learner_steps_per_s == by_kind["learner"].value("muzero_learner_steps_per_second")
    assert f.replay_games == by_kind["replay"].value("muzero_replay_games") > 0
    assert f.replay_positions == by_kind["replay"].value("muzero_replay_positions")
    assert f.reward == by_kind["evaluator"].value("muzero_evaluator_episode_reward")
    assert f.env_steps_per_s == sum(s.value("muzero_actor_env_steps_per_second") for s in actors) > 0
    assert f.weights_lag == max(s.value("muzero_actor_weights_version_lag") for s in actors)
    assert (f.actors, f.actors_serving) == (2, 2)


def test_up_shows_a_progress_bar_and_each_services_health(running_up) -> None:
    def bar_lines() -> list[tuple[str, ...]]:
        return re.findall(r"training step:\s+\d+%.*?\| (\d+)/100000 .*?reward=([-\d.]+), learner/s=([\d.]+), "
                          r"env/s=([\d,]+), games=([\d,]+), lag=(\d+), actors=(\d)/2", running_up.stderr)

    def moving() -> bool:
        return any(int(b[0]) > 0 and float(b[3].replace(",", "")) > 0 for b in bar_lines())

    # the bar is redrawn from the view's own collect every 2 s, not from the fixture's: on a loaded
    # machine its read of an actor can come a refresh or two after the fixture saw both playing
    wait_for(moving, 60, "a bar line with training steps and env steps/s above 0", interval=1.0,
             problem=lambda: running_up.stderr[-2000:])
    stderr = running_up.stderr
    for e in running_up.endpoints():  # its first health answer, one line each
        assert re.search(rf"muzero\.up INFO {re.escape(e.name)}: SERVING", stderr), e.name


def muzero(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "muzero_cli.main", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=REPO)


def test_status_lists_every_service_with_its_health_and_rate(running_up) -> None:
    done = muzero("status", "--out", str(running_up.out), "--timeout", "10")  # a loaded CI machine
    assert done.returncode == 0, done.stdout + done.stderr
    rows = {line.split()[0]: line for line in done.stdout.splitlines()[1:] if line.strip()}
    rates = {"replay": r"[\d,]+ games, [\d,]+ positions", "learner": r"[\d.]+ steps/s, step [\d,]+",
             "evaluator": r"reward [-\d.]+ at step [\d,]+", "reanalyze": r"[\d,]+ simulations/s",
             "actor": r"[\d,]+ env steps/s, [\d,]+ games pushed"}
    for e in running_up.endpoints():
        assert e.name in rows, done.stdout
        row = rf"SERVING\s+{re.escape(e.grpc_address)}\s+{rates[e.kind]}"
        assert re.search(row, rows[e.name]), rows[e.name]
    assert re.search(r"actors 2/2 serving at [\d,]+ env steps/s", done.stdout)

    as_json = json.loads(muzero("status", "--out", str(running_up.out), "--json", "--timeout", "10").stdout)
    assert as_json["figures"]["actors"] == 2 and as_json["figures"]["training_step"] > 0
    assert {s["health"] for s in as_json["services"]} == {"SERVING"}


def test_status_by_address_marks_a_service_that_does_not_answer(running_up) -> None:
    replay = next(e for e in running_up.endpoints() if e.kind == "replay")
    gone = f"127.0.0.1:{free_port()}"
    done = muzero("status", "--address", f"replay={replay.grpc_address},{replay.metrics_url}",
                  "--address", f"actor-9={gone},http://{gone}/metrics", "--timeout", "1")
    assert done.returncode == 1
    lines = done.stdout.splitlines()
    assert re.search(r"^replay\s+SERVING\s+.*games", lines[1]), done.stdout
    row = rf"^actor-9\s+UNREACHABLE\s+{re.escape(gone)}\s+health: UNAVAILABLE"
    assert re.search(row, lines[2]), done.stdout
    bad = muzero("status", "--address", "nothing-here")
    assert bad.returncode == 2 and "expected NAME=HOST:GRPC_PORT" in bad.stderr


def test_the_run_folder_has_the_config_with_run_info_and_a_current_reward_plot(running_up) -> None:
    out = running_up.out
    config = (out / "config.yaml").read_text()
    assert "run_info:" in config and "seed: 0" in config and "torch:" in config
    wait_for(lambda: (out / "reward.png").exists(), 30, "reward.png")
    assert (out / "reward.png").read_bytes()[:8] == PNG
    drawn = (out / "reward.png").stat().st_mtime_ns
    rows = len((out / "eval.csv").read_text().splitlines())
    wait_for(lambda: len((out / "eval.csv").read_text().splitlines()) > rows, 120, "another evaluation")
    wait_for(lambda: (out / "reward.png").stat().st_mtime_ns > drawn, 30, "reward.png redrawn")
    for name in ("eval.csv", "learner_metrics.csv"):  # the paper's line ends, not csv's default
        assert b"\r\n" not in (out / name).read_bytes() and (out / name).read_bytes().count(b"\n") > 1


def test_ctrl_c_pushes_every_finished_game_and_says_what_each_actor_did(running_up, redis_server) -> None:
    """Last in this file: it stops the run the others looked at."""
    process = running_up.process
    process.send_signal(signal.SIGINT)
    process.wait(timeout=90)
    stderr = running_up.stderr
    assert process.returncode == 0, stderr[-3000:]
    assert "stopping all services (actors first" in stderr
    assert children_alive(stderr) == []
    said = re.findall(r"(actor-\d) pushed (\d+) games; (\d+) finished games unacknowledged, (\d+) unfinished "
                      r"dropped", stderr)
    assert sorted(s[0] for s in said) == ["actor-0", "actor-1"], stderr[-3000:]
    assert all(int(s[2]) == 0 for s in said)  # replay was up: every finished game was acknowledged
    pushed = sum(int(s[1]) for s in said)
    store = RedisReplayStore(redis_server.url, running_up.prefix, 10**9, 4, 2)
    # every acknowledged game was written once: acknowledgements = games Redis took in
    assert store.counters()["games_added_total"] == pushed > 0
    assert re.search(rf"actors: {pushed} games pushed in all, 0 finished games unacknowledged", stderr)
    assert "checkpoint" in (running_up.out / "logs" / "learner.log").read_text()


def test_health_lines_skip_start_up_and_a_single_missed_check(caplog, tmp_path) -> None:
    view = LiveView(load_config("cartpole"), [], tmp_path, show=False)
    learner = Endpoint("learner", "learner", "127.0.0.1:1", None)
    caplog.set_level(logging.INFO, logger="muzero.up")
    for health in [UNREACHABLE, "SERVING", UNREACHABLE, "SERVING", UNREACHABLE, UNREACHABLE, "NOT_SERVING"]:
        view._health_changes([ServiceState(learner, health)])
    view.close()
    said = [r.getMessage() for r in caplog.records if r.name == "muzero.up"]
    assert said == ["learner: SERVING", "learner: UNREACHABLE", "learner: NOT_SERVING"]
