"""Checkpoints that survive crashes and full disks: fsync before the rename, the newest readable
checkpoint when the newest is truncated, no temporaries left by a failed write or kept at start,
and a learner that trains and serves weights on a full disk while its health says so. The full
disk is a small tmpfs (needs root; skipped where it cannot be mounted)."""

from __future__ import annotations

import contextlib
import errno
import os
import subprocess
import uuid
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import torch
from grpc_health.v1 import health_pb2, health_pb2_grpc
from service_helpers import SERVING, TINY, health_status, metric, start_service, wait_for
from test_health_truth import serve
from test_poison import ScriptedReplay, tiny_batches

from muzero_core import checkpoint
from muzero_core.checkpoint import CheckpointError, load_latest, remove_temporaries, save_checkpoint
from muzero_core.config import load_config
from muzero_core.learner import Learner
from muzero_core.networks import NetworkShape
from services.runtime.grpc_runtime import Security, connect
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint

NOT_SERVING = health_pb2.HealthCheckResponse.NOT_SERVING


def test_data_is_synced_before_the_rename(tmp_path, monkeypatch) -> None:
    events: list[str] = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(checkpoint.os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd))[1])
    monkeypatch.setattr(checkpoint.os, "replace",
                        lambda a, b: (events.append(f"replace {Path(b).name}"), real_replace(a, b))[1])
    save_checkpoint(tmp_path, 7, {"x": torch.ones(3)}, arrays={"a": np.ones(2)})
    # file data, rename, directory entry: for the arrays, then the .pt
    assert events == ["fsync", "replace step_7.npz", "fsync", "fsync", "replace step_7.pt", "fsync"]


def test_a_truncated_or_corrupt_newest_checkpoint_falls_back_to_the_previous(tmp_path, caplog) -> None:
    for step in (1, 2, 3):
        save_checkpoint(tmp_path, step, {"step": step}, keep=3)
    (tmp_path / "step_3.pt").write_bytes(b"")  # a crash mid-write on a filesystem without fsync
    (tmp_path / "step_2.pt").write_bytes(os.urandom(300))
    with caplog.at_level("WARNING", logger="muzero.checkpoint"):
        state, _ = load_latest(tmp_path)
    assert state["step"] == 1
    assert "step_3.pt does not read" in caplog.text and "step_2.pt does not read" in caplog.text
    (tmp_path / "step_1.pt").write_bytes(b"")
    with pytest.raises(CheckpointError, match="no checkpoint in .* reads: step_3.pt: .*; step_2.pt"):
        load_latest(tmp_path)


@contextlib.contextmanager
def small_disk(directory: Path, size: str = "1m") -> Iterator[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(directory)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill: {mounted.stderr.strip()}")
    try:
        yield directory
    finally:
        subprocess.run(["umount", "-l", str(directory)], check=False)


def fill(directory: Path) -> Path:
    """Write a file until the disk is full."""
    filler = directory / f"filler-{uuid.uuid4().hex[:6]}"
    with open(filler, "wb", buffering=0) as f:  # unbuffered: nothing left to fail at close
        with contextlib.suppress(OSError):
            while True:
                f.write(b"\0" * 4096)
    return filler


def test_a_full_disk_fails_the_write_and_leaves_no_temporary(tmp_path) -> None:
    with small_disk(tmp_path / "disk") as disk:
        save_checkpoint(disk, 1, {"w": torch.zeros(1000)})
        with pytest.raises(OSError) as err:
            save_checkpoint(disk, 2, {"w": torch.zeros(1 << 20)}, arrays={"a": np.zeros(10)})  # 4 MB
        assert err.value.errno == errno.ENOSPC
        assert sorted(p.name for p in disk.iterdir()) == ["step_1.pt", "step_2.npz"]
        assert load_latest(disk)[0]["w"].shape == (1000,)
        (disk / ".step_3.pt.tmp").write_bytes(b"x")
        assert [p.name for p in remove_temporaries(disk)] == [".step_3.pt.tmp"]


def weights_version(port: int) -> int:
    channel = connect(f"127.0.0.1:{port}", Security(), 64 << 20)
    try:
        fingerprint = make_fingerprint(load_config("cartpole", TINY), 4, 2)
        return pb_grpc.ParametersStub(channel).GetWeights(
            pb.GetWeightsRequest(fingerprint=fingerprint), timeout=5).version
    finally:
        channel.close()


def parameters_health(port: int) -> int:
    channel = connect(f"127.0.0.1:{port}", Security(), 1 << 20)
    try:
        return health_pb2_grpc.HealthStub(channel).Check(
            health_pb2.HealthCheckRequest(service="muzero.v1.Parameters"), timeout=5).status
    finally:
        channel.close()


@pytest.mark.slow  # real services on a tmpfs, ~25 s
def test_a_learner_on_a_full_disk_trains_serves_and_says_so(tmp_path) -> None:
    good, _ = tiny_batches()
    replay = serve(ScriptedReplay(good), pb_grpc.add_ReplayServicer_to_server)
    learner = None
    with small_disk(tmp_path / "checkpoints", "2m") as disk:
        try:
            # what a learner killed by a full disk leaves: an intact checkpoint, a truncated
            # newer one and a temporary that fills the disk
            config = load_config("cartpole", TINY)
            trained = Learner(config, NetworkShape.from_config(config, 4, 2), 0)
            trained.step = 40
            save_checkpoint(disk, 40, {"learner": trained.state_dict(), "version": 41})
            (disk / "step_80.pt").write_bytes(b"")
            leftover = fill(disk)
            leftover.rename(disk / ".step_80.pt.tmp")
            learner = start_service("learner", tmp_path, replay_port=replay.port,
                                    overrides=["checkpoint_interval=100"])
            learner.wait_serving()
            log = learner.log()
            assert "removed" in log and ".step_80.pt.tmp" in log
            assert "resumed from checkpoint: step 40" in log
            wait_for(lambda: metric(learner.metrics(), "muzero_learner_checkpoints_total") >= 1, 60,
                     "a checkpoint", problem=lambda: learner.log()[-2000:])
            filler = fill(disk)
            failures = metric(learner.metrics(), "muzero_learner_checkpoint_failures_total")
            wait_for(lambda: metric(learner.metrics(), "muzero_learner_checkpoint_failures_total") > failures,
                     60, "a checkpoint to fail on the full disk", problem=lambda: learner.log()[-2000:])
            assert health_status(learner.grpc_port) == NOT_SERVING
            assert parameters_health(learner.grpc_port) == SERVING  # weights are still served
            samples = learner.metrics()
            assert metric(samples, "muzero_health_problem", reason="checkpoint_failed") == 1
            step = metric(samples, "muzero_learner_training_step")
            version = weights_version(learner.grpc_port)
            wait_for(lambda: metric(learner.metrics(), "muzero_learner_training_step") > step + 100, 60,
                     "training to go on")
            assert weights_version(learner.grpc_port) > version  # and newer weights published
            assert learner.process.poll() is None
            filler.unlink()
            wait_for(lambda: health_status(learner.grpc_port) == SERVING, 60,
                     "SERVING once a checkpoint is written again", problem=lambda: learner.log()[-2000:])
            assert not [p for p in disk.iterdir() if p.name.endswith(".tmp")]
        finally:
            if learner is not None:
                learner.terminate()
            replay.stop(0)
