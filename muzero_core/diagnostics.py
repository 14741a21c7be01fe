"""What the paper asked for in its discussion but never measured: how the learned model behaves
when the dynamics are unrolled past the K steps it was trained on.

For stored positions t and k = 0..H (H = 3K by default), with s^0_t = h(o_t) and
s^k_t = g(s^{k-1}_t, a_{t+k-1}) along the actions actually taken:
- consistency: ||s^k_t - h(o_{t+k})|| (L2, and the mean squared error l^c uses); 0 at k = 0 by
  construction. `state_spread_l2`, the distance between h of two unrelated observations, gives
  the scale (states are min-max scaled to [0, 1]);
- reward and value: |r^k_t - u_{t+k-1}| against the real rewards, |v^k_t - z_{t+k}| against the
  stored n-step returns, and the same value error from h(o_{t+k}) directly (no dynamics);
- reconstruction: the mean squared error of h^-1(s^k_t) against o_{t+k}, and of h^-1(h(o_{t+k})).
Each statistic is a mean over the positions whose o_{t+k} exists (the episode has not ended).

Pure computation on a network and a replay buffer: no files, threads or sockets."""

from __future__ import annotations

import numpy as np
import torch

from muzero_core.config import MuZeroConfig
from muzero_core.loss import batch_to_tensors, unroll
from muzero_core.networks import MuZeroNetwork
from muzero_core.replay_buffer import Batch, ReplayBuffer
from muzero_core.support import support_to_scalar

METRICS = ("consistency_l2", "consistency_mse", "state_spread_l2", "reward_mae", "value_mae",
           "value_mae_representation", "reconstruction_mse", "reconstruction_mse_representation")

Row = dict[str, float]


def replay_for_horizon(arrays: dict[str, np.ndarray], config: MuZeroConfig, horizon: int) -> ReplayBuffer:
    """A replay buffer restored from `ReplayBuffer.state_arrays` whose windows are `horizon` long."""
    observation_dim, action_count = arrays["obs"].shape[1], arrays["policy"].shape[1]
    replay = ReplayBuffer(observation_dim, action_count, config.replay_buffer_size, horizon,
                          config.td_steps, config.discount, config.priority_alpha, config.priority_beta)
    replay.load_state_arrays(arrays)
    return replay


def sample_windows(replay: ReplayBuffer, samples: int, seed: int = 0) -> Batch:
    """Windows from up to `samples` stored positions, drawn uniformly without replacement."""
    ids = np.concatenate([replay.game_position_ids(g) for g in replay.games]) if replay.games \
        else np.zeros(0, np.int64)
    if len(ids) == 0:
        raise ValueError("the replay buffer holds no positions")
    if len(ids) > samples:
        ids = np.sort(np.random.default_rng(seed).choice(ids, samples, replace=False))
    return replay.batch_at(ids)


def _masked_mean(values: torch.Tensor, keep: torch.Tensor) -> float:
    return float(values[keep].mean()) if bool(keep.any()) else float("nan")


@torch.no_grad()
def unroll_errors(network: MuZeroNetwork, batch: Batch, trained_unroll: int, seed: int = 0) -> list[Row]:
    """One row per k = 0..H (H = the batch's window length): count, trained (k <= K), METRICS."""
    t = batch_to_tensors(batch)
    obs, mask = t["observations"], t["mask"] > 0
    shape = network.shape
    states, reward_logits = unroll(network, obs, t["actions"])  # s^k_t, [B, H+1, S]
    # h(o_{t+k}), [B, H+1, S], one k at a time as s^0_t = h(o_t) was: k = 0 matches bit for bit
    fresh = torch.stack([network.represent(obs[:, k]) for k in range(obs.shape[1])], dim=1)
    values = support_to_scalar(network.predict(states)[1], shape.value_support_size, shape.support_space)
    fresh_values = support_to_scalar(network.predict(fresh)[1], shape.value_support_size, shape.support_space)
    rewards = support_to_scalar(reward_logits, shape.reward_support_size, shape.support_space)
    reconstructed = network.reconstruction(states)
    fresh_reconstructed = network.reconstruction(fresh)
    generator = torch.Generator().manual_seed(seed)
    rows = []
    for k in range(obs.shape[1]):
        keep = mask[:, k]
        gap = states[:, k] - fresh[:, k]
        present = torch.nonzero(keep).flatten()
        shuffled = present[torch.randperm(len(present), generator=generator)]
        spread = (fresh[present, k] - fresh[shuffled, k]).norm(dim=-1)
        row: Row = {"k": k, "count": int(keep.sum()), "trained": int(k <= trained_unroll)}
        row["consistency_l2"] = _masked_mean(gap.norm(dim=-1), keep)
        row["consistency_mse"] = _masked_mean((gap ** 2).mean(-1), keep)
        row["state_spread_l2"] = float(spread.mean()) if len(present) > 1 else float("nan")
        row["reward_mae"] = (_masked_mean((rewards[:, k - 1] - t["target_rewards"][:, k]).abs(), keep)
                             if k > 0 else float("nan"))
        row["value_mae"] = _masked_mean((values[:, k] - t["target_values"][:, k]).abs(), keep)
        row["value_mae_representation"] = _masked_mean(
            (fresh_values[:, k] - t["target_values"][:, k]).abs(), keep)
        row["reconstruction_mse"] = _masked_mean(((reconstructed[:, k] - obs[:, k]) ** 2).mean(-1), keep)
        row["reconstruction_mse_representation"] = _masked_mean(
            ((fresh_reconstructed[:, k] - obs[:, k]) ** 2).mean(-1), keep)
        rows.append(row)
    return rows


def average_rows(tables: list[list[Row]]) -> list[Row]:
    """Mean over runs of each metric at each k, with `<metric>_std` (ddof=0) and `runs`."""
    if not tables:
        return []
    horizon = min(len(t) for t in tables)
    out = []
    for k in range(horizon):
        rows = [t[k] for t in tables]
        row: Row = {"k": k, "count": int(sum(r["count"] for r in rows)), "trained": rows[0]["trained"],
                    "runs": len(rows)}
        for name in METRICS:
            values = np.array([r[name] for r in rows], np.float64)
            finite = values[np.isfinite(values)]
            row[name] = float(finite.mean()) if len(finite) else float("nan")
            row[f"{name}_std"] = float(finite.std()) if len(finite) else float("nan")
        out.append(row)
    return out
