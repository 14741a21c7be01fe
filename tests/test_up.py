"""`muzero up`: the whole set of local processes from one command, stopped together (Ctrl-C
and the live view: test_up_view.py)."""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.request
import uuid
from collections.abc import Callable

import pytest
import redis
from service_helpers import REPO, TINY, wait_for

from services.runtime.local_redis import LocalRedis
from services.runtime.ports import free_port

# long multi-process: whole `muzero up` runs, killed and restarted
pytestmark = pytest.mark.slow


def up_command(redis_url: str, out, steps: int, extra: list[str] = ()) -> list[str]:
    command = [sys.executable, "-m", "muzero_cli.main", "up", "cartpole", "--actors", "2", "--out", str(out),
               "--redis-url", redis_url, "--redis-prefix", f"up-{uuid.uuid4().hex[:8]}"]
    for item in [*TINY[:-1], f"training_steps={steps}", *extra]:
        command += ["--set", item]
    return command


def children_alive(log_text: str) -> list[int]:
    alive = []
    for pid in map(int, re.findall(r": pid (\d+),", log_text)):
        try:
            with open(f"/proc/{pid}/status") as f:
                if "State:\tZ" not in f.read():
                    alive.append(pid)
        except FileNotFoundError:
            pass
    return alive


def stop_up(process: subprocess.Popen, log_text: Callable[[], str], timeout: float) -> None:
    """Never SIGKILL `muzero up` alone: its services run in sessions of their own and would
    outlive it. Ctrl-C first (it stops them), then whatever is left, by pid."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    for pid in children_alive(log_text()):
        os.kill(pid, signal.SIGKILL)


def test_up_runs_to_the_last_evaluated_step_and_stops_everything(redis_server, tmp_path) -> None:
    # reanalyze=false: no reanalysis in the distributed system either, so no process for it
    done = subprocess.run(up_command(redis_server.url, tmp_path, 80, ["reanalyze=false"]),
                          capture_output=True, text=True, timeout=300, cwd=REPO)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "the last training step is evaluated: done" in done.stderr
    with open(tmp_path / "eval.csv") as f:
        assert int(list(csv.DictReader(f))[-1]["training_step"]) == 80
    assert sorted(p.name for p in (tmp_path / "logs").iterdir()) == [
        "actor-0.log", "actor-1.log", "evaluator.log", "learner.log", "replay.log"]
    assert children_alive(done.stderr) == []
    # the last picture: the learner's last step and the evaluator's reward for it, as eval.csv has it
    last = list(csv.DictReader(open(tmp_path / "eval.csv")))[-1]
    final = rf"training step 80, evaluation reward {float(last['reward']):.1f} \(step 80\)"
    assert re.search(final, done.stderr), done.stderr[-3000:]
    # the outputs of `muzero train`: `muzero report` takes the folder as one run
    assert (tmp_path / "reward.png").read_bytes()[:4] == b"\x89PNG"
    assert "run_info:" in (tmp_path / "config.yaml").read_text()
    report = subprocess.run([sys.executable, "-m", "muzero_cli.main", "report", str(tmp_path)],
                            capture_output=True, text=True, timeout=120, cwd=REPO)
    assert report.returncode == 0, report.stderr[-2000:]
    table = (tmp_path / "report" / "report.md").read_text()
    assert "| MuZero | **" in table and "(1) |" in table  # one seed of MuZero
    assert (tmp_path / "report" / "figures" / "curves.png").exists()
    # and `muzero diagnose`: the games in Redis were saved beside the newest checkpoint
    assert "saved the" in done.stderr and "for `muzero diagnose`" in done.stderr
    diagnose = subprocess.run([sys.executable, "-m", "muzero_cli.main", "diagnose", str(tmp_path),
                               "--samples", "32"], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert diagnose.returncode == 0, diagnose.stderr[-2000:]
    assert (tmp_path / "diagnostics" / "diagnostics.csv").read_text().count("\n") > 1


def test_up_without_a_redis_starts_its_own_and_finds_its_games_again(tmp_path) -> None:
    """No Redis where `muzero up` looks: it starts a redis-server of the run's own (AOF in the run
    folder), trains to the last step, stops it; run again on the same folder, the games are back."""
    nowhere = f"redis://127.0.0.1:{free_port()}/0"  # nothing listens there
    env = {**os.environ, "MUZERO_DEFAULT_REDIS_URL": nowhere}
    command = [part for part in up_command("unused", tmp_path, 80) if part != "unused"]
    command.remove("--redis-url")
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=REPO, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "started redis-server on 127.0.0.1:" in done.stderr
    assert "stopped the run's redis-server" in done.stderr
    assert children_alive(done.stderr) == []
    assert (tmp_path / "redis" / "redis.log").exists()
    own = LocalRedis(tmp_path / "redis").start()  # the same folder, as a resumed run starts it
    try:
        prefix = command[command.index("--redis-prefix") + 1]
        assert own.client().llen(f"{prefix}:order") > 0
    finally:
        own.stop()


def test_an_explicit_redis_url_that_does_not_answer_fails_fast(tmp_path) -> None:
    nowhere = f"redis://127.0.0.1:{free_port()}/0"
    started = time.monotonic()
    done = subprocess.run(up_command(nowhere, tmp_path, 80), capture_output=True, text=True, timeout=60,
                          cwd=REPO)
    assert done.returncode == 2
    assert time.monotonic() - started < 20
    assert f"no Redis answers at {nowhere.split('@')[-1]}" in done.stderr
    assert "leave out --redis-url" in done.stderr
    assert not (tmp_path / "logs").exists()  # no service was started


def test_up_with_two_replay_shards_trains_on_the_games_of_both(redis_server, tmp_path) -> None:
    """--replay-shards 2: two replay processes under prefix-shard0/1 of one Redis, the two actors
    dealt out one to each, the learner sampling across both, reanalysis taking turns."""
    command = up_command(redis_server.url, tmp_path, 80) + ["--replay-shards", "2"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=REPO)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "the last training step is evaluated: done" in done.stderr
    assert sorted(p.name for p in (tmp_path / "logs").iterdir()) == [
        "actor-0.log", "actor-1.log", "evaluator.log", "learner.log", "reanalyze.log", "replay-0.log",
        "replay-1.log"]
    assert children_alive(done.stderr) == []
    prefix = command[command.index("--redis-prefix") + 1]
    client = redis_server.client()
    stored = [client.llen(f"{prefix}-shard{i}:order") for i in range(2)]
    assert min(stored) > 0, stored  # each actor's games in its own shard
    assert client.llen(f"{prefix}:order") == 0
    drawn = re.search(r"rows drawn from each replay shard: (\d+), (\d+)",
                      (tmp_path / "logs" / "learner.log").read_text())
    assert drawn and min(map(int, drawn.groups())) > 0, drawn  # trained on both
    # the games of both shards saved for `muzero diagnose`
    assert re.search(rf"saved the {sum(stored)} games in Redis", done.stderr), done.stderr[-2000:]


# a killed `up`, a restart on its folder, its own Redis (issue 35) ---------------------------------

# where the code before looked for a machine-wide Redis first: nothing there, so that it never
# writes into this machine's own Redis either
NOWHERE = {**os.environ, "MUZERO_DEFAULT_REDIS_URL": f"redis://127.0.0.1:{free_port()}/0"}


def own_up_command(out, steps: int, extra: list[str] = ()) -> list[str]:
    """`muzero up` with no --redis-url: the run's own redis-server."""
    command = [part for part in up_command("unused", out, steps, list(extra)) if part != "unused"]
    command.remove("--redis-url")
    return command


class UpProcess:
    """`muzero up` in the background, its stderr in a file beside the run folder."""

    def __init__(self, command: list[str], out, name: str, env: dict[str, str] | None = None) -> None:
        self.out = out
        self.stderr_path = out.parent / f"{out.name}-{name}-stderr.txt"
        with open(self.stderr_path, "w") as stderr:
            self.process = subprocess.Popen(command, stderr=stderr, stdout=subprocess.DEVNULL, cwd=REPO,
                                            env=env or NOWHERE)

    def said(self) -> str:
        return self.stderr_path.read_text(errors="replace")

    def learner_step(self) -> float:
        """The training step of the learner this run started (-1 while it is not serving)."""
        pids = re.findall(r"learner: pid (\d+),", self.said())
        if not pids or not (self.out / "services.json").exists():
            return -1.0
        from services.runtime.system_view import SERVICES_FILE, collect, read_endpoints
        learner = next(e for e in read_endpoints(self.out / SERVICES_FILE) if e.kind == "learner")
        state = collect([learner], timeout=1.0)[0]
        if state.health != "SERVING":
            return -1.0
        return state.value("muzero_learner_training_step") or 0.0

    def children(self) -> list[int]:
        """Every pid of a service it said it started (restarts included)."""
        return [int(p) for p in re.findall(r": pid (\d+),", self.said())]

    def stop(self) -> None:
        stop_up(self.process, self.said, 90)


def own_password(out) -> str | None:
    """The password of the run's own redis-server (None: a run with none, as before issue 35)."""
    path = out / "redis" / "password"
    return path.read_text().strip() if path.exists() else None


def own_redis_client(out) -> redis.Redis:
    """A client of the run's own redis-server while it runs (its port from services.json)."""
    # host:port/db (written as the URL after any "@": the whole URL where it has no password)
    address = json.loads((out / "services.json").read_text())["redis"].removeprefix("redis://")
    password = own_password(out)
    return redis.Redis.from_url(f"redis://{f':{password}@' if password else ''}{address}")


def actors_pushed(out) -> dict[str, int]:
    """Each actor's games acknowledged so far, from its /metrics (-1 where it does not answer)."""
    from services.runtime.system_view import SERVICES_FILE, parse_metrics, read_endpoints
    found = {}
    for e in read_endpoints(out / SERVICES_FILE):
        if e.kind == "actor":
            try:
                page = urllib.request.urlopen(e.metrics_url, timeout=5).read().decode()
                found[e.name] = int(parse_metrics(page).get("muzero_actor_games_pushed_total", -1))
            except OSError:
                found[e.name] = -1
    return found


def descendants(root: int) -> list[int]:
    """Every process below `root` (children, theirs: a learner's feeder, redis-server...)."""
    parents: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parents[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    found, frontier = [], [root]
    while frontier:
        below = [pid for pid, parent in parents.items() if parent in frontier]
        found += below
        frontier = below
    return found


def alive(pids: list[int]) -> list[int]:
    return children_alive("".join(f": pid {pid}," for pid in pids))


def test_a_killed_up_takes_its_processes_with_it_and_a_restart_stores_each_game_once(tmp_path) -> None:
    """SIGKILL of `muzero up`: every process below it (its redis-server, a learner's feeder
    too) ends within seconds; `muzero up` again on the folder at once waits for them rather than starting a
    second redis-server on the same append-only file, resumes, and ends on SIGHUP; every game
    an actor had acknowledged is stored once, each game was added once (no id handed out twice)."""
    from muzero_bench.chaos import ACTOR_SUMMARY, check_store

    # a window no run here fills: every game added stays, so added == stored checks each was added once
    command = own_up_command(tmp_path, 100_000, ["replay_buffer_size=1000000"])
    first = UpProcess(command, tmp_path, "first")
    acknowledged: dict[str, int] = {}
    pids: list[int] = []
    try:
        wait_for(lambda: first.learner_step() >= 20, 240, "the first run to train 20 steps", interval=1.0,
                 problem=lambda: first.said()[-3000:])
        redis_pid = int(own_redis_client(tmp_path).info("server")["process_id"])
        pids += [*first.children(), redis_pid, *descendants(first.process.pid)]
        acknowledged = actors_pushed(tmp_path)  # what each actor had acknowledged before the kill
        first.process.send_signal(signal.SIGKILL)
        first.process.wait(10)
        second = UpProcess(command, tmp_path, "second")  # at once, while the first's processes end
        try:
            wait_for(lambda: not alive(pids), 30, "every process of the killed run to end",
                     problem=lambda: f"alive: {alive(pids)}")
            wait_for(lambda: second.learner_step() >= 0 and min(actors_pushed(tmp_path).values()) >= 2, 240,
                     "the second run's actors to push games", interval=1.0,
                     problem=lambda: second.said()[-3000:])
            assert second.process.poll() is None
            second.process.send_signal(signal.SIGHUP)  # a closed terminal: stops in order
            assert second.process.wait(120) == 0, second.said()[-3000:]
        finally:
            second.stop()
        assert alive(second.children()) == [], second.said()[-2000:]
        assert "stopped the run's redis-server" in second.said()
    finally:
        first.stop()
        for pid in alive([*first.children(), *pids]):  # what outlived it, its redis-server too
            os.kill(pid, signal.SIGKILL)
    prefix = command[command.index("--redis-prefix") + 1]
    own = LocalRedis(tmp_path / "redis", password=own_password(tmp_path)).start()
    try:
        store = check_store(own.client(), prefix)
    finally:
        own.stop()
    assert store.orphans == [] and store.duplicated == 0, store.orphans[:10]
    assert store.games_added_total == store.stored > 0  # each game added once, none lost after
    for name, scraped in acknowledged.items():
        said = [int(m[1]) for m in ACTOR_SUMMARY.findall((tmp_path / "logs" / f"{name}.log").read_text())]
        assert said, name  # the second run's actor, stopped in order, said what it pushed
        # the first run's actor: its own summary when it wrote one as it stopped (SIGTERM from
        # the kernel), else what it had said on /metrics right before the kill (a lower bound)
        first_run = said[0] if len(said) == 2 else scraped
        assert first_run >= scraped
        assert store.by_actor.get(name, 0) >= first_run + said[-1], (name, store.by_actor, said, scraped)


def test_a_sighup_stops_up_and_everything_it_started(tmp_path) -> None:
    """A closed terminal (SIGHUP) stops `muzero up` in order, like Ctrl-C: nothing outlives it."""
    up = UpProcess(own_up_command(tmp_path, 100_000), tmp_path, "hup")
    pids: list[int] = []
    try:
        wait_for(lambda: up.learner_step() >= 1, 240, "the run to train", interval=1.0,
                 problem=lambda: up.said()[-3000:])
        pids += [*up.children(), int(own_redis_client(tmp_path).info("server")["process_id"]),
                 *descendants(up.process.pid)]
        up.process.send_signal(signal.SIGHUP)
        assert up.process.wait(120) == 0, up.said()[-3000:]
        assert alive(pids) == []
    finally:
        up.stop()
        for pid in alive(pids):  # what outlived it, its redis-server too
            os.kill(pid, signal.SIGKILL)
    assert "stopped the run's redis-server" in up.said()


def test_up_refuses_a_folder_whose_redis_data_a_redis_server_already_uses(tmp_path) -> None:
    """A redis-server already on OUT/redis (a run's that did not end): `muzero up` on the folder
    waits for it, then refuses with exit 2 and starts nothing; never a second one on the file."""
    there = LocalRedis(tmp_path / "redis").start()
    try:
        done = subprocess.run(own_up_command(tmp_path, 80), capture_output=True, text=True, timeout=300,
                              cwd=REPO, env=NOWHERE)
        assert there.process.poll() is None
    finally:
        there.stop()
    assert done.returncode == 2, done.stderr[-3000:]
    assert f"another redis-server runs on the data in {tmp_path / 'redis'}" in done.stderr
    assert not (tmp_path / "logs").exists()  # no service was started


def test_up_uses_a_redis_of_its_own_with_a_password_even_where_one_answers(redis_server, tmp_path) -> None:
    """A Redis answers where the code before looked first (it may be someone else's): `muzero up`
    without --redis-url starts its own anyway and writes nothing there. Its own has a password
    of the run's (a 0600 file), required of every client, and on no process's command line."""
    env = {**os.environ, "MUZERO_DEFAULT_REDIS_URL": redis_server.url}
    command = own_up_command(tmp_path, 100_000)
    prefix = command[command.index("--redis-prefix") + 1]
    up = UpProcess(command, tmp_path, "own", env=env)
    try:
        wait_for(lambda: up.learner_step() >= 1, 240, "the run to train", interval=1.0,
                 problem=lambda: up.said()[-3000:])
        assert "started redis-server on 127.0.0.1:" in up.said()
        assert list(redis_server.client().scan_iter(match=f"{prefix}*")) == []
        own = own_redis_client(tmp_path)
        assert own.llen(f"{prefix}:order") > 0  # the games are in the run's own
        password = own_password(tmp_path)
        assert password and (tmp_path / "redis" / "password").stat().st_mode & 0o077 == 0
        port = int(own.connection_pool.connection_kwargs["port"])
        with pytest.raises(redis.AuthenticationError):
            redis.Redis(port=port).get(f"{prefix}:order")
        redis_pid = int(own.info("server")["process_id"])
        for pid in [*up.children(), redis_pid, up.process.pid]:
            assert password not in open(f"/proc/{pid}/cmdline").read(), pid
    finally:
        up.stop()
    assert up.process.returncode == 0, up.said()[-3000:]


def test_two_runs_never_share_a_prefix(redis_server, tmp_path) -> None:
    """Another folder's run on the same Redis and prefix is refused (exit 2, the first run's
    folder named) and adds nothing; the prefix stays the first run's."""
    first_out, second_out = tmp_path / "first", tmp_path / "second"
    command = up_command(redis_server.url, first_out, 100_000)
    prefix = command[command.index("--redis-prefix") + 1]
    first_out.mkdir()
    first = UpProcess(command, first_out, "first")
    try:
        client = redis_server.client()
        wait_for(lambda: client.llen(f"{prefix}:order") > 0, 240, "the first run's games",
                 problem=lambda: first.said()[-3000:])
        second = [part if part != str(first_out) else str(second_out) for part in command]
        second[second.index("training_steps=100000")] = "training_steps=40"
        done = subprocess.run(second, capture_output=True, text=True, timeout=300, cwd=REPO, env=NOWHERE)
        assert done.returncode == 2, done.stderr[-3000:]
        assert f"belongs to another run (folder {first_out.resolve()}" in done.stderr
        assert not (second_out / "logs").exists()
        assert first.process.poll() is None  # the first run goes on
    finally:
        first.stop()
    assert first.process.returncode == 0, first.said()[-3000:]
    from services.replay.replay_store import RedisReplayStore
    RedisReplayStore(redis_server.url, prefix, 500, 4, 2).clear()


def test_unclaimed_games_on_a_shared_redis_are_not_adopted(redis_server, tmp_path) -> None:
    from services.runtime.run_claim import RunConflict, claim_key, claim_prefixes, run_id_of

    prefix = f"legacy-{uuid.uuid4().hex[:8]}"
    client = redis_server.client()
    client.rpush(f"{prefix}:order", 1)  # games of a run from before runs claimed their prefix
    try:
        with pytest.raises(RunConflict, match="that no run claimed"):
            claim_prefixes(client, [prefix], run_id_of(tmp_path), tmp_path, "here", own_redis=False)
        assert not client.exists(claim_key(prefix))  # nothing claimed on the way
        claim_prefixes(client, [prefix], run_id_of(tmp_path), tmp_path, "here", own_redis=True)  # its own
        claim_prefixes(client, [prefix], run_id_of(tmp_path), tmp_path, "here", own_redis=False)  # again
        with pytest.raises(RunConflict, match="belongs to another run"):
            claim_prefixes(client, [prefix], run_id_of(tmp_path / "other"), tmp_path / "other", "here",
                           own_redis=False)
    finally:
        client.delete(f"{prefix}:order", claim_key(prefix))
