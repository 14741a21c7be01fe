"""Observation history: the agent sees the last `length` decisions, each as its observation beside
the one-hot of the action that led to it (zeros for the episode's start, and before it), newest
last, concatenated into one vector. At 1 the wrapper is not applied.

Why: LunarLander pays its +100 once Box2D puts the lander to sleep, about half a second (25
frames) after the last engine impulse; nothing in one 8-number observation says how long the
lander has rested or what it fired last, so from one observation the model cannot time that
reward. The screened lunarlander settings' greedy landers most often fail by resting on the pad
with an engine firing until the time limit (diagnosis.md of docs/results/lunarlander-solved).
Stacking frames is how MuZero's Atari agents see motion (the last 32 frames and actions)."""

from __future__ import annotations

from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np


class ObservationHistory(gym.Wrapper):
    def __init__(self, env: gym.Env, length: int) -> None:
        if length < 1:
            raise ValueError(f"observation history must be at least 1 decision, got {length}")
        space, actions = env.observation_space, env.action_space
        if not isinstance(actions, gym.spaces.Discrete) or not isinstance(space, gym.spaces.Box) \
                or len(space.shape) != 1:
            raise ValueError("observation history needs vector observations and discrete actions")
        super().__init__(env)
        self.length, self.actions = length, int(actions.n)
        self.width = int(space.shape[0]) + self.actions
        low = np.concatenate([space.low.astype(np.float32), np.zeros(self.actions, np.float32)])
        high = np.concatenate([space.high.astype(np.float32), np.ones(self.actions, np.float32)])
        self.observation_space = gym.spaces.Box(np.tile(low, length), np.tile(high, length), dtype=np.float32)
        self._entries: deque[np.ndarray] = deque(maxlen=length)

    def _entry(self, obs: Any, action: int | None) -> np.ndarray:
        entry = np.zeros(self.width, np.float32)
        entry[: self.width - self.actions] = obs
        if action is not None:
            entry[self.width - self.actions + int(action)] = 1.0
        return entry

    def _stacked(self) -> np.ndarray:
        return np.concatenate(self._entries)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._entries.extend(np.zeros(self.width, np.float32) for _ in range(self.length - 1))
        self._entries.append(self._entry(obs, None))
        return self._stacked(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._entries.append(self._entry(obs, int(action)))
        return self._stacked(), reward, terminated, truncated, info
