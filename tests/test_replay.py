"""Replay math: n-step targets, K-step windows with masks (no wrap-around), prioritised
sampling with importance weights, eviction and priority updates."""

from __future__ import annotations

import numpy as np
import pytest
from reference_maths import n_step_targets

from muzero_core.game import GameRecord
from muzero_core.reanalysis_budget import ReanalysisBudget
from muzero_core.replay_buffer import ReplayBuffer


def make_game(length: int, tag: float, terminated: bool = True, actions: int = 2,
              bootstrap: float = 0.0) -> GameRecord:
    """Observations hold (tag, t) so a window shows where each row came from."""
    obs = np.stack([np.full(length + 1, tag), np.arange(length + 1)], 1).astype(np.float32)
    policies = np.tile(np.eye(actions, dtype=np.float32)[0], (length, 1))
    return GameRecord(observations=obs, actions=np.arange(length) % actions,
                      rewards=np.arange(1, length + 1, dtype=np.float32),
                      policies=policies, root_values=np.full(length, 0.5, np.float32),
                      terminated=terminated, bootstrap_value=bootstrap)


def buffer(max_games: int = 10, unroll: int = 5, td: int = 3, alpha: float = 1.0,
           beta: float = 1.0) -> ReplayBuffer:
    return ReplayBuffer(observation_dim=2, action_count=2, max_games=max_games, unroll_steps=unroll,
                        td_steps=td, discount=0.5, alpha=alpha, beta=beta, initial_capacity=8)


def test_n_step_targets_by_hand() -> None:
    rewards = np.array([1.0, 2.0, 3.0, 4.0])
    values = np.array([10.0, 20.0, 30.0, 40.0])
    z = n_step_targets(rewards, values, 0.0, td_steps=2, discount=0.5)
    # z0 = 1 + .5*2 + .25*30; z2 = 3 + .5*4 + .25*0 (terminated); z3 = 4 + .5*0; z4 = 0
    np.testing.assert_allclose(z, [9.5, 13.5, 5.0, 4.0, 0.0])
    truncated = n_step_targets(rewards, values, 8.0, td_steps=2, discount=0.5)
    np.testing.assert_allclose(truncated, [9.5, 13.5, 7.0, 8.0, 8.0])
    long = n_step_targets(rewards, values, 0.0, td_steps=50, discount=0.5)
    np.testing.assert_allclose(long[0], 1 + 0.5 * 2 + 0.25 * 3 + 0.125 * 4)


def test_window_masks_the_end_of_the_episode_and_never_wraps() -> None:
    rb = buffer(unroll=5)
    first = rb.add_game(make_game(3, tag=1.0))
    rb.add_game(make_game(4, tag=2.0))
    ids = rb.game_position_ids(first)
    batch = rb.batch_at(ids[1:2])  # t = 1 of a 3-step game: o_1, o_2, o_3 exist, then nothing
    np.testing.assert_array_equal(batch.mask[0], [1, 1, 1, 0, 0, 0])
    np.testing.assert_array_equal(batch.policy_mask[0], [1, 1, 0, 0, 0, 0])
    np.testing.assert_array_equal(batch.observations[0, :3], [[1, 1], [1, 2], [1, 3]])
    # past the end: zeros, not the next game's o_0 and not this game's start
    np.testing.assert_array_equal(batch.observations[0, 3:], np.zeros((3, 2)))
    np.testing.assert_array_equal(batch.target_rewards[0], [0, 2, 3, 0, 0, 0])
    np.testing.assert_array_equal(batch.actions[0, :2], [1, 0])
    np.testing.assert_allclose(batch.target_values[0, 3:], 0.0)
    # the policy past the end is uniform (and masked)
    np.testing.assert_allclose(batch.target_policies[0, 2:], 0.5)


def test_window_value_targets_are_the_n_step_returns() -> None:
    rb = buffer(unroll=2, td=3)
    gid = rb.add_game(make_game(6, tag=1.0))
    batch = rb.batch_at(rb.game_position_ids(gid))
    z = n_step_targets(np.arange(1, 7, dtype=np.float32), np.full(6, 0.5), 0.0, 3, 0.5)
    np.testing.assert_allclose(batch.target_values[:, 0], z[:6], rtol=1e-6)
    np.testing.assert_allclose(batch.target_values[0], z[:3], rtol=1e-6)


def test_sampling_frequencies_follow_priorities() -> None:
    rb = buffer(alpha=0.5)
    gid = rb.add_game(make_game(8, tag=1.0))
    ids = rb.game_position_ids(gid)
    raw = np.array([1.0, 4.0, 9.0, 16.0, 0.25, 1.0, 2.25, 36.0])
    rb.update_priorities(ids, raw)
    rng = np.random.default_rng(0)
    n, counts = 0, np.zeros(len(ids))
    expected = np.sqrt(raw + 1e-6) / np.sqrt(raw + 1e-6).sum()
    weights_seen = {}
    for _ in range(200):
        batch = rb.sample_batch(1024, rng)
        np.add.at(counts, batch.position_ids - ids[0], 1)
        n += 1024
        for pid, w in zip(batch.position_ids, batch.weights):
            weights_seen.setdefault(int(pid), w)
    freq = counts / n
    # chi-square test of the empirical distribution against P(i), 204,800 samples
    chi2 = float(((counts - n * expected) ** 2 / (n * expected)).sum())
    assert chi2 < 24.3, (chi2, freq, expected)  # 99.9% quantile at 7 degrees of freedom
    # importance weights (N P(i))^-1 normalised by the batch maximum: the rarest weighs 1
    rarest = int(ids[4])
    assert weights_seen[rarest] == pytest.approx(1.0)
    assert weights_seen[int(ids[7])] == pytest.approx(expected[4] / expected[7], rel=1e-5)


def test_eviction_keeps_the_newest_games_and_their_data() -> None:
    rb = buffer(max_games=3)
    gids = [rb.add_game(make_game(5 + i % 3, tag=float(i))) for i in range(20)]
    assert rb.num_games == 3
    assert list(rb.games) == gids[-3:]
    assert rb.num_positions == sum(5 + i % 3 for i in range(17, 20))
    batch = rb.sample_batch(500, np.random.default_rng(0))
    tags = set(batch.observations[:, 0, 0].tolist())
    assert tags <= {17.0, 18.0, 19.0}
    # each window's rows come from one game, in order
    for obs, mask in zip(batch.observations, batch.mask):
        live = obs[mask.astype(bool)]
        assert (live[:, 0] == live[0, 0]).all()
        np.testing.assert_array_equal(np.diff(live[:, 1]), 1)


def test_priority_updates_skip_evicted_positions() -> None:
    rb = buffer(max_games=1)
    old = rb.add_game(make_game(4, tag=0.0))
    old_ids = rb.game_position_ids(old)
    rb.add_game(make_game(4, tag=1.0))
    rb.update_priorities(old_ids, np.ones(4))  # ignored, not an error
    with pytest.raises(KeyError):
        rb.batch_at(old_ids)
    with pytest.raises(ValueError):
        rb.update_priorities(old_ids, np.array([1.0, np.nan, 1.0, 1.0]))


def test_malformed_games_are_refused_with_the_field_named() -> None:
    rb = buffer()
    game = make_game(4, tag=0.0)
    game.rewards = np.array([1.0, np.nan, 0.0, 0.0], np.float32)
    with pytest.raises(ValueError, match="rewards"):
        rb.add_game(game)
    game = make_game(4, tag=0.0)
    game.observations = game.observations[:-1]
    with pytest.raises(ValueError, match="observations"):
        rb.add_game(game)
    assert rb.num_games == 0


def test_reanalysed_targets_replace_values() -> None:
    rb = buffer(td=2)
    gid = rb.add_game(make_game(4, tag=0.0, terminated=False, bootstrap=1.0))
    assert rb.update_targets(gid, np.full((4, 2), 0.5, np.float32), np.full(4, 3.0, np.float32),
                             bootstrap_value=2.0, training_step=7)
    batch = rb.batch_at(rb.game_position_ids(gid))
    z = n_step_targets(np.arange(1, 5, dtype=np.float32), np.full(4, 3.0), 2.0, 2, 0.5)
    np.testing.assert_allclose(batch.target_values[:, 0], z[:4])
    np.testing.assert_allclose(batch.target_policies[:, 0], 0.5)


def test_state_round_trip() -> None:
    rb = buffer(max_games=4)
    for i in range(7):
        rb.add_game(make_game(3 + i, tag=float(i)))
    copy = buffer(max_games=4)
    copy.load_state_arrays(rb.state_arrays())
    assert list(copy.games) == list(rb.games)
    ids = np.concatenate([rb.game_position_ids(g) for g in rb.games])
    a, b = rb.batch_at(ids), copy.batch_at(ids)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def sampled_target_age(reanalyse: bool, games: int = 2000, window: int = 100, since: int = 300) -> float:
    """Mean age (in 'training steps') of sampled targets: one game of 10 steps is played per
    training step, and reanalysis gets the trainer's budget (a quarter of the search), choosing
    through `pick_for_reanalysis` and counting through `ReanalysisBudget`."""
    rb = buffer(max_games=window)
    budget = ReanalysisBudget(enabled=reanalyse, fraction=0.25)
    rng = np.random.default_rng(0)
    ages = []
    for step in range(games):
        game = make_game(10, tag=float(step))
        game.training_step = step
        rb.add_game(game)
        budget.played += game.length
        while budget.allows() and (picked := rb.pick_for_reanalysis(step)) is not None:
            game_id, observations = picked
            t_len = len(observations) - 1
            assert rb.update_targets(game_id, np.full((t_len, 2), 0.5, np.float32),
                                     np.zeros(t_len, np.float32), 0.0, training_step=step)
            budget.reanalysed += t_len
        if step >= since:
            ages.append(step - rb.sample_batch(64, rng).target_steps.mean())
    assert budget.share() == pytest.approx(0.25 if reanalyse else 0.0, abs=0.01)
    return float(np.mean(ages))


def test_reanalysis_lowers_the_age_of_sampled_targets() -> None:
    """Refreshing the game with the oldest targets refreshes the one evicted next (first in, first
    out): its new targets are never sampled and the mean age stays at the window's half, as with
    no reanalysis at all. Picking by age x remaining life lowers it by about a sixth."""
    off = sampled_target_age(reanalyse=False)
    on = sampled_target_age(reanalyse=True)
    assert off == pytest.approx(50, rel=0.1)  # half the window
    assert on < 0.9 * off, (on, off)


def test_reanalysis_refreshes_the_oldest_while_the_window_fills() -> None:
    """Before the window is full nothing is evicted: every game lives as long, and the best pick
    is the oldest stamp (age x remaining life with the window's free room counted)."""
    off = sampled_target_age(reanalyse=False, games=400, window=1000, since=0)
    on = sampled_target_age(reanalyse=True, games=400, window=1000, since=0)
    assert on < 0.8 * off, (on, off)


def test_pick_for_reanalysis_skips_fresh_and_excluded_games() -> None:
    rb = buffer(max_games=10)
    ids = []
    for step in range(3):
        game = make_game(3, tag=float(step))
        game.training_step = step
        ids.append(rb.add_game(game))
    assert rb.pick_for_reanalysis(0) is None  # nothing is older than step 0's weights
    first = rb.pick_for_reanalysis(10)[0]
    assert first in ids
    second = rb.pick_for_reanalysis(10, exclude={first})[0]
    assert second != first
    assert rb.pick_for_reanalysis(10, exclude=set(ids)) is None


def test_older_reanalysis_results_do_not_replace_newer_ones() -> None:
    rb = buffer(td=2)
    gid = rb.add_game(make_game(4, tag=0.0, terminated=False, bootstrap=1.0))
    new = np.full(4, 3.0, np.float32)
    assert rb.update_targets(gid, np.full((4, 2), 0.5, np.float32), new, 2.0, training_step=9)
    assert not rb.update_targets(gid, np.full((4, 2), 0.1, np.float32), np.zeros(4, np.float32), 0.0,
                                 training_step=5)
    batch = rb.batch_at(rb.game_position_ids(gid))
    np.testing.assert_allclose(batch.target_policies[:, 0], 0.5)
    np.testing.assert_array_equal(batch.target_steps, 9)
    z = n_step_targets(np.arange(1, 5, dtype=np.float32), new, 2.0, 2, 0.5)
    np.testing.assert_allclose(batch.target_values[:, 0], z[:4])


def test_target_mask_trains_past_a_termination_only() -> None:
    rb = buffer(unroll=5)
    done = rb.add_game(make_game(3, tag=1.0, terminated=True))
    cut = rb.add_game(make_game(3, tag=2.0, terminated=False, bootstrap=4.0))
    ended = rb.batch_at(rb.game_position_ids(done)[1:2])
    np.testing.assert_array_equal(ended.mask[0], [1, 1, 1, 0, 0, 0])
    np.testing.assert_array_equal(ended.target_mask[0], [1, 1, 1, 1, 1, 1])  # absorbing: 0 and 0
    np.testing.assert_array_equal(ended.target_values[0, 2:], 0.0)
    np.testing.assert_array_equal(ended.target_rewards[0, 3:], 0.0)
    truncated = rb.batch_at(rb.game_position_ids(cut)[1:2])
    np.testing.assert_array_equal(truncated.target_mask[0], [1, 1, 1, 0, 0, 0])
    # a round trip through the saved state keeps both (they are rebuilt from per-game facts)
    copy = buffer(unroll=5)
    copy.load_state_arrays(rb.state_arrays())
    again = copy.batch_at(rb.game_position_ids(done)[1:2])
    np.testing.assert_array_equal(again.target_mask, ended.target_mask)
    np.testing.assert_array_equal(again.target_steps, ended.target_steps)
