"""The research script muzero_research/scripts/lunarlander_outcomes.py: its episode classes and
decision margins on hand-made cases, and the greedy episodes it records being the evaluator's own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from muzero_core import self_play
from muzero_core.config import load_config
from muzero_core.inference import export_weights
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_research.scripts import lunarlander_outcomes as outcomes


def test_outcomes_follow_the_final_reward_and_the_time_limit() -> None:
    assert outcomes.classify(100.0, True, False) == outcomes.LANDED
    assert outcomes.classify(-100.0, True, False) == outcomes.CRASHED
    assert outcomes.classify(-0.3, False, True) == outcomes.TIMED_OUT
    assert outcomes.classify(2.0, True, False) == outcomes.OTHER
    # the reference's variant divides every reward by 3: its +-100 arrive as +-33.3...
    third = 1 / 3
    assert outcomes.classify(100.0 * third, True, False, third) == outcomes.LANDED
    assert outcomes.classify(-100.0 * third, True, False, third) == outcomes.CRASHED
    assert outcomes.classify(100.0, True, False, third) == outcomes.OTHER


def test_decision_margins_on_hand_counted_visits() -> None:
    counts = [np.array([[30, 10, 5, 5], [20, 19, 6, 5]]), np.array([[25, 25, 0, 0]])]
    found = outcomes.decision_margins(counts)
    # margins 0.4, 0.02, 0.0 (of 50 visits each); top shares 0.6, 0.4, 0.5
    assert found["moves"] == 3 and found["median_margin"] == pytest.approx(0.02)
    assert found["mean_top_share"] == pytest.approx(0.5)
    assert found["share_within_0.05"] == pytest.approx(2 / 3, abs=1e-3)


def test_recording_changes_no_episode() -> None:
    config = load_config("cartpole", ["num_simulations=4", "max_episode_steps=40"])
    torch.manual_seed(0)
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))
    plain = self_play.evaluate(config, weights, 3, seed=2)
    visits: list[np.ndarray] = []
    search = self_play.search
    with outcomes.recorded_searches(visits):
        recorded = self_play.evaluate(config, weights, 3, seed=2)
    assert recorded == plain and self_play.search is search  # put back afterwards
    assert sum(len(v) for v in visits) == sum(plain)  # one root per move (CartPole pays 1 a move)
    assert all(v.sum(1).min() >= 4 for v in visits)


def test_a_temperature_draws_from_the_visits_and_zero_takes_the_most_visited(monkeypatch) -> None:
    config = load_config("cartpole", ["num_simulations=7", "max_episode_steps=30"])
    torch.manual_seed(1)
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))
    chosen: list[tuple[float, np.ndarray, np.ndarray]] = []
    original = self_play.choose_actions

    def recording(visits: np.ndarray, temperature: float, rng: np.random.Generator) -> np.ndarray:
        actions = original(visits, temperature, rng)
        chosen.append((temperature, np.array(visits), actions))
        return actions

    monkeypatch.setattr(self_play, "choose_actions", recording)
    greedy = self_play.evaluate(config, weights, 4, seed=3)
    assert greedy is not None and {t for t, _, _ in chosen} == {0.0}
    assert all((a == v.argmax(1)).all() for _, v, a in chosen)
    chosen.clear()
    drawn = self_play.evaluate(config, weights, 4, seed=3, temperature=1.0)
    assert drawn is not None and {t for t, _, _ in chosen} == {1.0}
    assert sum(int((a != v.argmax(1)).sum()) for _, v, a in chosen) > 0  # not the greedy pick


@pytest.mark.parametrize("action", [0, 2])
def test_the_recorder_counts_main_engine_moves_and_the_first_contact(action: int) -> None:
    import gymnasium as gym

    episodes: list[outcomes.Episode] = []
    env = outcomes.OutcomeRecorder(gym.make("LunarLander-v3"), episodes)
    env.reset(seed=4)
    contact, moves, done = None, 0, False
    while not done:
        obs, _, terminated, truncated, _ = env.step(action)
        moves += 1
        if contact is None and (obs[6] > 0.5 or obs[7] > 0.5):
            contact, touch = moves, obs.copy()
        done = terminated or truncated
    env.close()
    (episode,) = episodes
    assert episode.length == moves and episode.first_contact == contact
    if contact is not None:  # the state it touched in, as the observation showed it
        assert episode.contact_angle == pytest.approx(abs(touch[4]))
        assert episode.contact_spin == pytest.approx(abs(touch[5]))
        assert episode.contact_fall == pytest.approx(touch[3])
        assert episode.contact_on_pad == (abs(touch[0]) < 0.2)
    assert episode.main_engine == (moves if action == 2 else 0)
    if action == 0:  # falling with no engine: it touches down and the episode ends on the ground
        assert contact is not None and contact <= moves


def test_the_summary_says_how_each_outcome_arrived_at_its_first_touch() -> None:
    def episode(outcome: str, angle: float | None, on_pad: bool | None) -> outcomes.Episode:
        touched = angle is not None
        return outcomes.Episode(outcome, 200, 100.0, 0.0, touched, 0.0, 150 if touched else None,
                                50, angle, 0.1 if touched else None, -0.2 if touched else None,
                                on_pad)

    found = outcomes.summarise([episode(outcomes.CRASHED, 0.4, True),
                                episode(outcomes.CRASHED, 0.2, False),
                                episode(outcomes.CRASHED, None, None),  # out of bounds, never touched
                                episode(outcomes.LANDED, 0.02, True)])
    crashed = found[outcomes.CRASHED]
    assert crashed["count"] == 3 and crashed["mean_first_contact"] == 150.0
    assert crashed["at_contact"] == {"mean_abs_angle": pytest.approx(0.3), "mean_abs_spin": 0.1,
                                     "mean_fall_speed": -0.2, "on_pad": 1}
    assert found[outcomes.LANDED]["at_contact"]["mean_abs_angle"] == pytest.approx(0.02)
    assert "at_contact" not in found[outcomes.TIMED_OUT]


def test_several_checkpoints_are_averaged_parameter_by_parameter(tmp_path: Path) -> None:
    from muzero_core.config import save_config

    config = load_config("lunarlander", ["hidden=[8]", "state_dim=4"])
    save_config(config, tmp_path / "config.yaml")
    obs_dim, actions = self_play.env_spaces(config)
    shape = NetworkShape.from_config(config, obs_dim, actions)
    paths, networks = [], []
    for step, seed in ((1000, 1), (2000, 2)):
        torch.manual_seed(seed)
        networks.append(MuZeroNetwork(shape))
        paths.append(tmp_path / f"step_{step}.pt")
        torch.save({"learner": {"model": networks[-1].state_dict(), "step": step}}, paths[-1])
    mean = MuZeroNetwork(shape)
    with torch.no_grad():
        for name, tensor in mean.state_dict().items():
            tensor.copy_((networks[0].state_dict()[name] + networks[1].state_dict()[name]) / 2)
    _, averaged, step = outcomes.load_weights(tmp_path, paths)
    _, first, _ = outcomes.load_weights(tmp_path, paths[:1])
    assert step == 2000
    for got, want in zip(averaged, export_weights(mean)):
        if isinstance(got, tuple):  # the weight matrices and biases
            for a, b in zip(got, want):
                np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-7)
        else:  # the supports: sizes, their space, their bins' values
            np.testing.assert_array_equal(got, want)
    # and the average is neither checkpoint
    assert not np.allclose(averaged.representation_w[0], first.representation_w[0])
