"""The parts of a Swarm grid that run without Docker (the container tier runs them on three
Swarm nodes: test_swarm_nodes.py): the grid's Redis store fences off an attempt it gave up on; a
snapshot taken at a checkpoint resumes to the files of a run that was never stopped; and a job
(swarm_job, as its container runs it) killed mid-run is replaced by one on an empty folder that
resumes from the snapshot in Redis and ends with the same eval.csv and metrics.csv as the run
trained in one go."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import muzero, rows
from service_helpers import wait_for

from muzero_core.config import load_config
from muzero_research.experiments import grid_store, run_snapshot

SETTINGS = {"num_simulations": 8, "batch_size": 16, "num_envs": 4, "min_replay_positions": 64,
            "eval_interval": 20, "eval_episodes": 2, "checkpoint_interval": 20, "unroll_steps": 3,
            "td_steps": 5, "max_episode_steps": 60, "deterministic": True, "seed": 3}
STEPS = 600  # ~10 s of training here: snapshots every 2 s come well before its end
TIMING_COLUMNS = {"wall_s", "steps_per_s"}


def outcome(run: Path) -> tuple[list[dict[str, str]], list[dict[str, str]]]:
    """eval.csv, and metrics.csv without the columns no rerun can repeat (a row's own timing)."""
    metrics = [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows(run / "metrics.csv")]
    return rows(run / "eval.csv"), metrics


@pytest.fixture(scope="module")
def config_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("grid-job") / "seed3.yaml"
    lines = ["env_id: CartPole-v1", f"training_steps: {STEPS}"]
    lines += [f"{k}: {str(v).lower() if isinstance(v, bool) else v}" for k, v in SETTINGS.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture(scope="module")
def reference(config_file: Path) -> Path:
    """The run trained in one go, as the local grid runs it."""
    run = config_file.with_name("reference")
    done = muzero("train", str(config_file), "--out", str(run), "--quiet")
    assert done.returncode == 0, done.stderr
    return run


def test_the_store_fences_off_an_attempt_the_grid_gave_up_on(redis_server) -> None:
    store = grid_store.GridStore.connect(redis_server.url, "fence-test")
    run = "default/CartPole-v1/lr0.0/seed0"
    store.register(run, "env_id: CartPole-v1\n", 100, None)
    first = store.new_attempt(run)
    assert store.claim(run, first, "task-a", "node-1")
    assert store.push(run, "task-a", 20, (20, b"snapshot of 20"))
    second = store.new_attempt(run)  # node-1 lost: the grid starts attempt 2
    assert second == first + 1
    assert not store.push(run, "task-a", 40, (40, b"stale"))  # the cut-off job comes back
    assert not store.claim(run, first, "task-a2", "node-1")  # nor can the old attempt start again
    assert store.snapshot(run) == b"snapshot of 20" and store.record(run).snapshot_step == 20
    assert store.claim(run, second, "task-b", "node-2")
    assert store.push(run, "task-b", 100, (100, b"final"), final=grid_store.FINISHED)
    record = store.record(run)
    assert (record.state, record.attempt, record.owner, record.node, record.step) == (
        grid_store.FINISHED, second, "task-b", "node-2", 100)
    assert not store.push(run, "task-b", 100, (100, b"again"), final=grid_store.FINISHED)  # counted once
    assert not store.claim(run, second, "task-c", "node-3")  # a finished run is not started again
    assert store.new_attempt(run) == 0  # nor given another attempt (its node marked down late)
    assert abs(store.record(run).updated - store.now()) < 60  # Redis's clock, not a machine's
    assert store.snapshot(run) == b"final"
    # a snapshot from the client's folder replaces the stored one only when it is newer
    store.register(run, "env_id: CartPole-v1\n", 100, (60, b"older"))
    assert store.snapshot(run) == b"final"


def test_the_snapshot_cuts_the_files_at_its_checkpoint(reference: Path, config_file: Path,
                                                       tmp_path: Path) -> None:
    config = load_config(str(config_file))
    assert run_snapshot.evaluations_due(config, 45) == {"greedy": {0, 20, 40}}
    found = run_snapshot.consistent_snapshot(reference, config)
    assert found is not None and found[0] == STEPS  # the newest checkpoint, every evaluation written
    step = STEPS - SETTINGS["checkpoint_interval"]
    run_snapshot.unpack(run_snapshot.pack(reference, step), tmp_path / "cut")
    cut = tmp_path / "cut"
    assert sorted(p.name for p in (cut / "checkpoints").iterdir()) == [f"step_{step}.npz", f"step_{step}.pt"]
    evals, metrics = outcome(reference)
    assert rows(cut / "eval.csv") == [r for r in evals if int(r["training_step"]) <= step]
    assert [int(r["step"]) for r in rows(cut / "metrics.csv")] == [
        int(r["step"]) for r in metrics if int(r["step"]) <= step]
    # a folder whose newest evaluation is still being written gives the checkpoint before it
    (tmp_path / "lagging").mkdir()
    run_snapshot.unpack(run_snapshot.pack(reference), tmp_path / "lagging")
    lagging = tmp_path / "lagging" / "eval.csv"
    lagging.write_text("".join(lagging.read_text().splitlines(keepends=True)[:-1]))
    found = run_snapshot.consistent_snapshot(tmp_path / "lagging", config)
    assert found is not None and found[0] == step
    assert run_snapshot.consistent_snapshot(tmp_path / "lagging", config, newer_than=step) is None


def job(redis_url: str, run: str, attempt: int, root: Path) -> subprocess.Popen:
    env = {**os.environ, "MUZERO_TASK_ID": f"task-{attempt}", "MUZERO_NODE": f"node-{attempt}"}
    command = [sys.executable, "-m", "muzero_research.experiments.swarm_job", "--redis", redis_url,
               "--grid", "job-test", "--run", run, "--attempt", str(attempt), "--root", str(root)]
    return subprocess.Popen(command, env=env, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)


@pytest.mark.slow  # three training processes of tens of seconds
def test_a_job_killed_mid_run_is_resumed_from_the_managers_snapshot_to_the_same_files(
        redis_server, reference: Path, config_file: Path, tmp_path: Path) -> None:
    store = grid_store.GridStore.connect(redis_server.url, "job-test")
    run = "hybrid/CartPole-v1/lr1.0/seed3"
    store.register(run, config_file.read_text(), STEPS, None)
    first = job(redis_server.url, run, store.new_attempt(run), tmp_path / "node-1")
    try:
        wait_for(lambda: store.record(run).snapshot_step or first.poll() is not None, 240,
                 "the first snapshot in Redis")
        record = store.record(run)
        assert record.state == grid_store.RUNNING and record.node == "node-1", record
        os.killpg(first.pid, signal.SIGKILL)  # the job and its training, as a node losing power
    finally:
        first.wait(timeout=60)
    snapshot_step = record.snapshot_step
    assert snapshot_step is not None and 0 < snapshot_step < STEPS

    second = job(redis_server.url, run, store.new_attempt(run), tmp_path / "node-2")
    output = second.communicate(timeout=300)[0].decode()
    assert second.returncode == 0, output
    record = store.record(run)
    assert (record.state, record.attempt, record.node, record.step) == (
        grid_store.FINISHED, 2, "node-2", STEPS)
    assert f"resuming from step {snapshot_step}" in output
    assert not store.push(run, "task-1", STEPS, (STEPS, b"stale"))  # the first job's owner is fenced off
    collected = tmp_path / "collected"
    run_snapshot.unpack(store.snapshot(run), collected)
    assert f"resumed at step {snapshot_step}" in (collected / "train.log").read_text()
    assert outcome(collected) == outcome(reference)


def test_a_swarm_grid_without_a_manager_ends_in_one_line(tmp_path: Path) -> None:
    env = {**os.environ, "DOCKER_HOST": f"unix://{tmp_path / 'no-engine.sock'}"}
    done = subprocess.run([sys.executable, "-m", "muzero_cli.main", "experiment", "paper-cartpole", "--out",
                           str(tmp_path / "out"), "--swarm", "--steps", "10", "--quiet"],
                          capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 2, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("muzero: error: --swarm:"), done.stderr
    assert "no-engine.sock" in lines[0] or "no `docker` command" in lines[0]
    assert not (tmp_path / "out" / "runs").exists()  # nothing was started
    zero = subprocess.run([sys.executable, "-m", "muzero_cli.main", "experiment", "paper-cartpole", "--out",
                           str(tmp_path / "out"), "--swarm", "--parallel", "0"],
                          capture_output=True, text=True, timeout=120, env=env)
    assert zero.returncode == 2 and "--parallel must be at least 1" in zero.stderr


def test_a_snapshot_with_a_name_outside_its_folder_is_refused(tmp_path: Path) -> None:
    import io
    import tarfile

    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
        info = tarfile.TarInfo("../outside.txt")
        info.size = 2
        tar.addfile(info, io.BytesIO(b"hi"))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "eval.csv").write_text("kept\n")
    with pytest.raises(ValueError, match="outside.txt"):
        run_snapshot.unpack(buffer.getvalue(), tmp_path / "run")
    assert not (tmp_path / "outside.txt").exists()
    assert (tmp_path / "run" / "eval.csv").read_text() == "kept\n"  # the folder as it was
