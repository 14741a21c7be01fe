"""Action repeat (frame skip): the agent decides every `repeat` frames and each decision's action
is played for that many frames, their rewards summed; a termination or the time limit within
the repeat ends it there. The environment itself is unchanged: an episode's return is the same
sum of frame rewards, its time limit still counts frames.

Why: on LunarLander the choices that separate a quick landing from hovering differ by fractions
of a reward per frame, far below the value function's error; deciding every few frames makes
each choice's consequence a few times larger and lets the same search look a few times further
ahead (DQN's and MuZero's Atari agents decide every 4 frames)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym


class ActionRepeat(gym.Wrapper):
    def __init__(self, env: gym.Env, repeat: int) -> None:
        if repeat < 1:
            raise ValueError(f"action repeat must be at least 1, got {repeat}")
        super().__init__(env)
        self.repeat = repeat

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        total = 0.0
        for _ in range(self.repeat):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info
