"""The `device` config key: where the learner's network, optimiser and batches live. The search
always runs on the CPU from exported weights, so a GPU learner changes nothing downstream."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from muzero_core import learner as learner_module
from muzero_core.config import ConfigError, load_config
from muzero_core.game import GameRecord
from muzero_core.inference import initial_inference
from muzero_core.learner import Learner
from muzero_core.networks import NetworkShape
from muzero_core.replay_buffer import ReplayBuffer

SHAPE = NetworkShape(4, 2, 8, (16,), 5, 20)


def replay(seed: int = 0) -> ReplayBuffer:
    rng = np.random.default_rng(seed)
    rb = ReplayBuffer(4, 2, 20, 3, 5, 0.99, 1.0, 1.0)
    for _ in range(6):
        t = int(rng.integers(5, 15))
        rb.add_game(GameRecord(rng.standard_normal((t + 1, 4)).astype(np.float32), rng.integers(0, 2, t),
                               np.ones(t, np.float32), rng.dirichlet([1, 1], t).astype(np.float32),
                               rng.uniform(0, 5, t).astype(np.float32), terminated=True))
    return rb


def steps(device: str, count: int = 5) -> Learner:
    config = load_config("cartpole", [f"device={device}", "unroll_steps=3", "reconstruction_weight=1",
                                      "consistency_weight=1"])
    learner = Learner(config, SHAPE, seed=0)
    rb, rng = replay(), np.random.default_rng(1)
    for _ in range(count):
        terms, priorities = learner.train_step(rb.sample_batch(16, rng))
        assert priorities is not None and priorities.dtype == np.float32
    return learner


@pytest.mark.parametrize("value", ["gpu", "cuda:x", "CPU", ""])
def test_bad_device_names_the_key(value: str) -> None:
    with pytest.raises(ConfigError, match="config key 'device'"):
        load_config("cartpole", [f"device={value}"])


def test_cpu_learner_trains_and_exports_host_weights() -> None:
    learner = steps("cpu")
    assert learner.device == torch.device("cpu")
    weights = learner.export()
    states = initial_inference(weights, np.zeros((2, 4), np.float32))[0]
    assert states.shape == (2, 8)


def test_auto_is_the_same_learner_as_cpu_without_cuda() -> None:
    if torch.cuda.is_available():
        pytest.skip("CUDA present: auto picks it, compared in the CUDA test")
    a, b = steps("auto"), steps("cpu")
    for (name, x), y in zip(a.network.state_dict().items(), b.network.state_dict().values()):
        torch.testing.assert_close(x, y, msg=name)


@pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA present: the CUDA test covers it")
def test_cuda_without_a_gpu_says_so() -> None:
    config = load_config("cartpole", ["device=cuda"])
    with pytest.raises(ValueError, match="device.*no CUDA device.*device=cpu"):
        Learner(config, SHAPE, seed=0)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU (torch sees none here)")
def test_cuda_learner_matches_the_cpu_one() -> None:
    gpu, cpu = steps("cuda"), steps("cpu")
    assert next(gpu.network.parameters()).is_cuda
    for (name, x), y in zip(gpu.network.state_dict().items(), cpu.network.state_dict().values()):
        torch.testing.assert_close(x.cpu(), y, rtol=1e-3, atol=1e-4, msg=name)
    # a checkpoint made on the GPU loads on a CPU learner
    resumed = Learner(cpu.config, SHAPE, seed=1)
    resumed.load_state_dict({k: v for k, v in gpu.state_dict().items()})
    assert resumed.step == gpu.step


def test_a_checkpoint_of_the_per_parameter_optimiser_resumes_on_the_fused_one(monkeypatch) -> None:
    """Runs saved before the optimiser was fused load and go on with the same update."""
    config = load_config("cartpole", ["unroll_steps=3", "reconstruction_weight=1", "consistency_weight=1"])
    rb, rng = replay(), np.random.default_rng(1)
    batches = [rb.sample_batch(16, rng) for _ in range(6)]
    monkeypatch.setattr(learner_module, "FUSED_ADAM_DEVICES", ())
    old = Learner(config, SHAPE, seed=0)
    assert not old.optimizer.defaults["fused"]
    for batch in batches[:3]:
        old.train_step(batch)
    saved = copy.deepcopy(old.state_dict())
    monkeypatch.undo()
    resumed = Learner(config, SHAPE, seed=1)
    assert resumed.optimizer.defaults["fused"]
    resumed.load_state_dict(saved)
    # the loaded param groups would say fused=False (the saving optimiser's): the fused path runs
    assert all(group["fused"] for group in resumed.optimizer.param_groups)
    fused_steps = []
    real_fused_adam = torch._fused_adam_
    monkeypatch.setattr(torch, "_fused_adam_", lambda *a, **k: (fused_steps.append(1),
                                                                  real_fused_adam(*a, **k))[1])
    for batch in batches[3:]:
        old.train_step(batch)
        resumed.train_step(batch)
    assert resumed.step == old.step == 6
    assert len(fused_steps) == 3
    for fused, plain in zip(resumed.network.parameters(), old.network.parameters(), strict=True):
        torch.testing.assert_close(fused, plain, rtol=1e-5, atol=1e-6)
    moments = resumed.optimizer.state_dict()["state"][0]["exp_avg_sq"]
    torch.testing.assert_close(moments, old.optimizer.state_dict()["state"][0]["exp_avg_sq"])
