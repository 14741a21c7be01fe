"""action_repeat: a decision plays its action for that many frames with their rewards summed,
stops at a termination or the time limit within the repeat, and changes nothing at 1."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from muzero_core import self_play
from muzero_core.action_repeat import ActionRepeat
from muzero_core.config import ConfigError, load_config
from muzero_core.inference import export_weights
from muzero_core.networks import MuZeroNetwork, NetworkShape


def test_a_decision_is_the_frames_it_repeats() -> None:
    frames, repeated = gym.make("CartPole-v1"), ActionRepeat(gym.make("CartPole-v1"), 3)
    frames.reset(seed=7)
    obs, _ = repeated.reset(seed=7)
    actions = [0, 1, 1, 0]
    for action in actions:
        total = 0.0
        for _ in range(3):
            expected, reward, _, _, _ = frames.step(action)
            total += reward
        obs, got_reward, terminated, truncated, _ = repeated.step(action)
        assert np.array_equal(obs, expected) and got_reward == total == 3.0
        assert not (terminated or truncated)


def test_a_termination_inside_the_repeat_ends_it_there() -> None:
    frames = gym.make("CartPole-v1")
    frames.reset(seed=1)
    length, done = 0, False
    while not done:  # pushing one way: the pole falls within a few dozen frames
        _, _, terminated, truncated, _ = frames.step(1)
        length, done = length + 1, terminated or truncated
    repeated = ActionRepeat(gym.make("CartPole-v1"), 4)
    repeated.reset(seed=1)
    rewards, done = [], False
    while not done:
        _, reward, terminated, truncated, _ = repeated.step(1)
        rewards.append(reward)
        done = terminated or truncated
    assert terminated and sum(rewards) == length  # every frame counted once, none after the end
    assert len(rewards) == -(-length // 4) and rewards[-1] == length - 4 * (len(rewards) - 1)


def test_the_time_limit_still_counts_frames() -> None:
    config = load_config("cartpole", ["action_repeat=5", "max_episode_steps=12"])
    env = self_play.make_env(config)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(steps % 2)  # alternate: the pole stays up
        steps, done = steps + 1, terminated or truncated
    assert truncated and not terminated and steps == 3  # 5 + 5 + 2 frames


def test_config_refuses_no_frames_and_one_repeat_wraps_nothing() -> None:
    with pytest.raises(ConfigError, match="action_repeat"):
        load_config("cartpole", ["action_repeat=0"])
    assert not isinstance(self_play.make_env(load_config("cartpole")), ActionRepeat)


class FrameCounter(gym.Wrapper):
    frames = 0

    def step(self, action):  # type: ignore[no-untyped-def]
        FrameCounter.frames += 1
        return self.env.step(action)


@pytest.mark.slow  # LunarLander episodes, ~40 s
def test_an_evaluation_returns_the_frames_reward(monkeypatch) -> None:
    torch.manual_seed(0)
    config = load_config("cartpole", ["num_simulations=4", "action_repeat=3", "max_episode_steps=40"])
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))
    frame_env = self_play.make_frame_env
    monkeypatch.setattr(self_play, "make_frame_env", lambda c: FrameCounter(frame_env(c)))
    searched: list[int] = []
    search = self_play.search
    monkeypatch.setattr(self_play, "search",
                        lambda w, obs, *a, **k: searched.append(len(obs)) or search(w, obs, *a, **k))
    returns = self_play.evaluate(config, weights, 3, seed=2)
    assert returns is not None and sum(returns) == FrameCounter.frames  # CartPole pays 1 a frame
    assert sum(searched) == sum(-(-int(r) // 3) for r in returns)  # one decision per 3 frames
