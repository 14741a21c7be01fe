"""One optimiser step at a time on the augmented loss; the learning-rate schedule; pretraining.

Pure training logic: where batches come from and where weights go is the caller's business (the
embedded trainer, or the learner service)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch

from muzero_core.config import ConfigError, MuZeroConfig
from muzero_core.inference import InferenceWeights, export_weights
from muzero_core.loss import LossWeights, batch_to_tensors, compute_loss
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.replay_buffer import Batch
from muzero_core.support import support_to_scalar

FUSED_ADAM_DEVICES = ("cpu", "cuda")


def resolve_device(name: str) -> torch.device:
    """The torch device for the `device` config key; a clear error when CUDA is asked for and
    absent, rather than a failure deep inside the first step."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        device = torch.device(name)
    except RuntimeError as exc:  # "Expected one of cpu, cuda, ... device type at start of ..."
        raise ConfigError(f"config key 'device': {name!r} is not a torch device (auto, cpu, cuda, "
                          "cuda:N)") from exc
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise ConfigError(f"config key 'device': {name} asked for, but torch sees no CUDA device "
                             f"(torch {torch.__version__}, built for CUDA {torch.version.cuda}); use "
                             "device=cpu or device=auto")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise ConfigError(f"config key 'device': {name} asked for, but only "
                             f"{torch.cuda.device_count()} CUDA device(s) exist")
    return device


def acting_state(learner_state: dict[str, Any]) -> dict[str, Any]:
    """The network weights a run acted and was evaluated with, from a `Learner.state_dict()`."""
    return learner_state.get("average", learner_state["model"])


def load_acting_network(learner_state: dict[str, Any], shape: NetworkShape) -> MuZeroNetwork:
    """The network a checkpoint's run played with (its weights average, if it kept one), in eval
    mode: what `muzero diagnose` and the outcome benchmark measure."""
    network = MuZeroNetwork(shape)
    network.load_state_dict(acting_state(learner_state))
    return network.eval()


class Learner:
    def __init__(self, config: MuZeroConfig, shape: NetworkShape, seed: int) -> None:
        torch.manual_seed(seed)
        self.config = config
        self.device = resolve_device(config.device)
        self.network = MuZeroNetwork(shape).to(self.device)
        # what acting sees: the network itself, or a moving average of it (weights_average_decay)
        self.average = (copy.deepcopy(self.network).requires_grad_(False)
                        if config.weights_average_decay > 0 else None)
        # parameters keep their identity across load_state_dict (copied in place): listed once
        self._averaged: tuple[list[torch.Tensor], list[torch.Tensor]] | None = None
        if self.average is not None:
            self._averaged = (list(self.average.parameters()), list(self.network.parameters()))
        # fused: one kernel for all parameters instead of ~10 small ops each (2.1 ms a step
        # against 0.4 on the lunarlander preset's 24 tensors, one CPU thread); the same update
        self.optimizer = torch.optim.Adam(self.network.parameters(), lr=config.lr_init,
                                          weight_decay=config.weight_decay,
                                          fused=self.device.type in FUSED_ADAM_DEVICES)
        self.weights = LossWeights(config.value_loss_weight, config.reconstruction_weight,
                                   config.consistency_weight)
        self.step = 0  # optimiser steps taken, pretraining included
        # the target network (target_network_interval > 0): the weights the value targets
        # bootstrap from, copied from the network every N steps; after a resume it starts again
        # at the loaded weights (not kept in checkpoints: at most N steps of difference)
        self._target: MuZeroNetwork | None = None
        self._target_step = -1

    @property
    def pretraining(self) -> bool:
        return self.step < self.config.pretrain_steps

    @property
    def training_step(self) -> int:
        """Steps of the full loss: the x-axis of the reward curve."""
        return max(0, self.step - self.config.pretrain_steps)

    @property
    def learning_rate(self) -> float:
        """The rate of the next step."""
        return self.config.learning_rate(self.step)

    def target_age(self, batch: Batch) -> float:
        """Mean age of the batch's targets, in training steps of the weights that made them."""
        return float(self.training_step - batch.target_steps.mean())

    def train_step(self, batch: Batch) -> tuple[dict[str, float], np.ndarray | None]:
        """One update; returns the loss terms and the new priorities of the sampled positions."""
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
        if self.config.target_network_interval > 0:
            batch = self.with_bootstrap(batch)
        out = compute_loss(self.network, batch_to_tensors(batch, self.device), self.weights,
                           self.pretraining)
        if not torch.isfinite(out.total):
            raise FloatingPointError(f"loss is {float(out.total)} at step {self.step}")
        self.optimizer.zero_grad(set_to_none=True)
        out.total.backward()
        if self.config.max_grad_norm > 0:
            torch.nn.utils.clip_grad_norm_(self.network.parameters(), self.config.max_grad_norm)
        self.optimizer.step()
        if self.average is not None:
            self._update_average()
        self.step += 1
        return out.terms, out.priorities

    def with_bootstrap(self, batch: Batch) -> Batch:
        """The batch with whole value targets: its n-step rewards plus discount^h times the
        target network's value of o_{t+k+h} (see Batch)."""
        observations, discounts = batch.bootstrap_observations, batch.bootstrap_discounts
        b, k1 = batch.target_values.shape
        if observations.shape[:2] != (b, k1) or discounts.shape != (b, k1):
            raise ValueError(
                f"target_network_interval={self.config.target_network_interval} needs the batch's "
                f"bootstrap observations [{b}, {k1}, O] and discounts [{b}, {k1}]; got "
                f"{list(observations.shape)} and {list(discounts.shape)} (a replay that does not "
                "leave the bootstrap to the learner: start it with the same config)")
        interval = self.config.target_network_interval
        if self._target is None:
            self._target = copy.deepcopy(self.network).requires_grad_(False)
            self._target_step = self.step - self.step % interval
        elif self.step - self._target_step >= interval:
            self._target.load_state_dict(self.network.state_dict())
            self._target_step = self.step - self.step % interval
        # in torch on the learner's device: one batched call (the compiled search path took 11 ms
        # against 4 for 2,816 observations on the CPU: it is written for small search batches)
        with torch.no_grad():
            obs = torch.from_numpy(np.ascontiguousarray(observations.reshape(b * k1, -1))).to(self.device)
            logits = self._target.value(self._target.represent(obs))
            shape = self.network.shape
            values = support_to_scalar(logits, shape.value_support_size, shape.support_space)
        values = values.cpu().numpy().reshape(b, k1)
        return batch._replace(target_values=(batch.target_values + discounts * values)
                              .astype(np.float32))

    @torch.no_grad()
    def _update_average(self) -> None:
        # warmed up so the first steps are not averaged with the random initial weights
        decay = min(self.config.weights_average_decay, (1 + self.step) / (10 + self.step))
        averaged, learned = self._averaged
        torch._foreach_lerp_(averaged, learned, 1.0 - decay)

    @property
    def acting_network(self) -> MuZeroNetwork:
        """The weights the actors, reanalysis and the evaluator get."""
        return self.average if self.average is not None else self.network

    def export(self) -> InferenceWeights:
        return export_weights(self.acting_network)

    def state_dict(self) -> dict[str, Any]:
        state = {"model": self.network.state_dict(), "optimizer": self.optimizer.state_dict(),
                 "step": self.step}
        if self.average is not None:
            state["average"] = self.average.state_dict()
        if self._target is not None:  # so that a resumed run bootstraps from the same weights
            state["target"] = self._target.state_dict()
            state["target_step"] = self._target_step
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Loads a checkpoint made on any device onto this learner's. A checkpoint without an
        average (one made with weights_average_decay 0) starts the average at its weights."""
        self.network.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        # the saved param groups carry the saving optimiser's implementation (a checkpoint of the
        # per-parameter Adam says fused=False): this learner's own choice applies from here on
        for group in self.optimizer.param_groups:
            group["fused"] = self.optimizer.defaults["fused"]
            if group["fused"]:
                group["foreach"] = None
        self.step = int(state["step"])
        if self.average is not None:
            self.average.load_state_dict(acting_state(state))
        if "target" in state and self.config.target_network_interval > 0:
            self._target = copy.deepcopy(self.network).requires_grad_(False)
            self._target.load_state_dict(state["target"])
            self._target_step = int(state["target_step"])
