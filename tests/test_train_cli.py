"""`muzero train` end to end on CartPole (tiny settings): every output file, resume, pretraining,
and clear errors for bad config keys."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
import yaml
from cli_helpers import muzero, rows

from muzero_cli.main import main

TINY = ["--set", "num_simulations=8", "--set", "batch_size=16", "--set", "num_envs=4",
        "--set", "min_replay_positions=64", "--set", "eval_interval=10", "--set", "eval_episodes=2",
        "--set", "checkpoint_interval=10", "--set", "unroll_steps=3", "--set", "td_steps=5",
        "--set", "max_episode_steps=60"]


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_short_run_writes_every_file_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = muzero("train", "cartpole", "--steps", "20", "--seed", "3", "--out", str(out), "--quiet",
                  "--set", "reconstruction_weight=1", "--set", "consistency_weight=0.5", *TINY)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1])["steps"] == 20

    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["seed"] == 3 and config["reconstruction_weight"] == 1.0
    assert config["run_info"]["seed"] == 3 and "torch" in config["run_info"]["versions"]
    assert (out / "eval.csv").read_text().splitlines()[0] == "training_step,reward"
    evals = rows(out / "eval.csv")
    assert [int(r["training_step"]) for r in evals] == [0, 10, 20]
    assert all(float(r["reward"]) > 0 for r in evals)
    metrics = rows(out / "metrics.csv")
    assert [int(r["step"]) for r in metrics] == [10, 20]
    for term in ("total", "reward", "value", "policy", "reconstruction", "consistency"):
        assert float(metrics[-1][term]) >= 0, term
    assert float(metrics[-1]["wall_s"]) > 0
    assert (out / "reward.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in (out / "checkpoints").glob("*.pt")) == ["step_10.pt", "step_20.pt"]

    resumed = muzero("train", "--resume", str(out), "--steps", "30", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed at step 20" in resumed.stderr
    metrics = rows(out / "metrics.csv")
    assert [int(r["step"]) for r in metrics] == [10, 20, 30]
    assert [int(r["training_step"]) for r in rows(out / "eval.csv")] == [0, 10, 20, 30]
    assert (out / "checkpoints" / "step_30.pt").exists()
    assert yaml.safe_load((out / "config.yaml").read_text())["training_steps"] == 30

    # a fresh start into that folder would overwrite the run: refused, naming --resume
    before = (out / "eval.csv").read_text()
    again = muzero("train", "cartpole", "--steps", "20", "--out", str(out), "--quiet", *TINY)
    assert again.returncode != 0 and f"--resume {out}" in again.stderr
    assert (out / "eval.csv").read_text() == before


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_pretraining_steps_are_not_on_the_reward_axis(tmp_path: Path) -> None:
    out = tmp_path / "pre"
    done = muzero("train", "cartpole", "--steps", "10", "--out", str(out), "--quiet",
                  "--set", "pretrain_steps=10", "--set", "reconstruction_weight=1", *TINY)
    assert done.returncode == 0, done.stderr
    metrics = rows(out / "metrics.csv")
    assert [(int(r["step"]), int(r["training_step"])) for r in metrics] == [(10, 0), (20, 10)]
    assert metrics[0]["value"] == "" and float(metrics[0]["reconstruction"]) > 0
    assert float(metrics[1]["value"]) > 0
    assert [int(r["training_step"]) for r in rows(out / "eval.csv")] == [0, 10]


@pytest.mark.parametrize(("override", "message"), [
    ("reconstruction_wieght=1", "unknown config key 'reconstruction_wieght' (did you mean "
                                "'reconstruction_weight'?)"),
    ("batch_size=many", "config key 'batch_size': expected an integer"),
    ("discount=1.5", "config key 'discount': must be in (0, 1]"),
    ("value_support_size=10", "config key 'value_support_size'"),
    ("pretrain_steps=100", "config key 'pretrain_steps': pretraining needs"),
    # mistakes only the environment or the machine can tell: one line too, not a traceback
    ("env_id=MountainCarContinuous-v0", "config key 'env_id': MountainCarContinuous-v0 has Box "
                                        "actions; MuZero here needs discrete ones"),
    ("env_id=NoSuchEnv-v9", "config key 'env_id': gymnasium cannot make 'NoSuchEnv-v9'"),
    pytest.param("device=cuda", "config key 'device': cuda asked for, but torch sees no CUDA",
                 marks=pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA is here")),
    ("device=cuda:x", "config key 'device'"),
])
def test_bad_config_fails_naming_the_key(tmp_path: Path, capsys, override: str, message: str) -> None:
    # in this process (main() is what the console script runs; an escaping exception fails the
    # test): a second each instead of a torch import each. The process path: the test below
    status = main(["train", "cartpole", "--out", str(tmp_path / "x"), "--set", override])
    assert status == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_config_file_with_unknown_key(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("env_id: CartPole-v1\nconsistency_weigth: 1\n")
    done = muzero("train", str(path), "--out", str(tmp_path / "y"))
    assert done.returncode == 2 and "consistency_weigth" in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "y").exists()


def test_help_explains_the_variants() -> None:
    done = muzero("train", "--help")
    assert done.returncode == 0 and "--resume" in done.stdout
    top = muzero("--help")
    assert "reconstruction_weight" in top.stdout and "pretrain_steps" in top.stdout


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_bench_prints_the_throughputs() -> None:
    done = muzero("bench", "--quick", timeout=600)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert set(result["mcts_simulations_per_s"]) == {"1", "8", "32", "128", "512"}
    assert all(v > 0 for v in result["mcts_simulations_per_s"].values())
    for key in ("selfplay_env_steps_per_s", "learner_steps_per_s", "batch_build_ms"):
        assert result[key] > 0, key
    assert result["threads"]["torch"] == 1


def test_a_checkpoint_that_cannot_be_written_does_not_stop_training(tmp_path: Path, caplog) -> None:
    from muzero_cli.embedded_trainer import EmbeddedTrainer
    from muzero_core.config import load_config

    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints" / ".step_40.pt.tmp").write_bytes(b"half a checkpoint")
    trainer = EmbeddedTrainer(load_config("cartpole", ["num_envs=2"]), tmp_path, show_progress=False)
    assert not (tmp_path / "checkpoints" / ".step_40.pt.tmp").exists()  # a killed run's leftover
    (tmp_path / "checkpoints").rmdir()
    (tmp_path / "checkpoints").write_text("a file where the folder should be")  # mkdir: OSError
    trainer._t0 = 0.0  # as run() sets it
    trainer._checkpoint()
    assert "could not write the checkpoint of step 0" in caplog.text


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_and_sigterm_checkpoint_and_exit_without_a_traceback(tmp_path: Path, sig: int) -> None:
    out = tmp_path / "stopped"
    # started with SIGINT ignored, as `nohup muzero train ... &` from a script starts it: the
    # command must still stop on it (Python alone would never raise KeyboardInterrupt then)
    # (a shell's `trap "" INT` then exec, not a preexec_fn: a fork that runs Python in the child
    # of this gRPC-using test process can abort there, grpc/grpc#43055)
    process = subprocess.Popen(["sh", "-c", 'trap "" INT; exec "$@"', "sh", sys.executable, "-m",
                                "muzero_cli.main", "train", "cartpole", "--steps", "100000", "--out",
                                str(out), "--quiet", *TINY],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not rows(out / "metrics.csv") and time.monotonic() < deadline:
            assert process.poll() is None, process.communicate()[1]
            time.sleep(0.2)
        assert rows(out / "metrics.csv"), "no training step logged within 120 s"
        process.send_signal(sig)
        _, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr, stderr
    assert "interrupted at step" in stderr and stderr.rstrip().endswith("muzero: interrupted")
    stopped_at = int(re.search(r"interrupted at step (\d+)", stderr).group(1))
    assert (out / "checkpoints" / f"step_{stopped_at}.pt").exists()
    resumed = muzero("train", "--resume", str(out), "--steps", str(stopped_at + 10), "--quiet")
    assert resumed.returncode == 0 and f"resumed at step {stopped_at}" in resumed.stderr, resumed.stderr


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_a_resumed_rate_limited_run_keeps_playing(tmp_path: Path) -> None:
    """The rate limiter's counts come back with the checkpoint: a resumed run with a ratio of
    training steps to env steps goes on playing as the run before the stop did, instead of
    treating every stored position as unsampled and training on old data for the rest of the
    run (the actor blocked)."""
    out = tmp_path / "limited"
    limited = [*TINY, "--set", "train_steps_per_env_step=0.1", "--set", "rate_limit_slack=2"]
    first = muzero("train", "cartpole", "--steps", "40", "--seed", "1", "--out", str(out),
                   "--quiet", *limited)
    assert first.returncode == 0, first.stderr
    before = {int(r["step"]): int(r["env_steps"]) for r in rows(out / "metrics.csv")}
    resumed = muzero("train", "--resume", str(out), "--steps", "80", "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    after = {int(r["step"]): int(r["env_steps"]) for r in rows(out / "metrics.csv")}
    # 0.1 training steps per env step: about 10 env steps a training step on both sides of the
    # resume (past the warm-up's catch-up of 0.1 x the positions stored before training starts)
    assert before[40] - before[20] >= 0.8 * 10 * 20, before
    assert after[80] - after[40] >= 0.8 * 10 * 40, after
    assert "rate limiter: " in resumed.stderr
