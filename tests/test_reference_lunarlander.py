"""The reference code's LunarLander (`env_variant: reference-deterministic`): its fixed terrain,
engines without noise, random initial push, rewards x 1/3 and 700 moves; the config's checks;
and the grid that runs the paper's LunarLander table on it."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("Box2D", reason="LunarLander needs box2d (pip install gymnasium[box2d])")

from gymnasium.envs.box2d.lunar_lander import SCALE, VIEWPORT_H, LunarLander  # noqa: E402

from muzero_core import reference_lunarlander as ref  # noqa: E402
from muzero_core.config import ConfigError, load_config  # noqa: E402
from muzero_core.self_play import env_spaces, evaluate, make_env  # noqa: E402
from muzero_research.experiments.grid import read_grid, resolve_runs  # noqa: E402

H = VIEWPORT_H / SCALE
VARIANT = ["env_variant=reference-deterministic"]
# fires every engine, so dispersion (if any) and the side engines' torque both matter
ACTIONS = [2, 2, 1, 2, 3, 0, 2, 1, 1, 2, 3, 3, 2, 0, 2] * 6


def terrain(env: object) -> list[tuple[float, float]]:
    """The ground's corners (the moon body's edges, less its bottom line at y = 0)."""
    moon = env.unwrapped.moon  # type: ignore[attr-defined]
    return sorted({(round(x, 6), round(y, 6)) for f in moon.fixtures for x, y in f.shape.vertices
                   if y > 0})


def rollout(env: object, actions: list[int]) -> tuple[np.ndarray, list[float]]:
    observations, rewards = [], []
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(a)  # type: ignore[attr-defined]
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(observations), rewards


def test_the_terrain_is_the_references_and_the_same_every_game() -> None:
    env = ref.make_reference_env()
    env.reset(seed=0)
    first = terrain(env)
    for seed in (1, 2, 12345):
        env.reset(seed=seed)
        assert terrain(env) == first
    env.reset()  # a reset without a seed continues the stream: still the same ground
    assert terrain(env) == first
    # the reference's heights: H/3 everywhere but the five pad chunks at H/4, smoothed as v2 does
    heights = [H / 3] * 12
    heights[3:8] = [H / 4] * 5
    smooth = [0.33 * (heights[i - 1] + heights[i] + heights[i + 1]) for i in range(11)]
    xs = [600 / SCALE / 10 * i for i in range(11)]
    assert first == sorted({(round(x, 6), round(y, 6)) for x, y in zip(xs, smooth)})
    # a level plain both sides, the pad flat between its flags
    ys = dict(first)
    assert {ys[round(xs[i], 6)] for i in (0, 1, 9, 10)} == {round(0.99 * H / 3, 6)}
    assert {ys[round(xs[i], 6)] for i in (4, 5, 6)} == {round(0.99 * H / 4, 6)}
    # v3 itself draws new ground each game
    plain = LunarLander()
    plain.reset(seed=0)
    other = terrain(plain)
    plain.reset(seed=1)
    assert terrain(plain) != other and other != first


def test_the_engines_add_no_noise_and_the_push_stays_random() -> None:
    def trajectories(env: object) -> tuple[np.ndarray, np.ndarray]:
        env.reset(seed=7)  # type: ignore[attr-defined]
        a, _ = rollout(env, ACTIONS)
        env.reset(seed=7)  # type: ignore[attr-defined]
        env.unwrapped.np_random.random(17)  # type: ignore[attr-defined]  # move the stream on
        b, _ = rollout(env, ACTIONS)
        return a, b

    # the same start and actions give the same flight, whatever the generator's state
    a, b = trajectories(ref.make_reference_env())
    assert len(a) == len(b) and np.array_equal(a, b)
    # v3's engines draw their dispersion from that generator: the test can tell
    a, b = trajectories(LunarLander())
    assert not (len(a) == len(b) and np.array_equal(a, b))
    # the initial push is still drawn: different seeds start with different velocities
    env = ref.make_reference_env()
    starts = {tuple(env.reset(seed=s)[0][2:4].round(6)) for s in range(5)}
    assert len(starts) == 5
    assert np.array_equal(env.reset(seed=3)[0], env.reset(seed=3)[0])


def test_rewards_are_v3s_divided_by_three_on_the_same_flight() -> None:
    env = ref.make_reference_env()
    env.reset(seed=11)
    obs, rewards = rollout(env, ACTIONS * 5)
    # v3 itself, given the variant's draws on the same stream: the same flight, rewards x 3
    plain = LunarLander()
    plain._np_random = ref._ReferenceDraws(np.random.default_rng(11).bit_generator)
    plain.reset()  # no seed: keeps the generator set above
    plain_obs, plain_rewards = rollout(plain, ACTIONS * 5)
    assert np.array_equal(obs, plain_obs)
    assert np.allclose(rewards, np.array(plain_rewards) / 3, rtol=0, atol=1e-12)
    assert ref.reward_scale(load_config("paper-lunarlander", VARIANT)) == pytest.approx(1 / 3)
    assert ref.reward_scale(load_config("paper-lunarlander")) == 1.0


def test_games_end_at_700_moves_unless_the_config_says_otherwise() -> None:
    config = load_config("paper-lunarlander", VARIANT)
    env = make_env(config)
    assert env.spec.max_episode_steps == 700 and isinstance(env.unwrapped, ref.ReferenceLunarLander)
    assert not env.unwrapped.enable_wind
    short = make_env(config.replace(max_episode_steps=5))
    short.reset(seed=0)
    assert [short.step(0)[3] for _ in range(5)] == [False] * 4 + [True]
    assert env_spaces(config) == (8, 4)
    assert type(make_env(load_config("paper-lunarlander")).unwrapped) is LunarLander  # off by default


def test_an_unknown_draw_fails_loudly() -> None:
    draws = ref._ReferenceDraws(np.random.default_rng(0).bit_generator)
    with pytest.raises(RuntimeError, match="does not know"):
        draws.uniform(0.0, 2.0)


@pytest.fixture
def small_lunar_weights() -> object:
    import torch

    from muzero_core.inference import export_weights
    from muzero_core.networks import MuZeroNetwork, NetworkShape

    config = load_config("paper-lunarlander")
    torch.manual_seed(0)
    net = MuZeroNetwork(NetworkShape(observation_dim=8, action_count=4, state_dim=config.state_dim,
                                     hidden=config.hidden,
                                     reward_support_size=config.reward_support_size,
                                     value_support_size=config.value_support_size))
    return export_weights(net)


def test_the_evaluator_plays_the_variant(small_lunar_weights: object, monkeypatch) -> None:
    """Every environment the evaluator makes is the reference variant, and the returns it reports
    are the sums of the (1/3-scaled) rewards those environments gave."""
    from muzero_core import self_play

    made: list[gym.Env] = []
    emitted: list[list[float]] = []
    original = self_play.make_frame_env

    def recording(config):  # type: ignore[no-untyped-def]
        env = original(config)
        made.append(env)
        rewards: list[float] = []
        emitted.append(rewards)
        step = env.step

        def recorded_step(action):  # type: ignore[no-untyped-def]
            out = step(action)
            rewards.append(float(out[1]))
            return out

        env.step = recorded_step  # type: ignore[method-assign]
        return env

    monkeypatch.setattr(self_play, "make_frame_env", recording)
    config = load_config("paper-lunarlander", [*VARIANT, "num_simulations=2", "max_episode_steps=30"])
    returns = evaluate(config, small_lunar_weights, 2, seed=0)  # type: ignore[arg-type]
    assert len(made) == 2 and all(isinstance(env.unwrapped, ref.ReferenceLunarLander) for env in made)
    assert all(env.unwrapped.reward_scale == pytest.approx(1 / 3) for env in made)
    assert all(0 < len(r) <= 30 for r in emitted)
    assert sorted(returns) == pytest.approx(sorted(sum(r) for r in emitted))


@pytest.mark.parametrize(("overrides", "message"), [
    (["env_variant=deterministic"], "unknown variant 'deterministic'"),
    (["env_variant=reference-deterministic", "env_id=CartPole-v1"],
     "a variant of LunarLander-v3, not of 'CartPole-v1'"),
    (["env_variant=reference-deterministic", "env_id=LunarLander-v2"], "set env_id: LunarLander-v3"),
])
def test_bad_variants_are_refused(overrides: list[str], message: str) -> None:
    with pytest.raises(ConfigError, match="env_variant") as info:
        load_config("paper-lunarlander", overrides)
    assert message in str(info.value)


def test_the_grid_is_the_papers_lunarlander_table_on_the_reference(tmp_path: Path) -> None:
    grid, _ = read_grid("paper-lunarlander-reference")
    specs = resolve_runs(grid, tmp_path, [])
    assert len(specs) == 5 * 5 and sorted({s.seed for s in specs}) == [0, 1, 2, 3, 4]
    assert {(s.variant.group, s.variant.tag) for s in specs} == {
        ("default", "0.0"), ("reconstruction", "1.0"), ("consistency", "1.0"), ("hybrid", "1.0"),
        ("pretrained", "1.0")}
    assert all((s.config.env_variant, s.config.env_id, s.config.training_steps, s.config.num_envs,
                s.config.train_steps_per_env_step, s.config.reference_eval_interval)
               == ("reference-deterministic", "LunarLander-v3", 30000, 1, 0.5, 100) for s in specs)
    weights = {s.variant.name: (s.config.reconstruction_weight, s.config.consistency_weight,
                                s.config.pretrain_steps) for s in specs}
    assert weights == {"muzero": (0.0, 0.0, 0), "lg": (1.0, 0.0, 0), "lc": (0.0, 1.0, 0),
                       "lg-lc": (1.0, 1.0, 0), "lg-lc-pre": (1.0, 1.0, 5000)}
    # everything else is the paper's LunarLander preset
    base = load_config("paper-lunarlander")
    muzero = next(s for s in specs if s.variant.name == "muzero" and s.seed == 0).config
    assert muzero == base.replace(env_variant="reference-deterministic", training_steps=30000,
                                  train_steps_per_env_step=0.5, num_envs=1,
                                  reference_eval_interval=100)
