"""Past a terminal state nothing follows: trained on real CartPole games, the model predicts
about 0 reward and value after the failing step (MuZero's absorbing states), where a model
that never sees targets there predicts what it saw before them (~1 reward per step)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from reference_maths import dynamics_step

from muzero_core.config import load_config
from muzero_core.game import GameRecord
from muzero_core.learner import Learner
from muzero_core.networks import NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.support import support_to_scalar


def random_games(count: int, seed: int) -> list[GameRecord]:
    """CartPole-v1 played by uniform random actions: ~20 steps each, every one terminated."""
    env = gym.make("CartPole-v1")
    rng = np.random.default_rng(seed)
    games = []
    for i in range(count):
        observation, _ = env.reset(seed=seed + i)
        observations, actions, rewards = [observation], [], []
        while True:
            action = int(rng.integers(2))
            observation, reward, terminated, truncated, _ = env.step(action)
            observations.append(observation)
            actions.append(action)
            rewards.append(reward)
            if terminated or truncated:
                break
        t = len(actions)
        games.append(GameRecord(np.array(observations, np.float32), np.array(actions),
                                np.array(rewards, np.float32), np.full((t, 2), 0.5, np.float32),
                                np.zeros(t, np.float32), terminated=terminated))
    env.close()
    return games


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_the_model_learns_that_nothing_follows_a_termination() -> None:
    torch.set_num_threads(1)
    config = load_config("cartpole", ["unroll_steps=5", "td_steps=10", "batch_size=64"])
    learner = Learner(config, NetworkShape(4, 2, 8, (16,), 5, 20), seed=0)
    replay = ReplayBuffer.from_config(config, 4, 2)
    games = random_games(20, seed=0)
    assert all(g.terminated for g in games)
    for game in games:
        replay.add_game(game)
    rng = np.random.default_rng(0)
    for _ in range(1500):
        learner.train_step(replay.sample_batch(config.batch_size, rng))

    net = learner.network
    last_obs = torch.from_numpy(np.stack([g.observations[-2] for g in games]))  # o_{T-1}
    last_action = torch.from_numpy(np.array([g.actions[-1] for g in games]))  # the failing a_{T-1}
    with torch.no_grad():
        s0 = net.represent(last_obs)
        terminal, failing_reward = dynamics_step(net, s0, last_action)  # the state after failing
        _, reward_after = dynamics_step(net, terminal, torch.zeros_like(last_action))
        value_before = support_to_scalar(net.predict(s0)[1], 20)
        value_terminal = support_to_scalar(net.predict(terminal)[1], 20)
    failing = support_to_scalar(failing_reward, 5)
    after = support_to_scalar(reward_after, 5)
    # the failing step still earns its reward of 1; the model knows o_{T-1} is worth about 1
    assert float(failing.mean()) > 0.7 and float(value_before.mean()) > 0.8
    # then nothing: on masked targets these were 1.0 and 0.65 (0.48 of value_before)
    assert float(after.abs().mean()) < 0.35, float(after.abs().mean())
    assert float(value_terminal.abs().mean()) < 0.35 * float(value_before.mean()), (
        float(value_terminal.abs().mean()), float(value_before.mean()))
