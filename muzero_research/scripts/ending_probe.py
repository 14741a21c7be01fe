"""Can the reward of a game's last decision be told from what the model is given? A probe for
issue 33 item 6 (the reward head predicts a fraction of the +-100 of LunarLander's landings and
crashes, `muzero diagnose`'s Endings).

From the newest checkpoint's replay of a run: every stored decision (o_t, a_t) -> r_t. A fresh
network of the run's own shape is trained on the reward alone, r(g(h(o_t), a_t)) with the run's
categorical support and loss, positions drawn uniformly, on 80 % of the games; its predictions at
the last decisions of the other 20 % (held out), by ending, are set beside the run's own network
on the same games. If the probe predicts the endings' rewards and the run's model does not, the
information is in (o_{T-1}, a_{T-1}) and the joint training loses it; if neither does, it is not
there to learn (the state, or a decision's frames, hide it).

    .venv/bin/python -m muzero_research.scripts.ending_probe RUN_DIR [--steps 3000] [--seed 0]

Prints one JSON object: per ending, the held-out games, the mean target reward of their last
decisions, the probe's and the run's mean prediction, both mean absolute errors, and how many
earlier decisions of the same game had the last decision's observation (median, and the games
with any), and of the 20 stored decisions nearest to each last one (standardised observations),
the share that ended a game the same way and their mean reward (what a model-free estimate of
the last reward gives); and the first numbers over all other held-out decisions.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from muzero_core.config import ConfigError, MuZeroConfig
from muzero_core.endings import ending_of
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.support import scalar_to_support, support_to_scalar

HELD_OUT = 0.2  # of the stored games
SAME = 1e-4  # observations closer than this in every coordinate count as the same
NEIGHBOURS = 20  # stored decisions nearest to a last one, in standardised observation space


def same_as_last(obs: np.ndarray, first: int, last: int) -> int:
    """Decisions of a game before its last whose observation is o_{T-1}'s: a run of them means
    the last reward comes after observations that earlier, unrewarded decisions shared (e.g. a
    LunarLander lander at rest until Box2D puts its body to sleep, a timer not observed)."""
    if last <= first:
        return 0
    return int((np.abs(obs[first:last] - obs[last]).max(axis=1) < SAME).sum())


def decisions(arrays: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows of every stored decision, the game index of each, the row of each game's last one)."""
    head = int(arrays["ids"][0])
    meta = arrays["meta"]
    first, length = meta[:, 1] - head, meta[:, 2]
    rows = np.concatenate([np.arange(f, f + n) for f, n in zip(first, length)])
    game_of = np.repeat(np.arange(len(meta)), length)
    return rows, game_of, first + length - 1


@torch.no_grad()
def neighbour_rewards(obs: np.ndarray, rows: np.ndarray, queries: np.ndarray,
                      k: int = NEIGHBOURS) -> np.ndarray:
    """[queries, k]: the rows of the k stored decisions nearest to each query row (itself left
    out), Euclidean on observations standardised over `rows`: a model-free view of what else
    happened where the last decision was taken."""
    x = torch.as_tensor(obs[rows], dtype=torch.float32)
    mean, std = x.mean(0), x.std(0) + 1e-6
    z = (x - mean) / std
    out = np.empty((len(queries), k), np.int64)
    for start in range(0, len(queries), 256):  # a few hundred x N distances at a time
        part = queries[start:start + 256]
        d = torch.cdist((torch.as_tensor(obs[part], dtype=torch.float32) - mean) / std, z)
        d[torch.arange(len(part)), torch.as_tensor(np.searchsorted(rows, part))] = float("inf")
        out[start:start + len(part)] = rows[d.topk(k, largest=False).indices.numpy()]
    return out


@torch.no_grad()
def predicted_rewards(network: MuZeroNetwork, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
    state = network.represent(torch.as_tensor(obs, dtype=torch.float32))
    logits = network.reward(network.dynamics_unscaled(state, torch.as_tensor(actions)))
    return support_to_scalar(logits, network.shape.reward_support_size, network.shape.support_space).numpy()


def train_probe(shape: NetworkShape, config: MuZeroConfig, obs: np.ndarray, actions: np.ndarray,
                rewards: np.ndarray, steps: int, seed: int) -> MuZeroNetwork:
    """A fresh network of the run's shape, trained on the reward loss alone (uniform draws)."""
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    network = MuZeroNetwork(shape)
    optimizer = torch.optim.Adam(network.parameters(), lr=config.lr_init,
                                 weight_decay=config.weight_decay)
    obs_t = torch.as_tensor(obs, dtype=torch.float32)
    actions_t = torch.as_tensor(actions, dtype=torch.int64)
    target = scalar_to_support(torch.as_tensor(rewards, dtype=torch.float32), shape.reward_support_size,
                               shape.support_space)
    for _ in range(steps):
        pick = torch.as_tensor(rng.integers(0, len(obs), config.batch_size))
        state = network.represent(obs_t[pick])
        logits = network.reward(network.dynamics_unscaled(state, actions_t[pick]))
        loss = -(target[pick] * F.log_softmax(logits, -1)).sum(-1).mean()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
    return network.eval()


def probe(run_dir: Path, steps: int, seed: int) -> dict[str, Any]:
    from muzero_research.diagnose_command import load_trained_run

    config, state, arrays, trained = load_trained_run(run_dir)
    shape = trained.shape
    rows, game_of, last = decisions(arrays)
    games = len(arrays["meta"])
    held = np.random.default_rng(seed).random(games) < HELD_OUT
    train_rows = rows[~held[game_of]]
    obs, action, reward = arrays["obs"], arrays["action"].astype(np.int64), arrays["reward"]
    network = train_probe(shape, config, obs[train_rows], action[train_rows], reward[train_rows],
                          steps, seed)

    terminated = arrays["meta"][:, 3].astype(bool)
    endings = np.array([ending_of(config, bool(t), float(reward[r])) for t, r in zip(terminated, last)])
    test_last = np.flatnonzero(held)
    middle = rows[held[game_of] & ~np.isin(rows, last)]
    out: dict[str, Any] = {"run_dir": str(run_dir), "step": int(state["learner"]["step"]),
                           "games": games, "held_out_games": int(held.sum()),
                           "probe_steps": steps, "seed": seed, "by_ending": []}

    first = arrays["meta"][:, 1] - int(arrays["ids"][0])

    def row(name: str, picked: np.ndarray, games_count: int | None) -> dict[str, Any]:
        target = reward[picked].astype(np.float64)
        by_probe = predicted_rewards(network, obs[picked], action[picked])
        by_run = predicted_rewards(trained, obs[picked], action[picked])
        return {"ending": name, "games": games_count, "decisions": int(len(picked)),
                "target": round(float(target.mean()), 2),
                "probe": round(float(by_probe.mean()), 2), "run": round(float(by_run.mean()), 2),
                "probe_mae": round(float(np.abs(by_probe - target).mean()), 2),
                "run_mae": round(float(np.abs(by_run - target).mean()), 2)}

    for name in dict.fromkeys(endings[test_last]):
        games_of = test_last[endings[test_last] == name]
        same = np.array([same_as_last(obs, int(first[g]), int(last[g])) for g in games_of])
        near = neighbour_rewards(obs, rows, last[games_of])
        ends_alike = np.isin(near, last[endings == name])
        out["by_ending"].append({**row(name, last[games_of], int(len(games_of))),
                                 "same_observation_before": {"median": float(np.median(same)),
                                                             "games_with_any": int((same > 0).sum())},
                                 "neighbours": {"k": NEIGHBOURS,
                                                "share_ending_so": round(float(ends_alike.mean()), 3),
                                                "mean_reward": round(float(reward[near].mean()), 2)}})
    out["other_decisions"] = row("every other decision", middle, None)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_dir", type=Path, help="a `muzero train` run with checkpoints/")
    parser.add_argument("--steps", type=int, default=3000, help="the probe's optimiser steps")
    parser.add_argument("--seed", type=int, default=0, help="held-out games and the probe's init")
    args = parser.parse_args(argv)
    try:
        out = probe(args.run_dir, args.steps, args.seed)
    except ConfigError as exc:  # no run there, or no checkpoint with its replay
        raise SystemExit(str(exc)) from None
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
