"""observation_history: each observation holds the last N decisions' observations beside the
one-hot of the action that led to each (zeros before the episode), newest last; an episode's
reset clears it, also under the vector env's autoreset; and a run trains on it end to end."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from cli_helpers import muzero, rows
from test_train_cli import TINY

from muzero_core import self_play
from muzero_core.config import ConfigError, load_config
from muzero_core.observation_history import ObservationHistory

WIDTH = 4 + 2  # CartPole: 4 numbers and 2 actions per decision


def _entries(stacked: np.ndarray) -> list[np.ndarray]:
    return [stacked[i * WIDTH:(i + 1) * WIDTH] for i in range(len(stacked) // WIDTH)]


def test_the_last_decisions_with_the_actions_that_led_to_them() -> None:
    plain, history = gym.make("CartPole-v1"), ObservationHistory(gym.make("CartPole-v1"), 3)
    first, _ = plain.reset(seed=3)
    stacked, _ = history.reset(seed=3)
    assert stacked.shape == history.observation_space.shape == (3 * WIDTH,)
    oldest, older, newest = _entries(stacked)
    assert not oldest.any() and not older.any()
    assert np.array_equal(newest, np.concatenate([first, [0, 0]]))  # no action before the start
    seen = [first]
    for action in (1, 0, 0):
        obs, _, _, _, _ = plain.step(action)
        stacked, _, _, _, _ = history.step(action)
        seen.append(obs)
        assert np.array_equal(_entries(stacked)[-1], np.concatenate([obs, np.eye(2)[action]]))
    # after 3 moves: the observations after moves 1-3, each beside its action
    assert [e[:4].tolist() for e in _entries(stacked)] == [o.astype(np.float32).tolist() for o in seen[1:]]
    assert [int(np.argmax(e[4:])) for e in _entries(stacked)] == [1, 0, 0]


def test_a_new_episode_starts_with_an_empty_history_under_autoreset() -> None:
    config = load_config("cartpole", ["observation_history=4"])
    envs = gym.vector.SyncVectorEnv([lambda: self_play.make_env(config)],
                                    autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    obs, _ = envs.reset(seed=0)
    done, moves = False, 0
    while not done:  # pushing one way: the pole falls within a few dozen moves
        obs, _, terminated, truncated, info = envs.step(np.array([1]))
        done, moves = bool(terminated[0] or truncated[0]), moves + 1
    assert moves >= 4
    final = info["final_obs"][0]
    assert all(e[4:].tolist() == [0, 1] for e in _entries(final))  # the ended episode's last 4 moves
    restarted = _entries(obs[0])
    assert not any(e.any() for e in restarted[:3]) and not restarted[3][4:].any()


def test_config_sizes_the_observation_and_refuses_no_history() -> None:
    assert self_play.env_spaces(load_config("cartpole", ["observation_history=5"])) == (5 * WIDTH, 2)
    assert not isinstance(self_play.make_env(load_config("cartpole")), ObservationHistory)
    with pytest.raises(ConfigError, match="observation_history"):
        load_config("cartpole", ["observation_history=0"])


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_muzero_train_with_an_observation_history(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = muzero("train", "cartpole", "--steps", "30", "--seed", "1", "--out", str(out), "--quiet",
                  "--set", "observation_history=3", "--set", "reconstruction_weight=1", *TINY)
    assert done.returncode == 0, done.stderr
    assert int(rows(out / "metrics.csv")[-1]["step"]) == 30
    assert float(rows(out / "metrics.csv")[-1]["reconstruction"]) > 0  # l^g rebuilds the 18 numbers
