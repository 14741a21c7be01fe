"""The training loss: MuZero's l^r + l^v + l^p plus the paper's w_g l^g + w_c l^c.

Unrolled K steps from s^0_t = h(o_t) with s^k_t = g(s^{k-1}_t, a_{t+k-1}):
- l^r, l^v, l^p: cross-entropy against the two-hot reward and value targets and the search policy;
- l^g (reconstruction): MSE between h^-1(s^k_t) and o_{t+k}, k = 0..K (s^k, not s^{k-1});
- l^c (consistency): MSE between s^k_t and stop_gradient(h(o_{t+k})), k = 1..K.
Past the end of the episode l^g and l^c are masked (there is no o_{t+k}); l^r and l^v are trained
towards 0 after a termination (an absorbing state) and masked after a truncation; l^p is masked
wherever no search ran. As in MuZero, the gradient through each state that g produced is halved
before g reads it again (s^0 = h(o_t) is not scaled), and the gradient of every term at k >= 1 is
divided by K. L2 is the optimiser's weight decay.

During pretraining only w_g l^g + w_c l^c is used."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F

from muzero_core.networks import MuZeroNetwork, scale_state
from muzero_core.replay_buffer import Batch
from muzero_core.support import scalar_to_support, support_to_scalar

TERMS = ("reward", "value", "policy", "reconstruction", "consistency")


class LossWeights(NamedTuple):
    value: float
    reconstruction: float
    consistency: float


class LossOutput(NamedTuple):
    total: torch.Tensor  # the importance-weighted objective that is minimised
    terms: dict[str, float]  # batch means of sum_k of each term (absent when its weight is 0), and
    # "total", their weighted sum; without importance weights
    priorities: np.ndarray | None  # |v^0 - z_t| per sample; None while pretraining


def scale_gradient(x: torch.Tensor, scale: float | torch.Tensor) -> torch.Tensor:
    """Identity forward; the gradient is multiplied by `scale`."""
    return x * scale + x.detach() * (1 - scale)


HOST_ONLY = ("position_ids", "target_steps",  # bookkeeping the loss does not read
             "bootstrap_observations", "bootstrap_discounts")  # the learner's (Learner.with_bootstrap)


def batch_to_tensors(batch: Batch, device: torch.device | str = "cpu") -> dict[str, torch.Tensor]:
    return {name: torch.from_numpy(np.ascontiguousarray(value)).to(device, non_blocking=True)
            for name, value in batch._asdict().items() if name not in HOST_ONLY}


def unroll(network: MuZeroNetwork, observations: torch.Tensor,
           actions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """States s^0..s^K [B, K+1, S] and the reward logits of g's steps 1..K [B, K, 2n+1]."""
    state = network.represent(observations[:, 0])
    states, unscaled = [state], []
    for k in range(actions.shape[1]):
        raw = network.dynamics_unscaled(state if k == 0 else scale_gradient(state, 0.5), actions[:, k])
        state = scale_state(raw)
        states.append(state)
        unscaled.append(raw)
    # the reward head once over all K steps: one batched call instead of K small ones
    return torch.stack(states, dim=1), network.reward(torch.stack(unscaled, dim=1))


def compute_loss(network: MuZeroNetwork, batch: dict[str, torch.Tensor], weights: LossWeights,
                 pretraining: bool = False) -> LossOutput:
    obs, mask, policy_mask = batch["observations"], batch["mask"], batch["policy_mask"]
    target_mask = batch["target_mask"]
    steps = obs.shape[1]  # K + 1
    states, reward_logits = unroll(network, obs, batch["actions"])
    shape = network.shape
    per_step: dict[str, torch.Tensor] = {}  # each [B, K+1], already masked

    if not pretraining:
        policy_logits, value_logits = network.predict(states)
        value_target = scalar_to_support(batch["target_values"], shape.value_support_size,
                                         shape.support_space)
        per_step["value"] = -(value_target * F.log_softmax(value_logits, -1)).sum(-1) * target_mask
        per_step["policy"] = -(batch["target_policies"] * F.log_softmax(policy_logits, -1)).sum(-1) \
            * policy_mask
        reward_target = scalar_to_support(batch["target_rewards"][:, 1:], shape.reward_support_size,
                                          shape.support_space)
        reward = -(reward_target * F.log_softmax(reward_logits, -1)).sum(-1) * target_mask[:, 1:]
        per_step["reward"] = F.pad(reward, (1, 0))
    if weights.reconstruction > 0:
        reconstructed = network.reconstruction(states)
        per_step["reconstruction"] = ((reconstructed - obs) ** 2).mean(-1) * mask
    if weights.consistency > 0:
        with torch.no_grad():
            targets = network.represent(obs[:, 1:])
        consistency = ((states[:, 1:] - targets) ** 2).mean(-1) * mask[:, 1:]
        per_step["consistency"] = F.pad(consistency, (1, 0))

    step_scale = torch.full((steps,), 1.0 / max(steps - 1, 1), device=obs.device)
    step_scale[0] = 1.0
    factors = {"reward": 1.0, "value": weights.value, "policy": 1.0,
               "reconstruction": weights.reconstruction, "consistency": weights.consistency}
    per_sample = torch.zeros(obs.shape[0], device=obs.device)
    reported: dict[str, torch.Tensor] = {}
    for name, values in per_step.items():
        # reported without importance weights, which swing with each batch's rarest sample
        reported[name] = values.sum(1).mean().detach()
        per_sample = per_sample + factors[name] * scale_gradient(values, step_scale).sum(1)
    # one host copy for all terms: each float() of a device tensor would synchronise on its own
    terms = dict(zip(reported, torch.stack(list(reported.values())).cpu().tolist()))
    terms["total"] = sum(factors[name] * terms[name] for name in per_step)
    total = (batch["weights"] * per_sample).mean()

    priorities = None
    if not pretraining:
        with torch.no_grad():
            v0 = support_to_scalar(value_logits[:, 0], shape.value_support_size, shape.support_space)
            priorities = (v0 - batch["target_values"][:, 0]).abs().cpu().numpy()
    return LossOutput(total, terms, priorities)
