"""What the model predicts where episodes end: at the terminal observation o_T, whose value
target is 0 (the episode is over), and one decision before it, at o_{T-1}, whose value target is
the last reward r_{T-1} (plus the discounted bootstrap when the episode was cut by the time
limit instead). A value head that only learned the middle of games reads the end of a crash as
if the game went on; these numbers show it.

Each stored game gives one row, its ending named from how it stopped: "timed out" (cut by the
time limit), and for terminated games LunarLander's "landed" / "crashed" (the last decision's
reward carries the environment's +100 or -100), CartPole's "fell", elsewhere "terminated".

Pure computation on a network and replay arrays (`ReplayBuffer.state_arrays`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from muzero_core.config import MuZeroConfig
from muzero_core.loss import unroll
from muzero_core.networks import MuZeroNetwork
from muzero_core.support import support_mean, support_to_scalar

# LunarLander's last reward of a landing or a crash includes +100 or -100; shaping adds at most
# a few tens around it (with the action repeat, a decision sums 4 frames)
LUNARLANDER_OUTCOME_REWARD = 50.0
FIELDS = ("value_at_end", "value_target_at_end", "value_before", "value_target_before",
          "reward_before", "reward_target_before", "value_after", "value_before_mean",
          "reward_before_mean", "starts_before", "weight_before")


@dataclass(frozen=True)
class EndingRow:
    """The means over the stored games of one ending."""

    ending: str
    games: int
    value_at_end: float  # v(h(o_T))
    value_target_at_end: float  # 0, or the bootstrap of a game cut by the time limit
    value_before: float  # v(h(o_{T-1}))
    value_target_before: float  # r_{T-1} + discount * that target
    reward_before: float  # the reward head's r(g(h(o_{T-1}), a_{T-1}))
    reward_target_before: float  # r_{T-1}
    # v(g(h(o_{T-1}), a_{T-1})): the value the search reads after the last action, the model's
    # own state for o_T; its target is value_target_at_end (0 where the episode ended)
    value_after: float
    # the same two heads at o_{T-1} read as the mean of their distribution in the original space
    # (support_mean), whatever the run's support_space: with "transformed" how much of the miss
    # is the read-out pulling a spread belief towards 0; with "value" the same as the above
    value_before_mean: float
    reward_before_mean: float
    # how often a window starts at o_{T-1} (the only windows that train v(h(o_{T-1})) and the
    # reward of its step from h itself), against drawing positions uniformly: N P(T-1), with P
    # the replay's priority^alpha over their sum, N the stored positions; and what the
    # importance weights leave of it, (N P)^(1 - beta) (the batch-max scaling is the same for
    # every row of a batch, so it is left out)
    starts_before: float
    weight_before: float

    def as_dict(self) -> dict[str, float | int | str]:
        return {"ending": self.ending, "games": self.games,
                **{name: getattr(self, name) for name in FIELDS}}


def ending_of(config: MuZeroConfig, terminated: bool, last_reward: float) -> str:
    if not terminated:
        return "timed out"
    if config.env_id.startswith("LunarLander"):
        if last_reward >= LUNARLANDER_OUTCOME_REWARD:
            return "landed"
        if last_reward <= -LUNARLANDER_OUTCOME_REWARD:
            return "crashed"
        return "terminated"
    if config.env_id.startswith("CartPole"):
        return "fell"
    return "terminated"


@torch.no_grad()
def ending_predictions(network: MuZeroNetwork, arrays: dict[str, np.ndarray],
                       config: MuZeroConfig) -> list[EndingRow]:
    """One row per ending found among the stored games, in order of first appearance."""
    head = int(arrays["ids"][0])
    meta, bootstrap = arrays["meta"], arrays["bootstrap"]
    if len(meta) == 0:
        return []
    first, length, terminated = meta[:, 1], meta[:, 2], meta[:, 3].astype(bool)
    last_row = first + length - head  # o_T
    before = last_row - 1  # o_{T-1}, where a_{T-1} was taken and r_{T-1} received
    keep = length >= 1
    last_row, before, terminated, boot = last_row[keep], before[keep], terminated[keep], bootstrap[keep]
    last_reward = arrays["reward"][before].astype(np.float64)
    target_end = np.where(terminated, 0.0, boot)
    target_before = last_reward + config.discount * target_end
    priority = arrays["priority"].astype(np.float64)
    uniform_rate = int(arrays["ids"][3]) * priority[before] / priority.sum()
    weighted_rate = uniform_rate ** (1.0 - config.priority_beta)

    shape = network.shape
    space = shape.support_space
    obs_before = torch.as_tensor(arrays["obs"][before], dtype=torch.float32)
    obs_end = torch.as_tensor(arrays["obs"][last_row], dtype=torch.float32)
    actions = torch.as_tensor(arrays["action"][before], dtype=torch.int64)
    states, reward_logits = unroll(network, obs_before[:, None], actions[:, None])
    value_logits = network.predict(states[:, 0])[1]
    value_before = support_to_scalar(value_logits, shape.value_support_size, space).numpy()
    value_before_mean = support_mean(value_logits, shape.value_support_size).numpy()
    value_after = support_to_scalar(network.predict(states[:, 1])[1], shape.value_support_size,
                                    space).numpy()
    reward_before = support_to_scalar(reward_logits[:, 0], shape.reward_support_size, space).numpy()
    reward_before_mean = support_mean(reward_logits[:, 0], shape.reward_support_size).numpy()
    value_end = support_to_scalar(network.predict(network.represent(obs_end))[1],
                                  shape.value_support_size, space).numpy()

    endings = [ending_of(config, bool(t), float(r)) for t, r in zip(terminated, last_reward)]
    rows = []
    for name in dict.fromkeys(endings):
        pick = np.array([e == name for e in endings])
        rows.append(EndingRow(
            name, int(pick.sum()),
            float(value_end[pick].mean()), float(target_end[pick].mean()),
            float(value_before[pick].mean()), float(target_before[pick].mean()),
            float(reward_before[pick].mean()), float(last_reward[pick].mean()),
            float(value_after[pick].mean()),
            float(value_before_mean[pick].mean()), float(reward_before_mean[pick].mean()),
            float(uniform_rate[pick].mean()), float(weighted_rate[pick].mean())))
    return rows
