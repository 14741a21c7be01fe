"""The compiled n-step targets and initial priorities (muzero_core/targets.py) against a
straightforward reference written here, and bit for bit against the numpy version in
tests/reference_maths.py, on random games: terminated and truncated, td_steps longer than the game,
discount 1 and below 1. Also the decoded game's views (services/wire/codec.py)."""

from __future__ import annotations

import numpy as np
import pytest
import reference_maths as reference_numpy

from muzero_core import targets
from muzero_core.game import GameRecord
from muzero_core.replay_buffer import PRIORITY_EPS, ReplayBuffer
from services.wire import muzero_pb2 as pb
from services.wire.codec import WireError, decode_game, encode_game


def straightforward_targets(rewards: np.ndarray, root_values: np.ndarray, bootstrap: float,
                            td_steps: int, discount: float) -> np.ndarray:
    """z_t = sum_{i<n} discount^i u_{t+i} + discount^n nu_{t+n}, n = min(td_steps, T - t), nu_T the
    bootstrap value: the definition, one position at a time, in float64."""
    t_len = len(rewards)
    values = [float(v) for v in root_values] + [float(bootstrap)]
    z = np.zeros(t_len + 1)
    for t in range(t_len + 1):
        n = min(td_steps, t_len - t)
        z[t] = sum(discount ** i * float(rewards[t + i]) for i in range(n)) + discount ** n * values[t + n]
    return z


def random_game(rng: np.random.Generator, length: int, terminated: bool, scale: float = 1.0,
                dtype: type = np.float32) -> GameRecord:
    return GameRecord(
        observations=rng.normal(size=(length + 1, 4)).astype(np.float32),
        actions=rng.integers(0, 2, length),
        rewards=(scale * rng.normal(size=length)).astype(np.float32),
        policies=np.full((length, 2), 0.5, np.float32),
        root_values=(scale * rng.normal(size=length)).astype(dtype),
        terminated=terminated,
        bootstrap_value=0.0 if terminated else float(scale * rng.normal()))


CASES = [(length, td, discount, terminated)
         for length in (1, 2, 7, 200, 501)
         for td in (1, 5, 50, 600)  # 600: longer than every game here
         for discount in (1.0, 0.997, 0.5)
         for terminated in (True, False)]


@pytest.mark.parametrize("length,td_steps,discount,terminated", CASES)
def test_targets_match_the_definition_and_the_numpy_code(length: int, td_steps: int, discount: float,
                                                         terminated: bool) -> None:
    rng = np.random.default_rng(length * 1000 + td_steps + int(terminated))
    for scale, dtype in ((1.0, np.float32), (1e6, np.float32), (1.0, np.float64)):
        g = random_game(rng, length, terminated, scale, dtype)
        z, priorities = targets.targets_and_priorities(g.rewards, g.root_values, g.bootstrap_value,
                                                       td_steps, discount)
        assert z.dtype == np.float32 and z.shape == (length + 1,)
        assert priorities.dtype == np.float32 and priorities.shape == (length,)
        # the definition, within float32 rounding (sums of up to td_steps terms of size `scale`)
        exact = straightforward_targets(g.rewards, g.root_values, g.bootstrap_value, td_steps, discount)
        tolerance = 2e-7 * scale * min(td_steps + 1, length + 1)
        np.testing.assert_allclose(z, exact, rtol=1e-6, atol=tolerance)
        np.testing.assert_allclose(priorities, np.abs(np.asarray(g.root_values, np.float64) - exact[:-1]),
                                   rtol=1e-6, atol=2 * tolerance)
        assert z[length] == np.float32(g.bootstrap_value)  # z_T = nu_T (0 after a termination)
        # and bit for bit what the numpy code gave before (stored priorities stay comparable)
        np.testing.assert_array_equal(z, reference_numpy.n_step_targets(
            g.rewards, g.root_values, g.bootstrap_value, td_steps, discount))
        np.testing.assert_array_equal(priorities, reference_numpy.initial_priorities(g, td_steps, discount))
        np.testing.assert_array_equal(targets.initial_priorities(g, td_steps, discount), priorities)
        np.testing.assert_array_equal(targets.n_step_targets(
            g.rewards, g.root_values, g.bootstrap_value, td_steps, discount), z)


def test_mismatched_lengths_are_refused() -> None:
    with pytest.raises(ValueError, match="one value per step"):
        targets.targets_and_priorities(np.zeros(3, np.float32), np.zeros(4, np.float32), 0.0, 5, 0.9)


def test_index_stores_the_same_targets_and_priorities() -> None:
    """The replay index, fed games without priorities, after reanalysis and after a wrap of its
    arrays, holds the reference's targets and (p + eps)^alpha."""
    rng = np.random.default_rng(7)
    td, discount, alpha = 50, 0.997, 0.5
    buffer = ReplayBuffer(4, 2, max_games=6, unroll_steps=5, td_steps=td, discount=discount,
                          alpha=alpha, beta=1.0, initial_capacity=64)
    for k in range(20):
        g = random_game(rng, int(rng.integers(1, 120)), terminated=bool(k % 2))
        game_id = buffer.add_game(g)
        entry = buffer.games[game_id]
        rows = slice(entry.first_id - buffer.base_id, entry.first_id - buffer.base_id + g.length + 1)
        z = reference_numpy.n_step_targets(g.rewards, g.root_values, g.bootstrap_value, td, discount)
        np.testing.assert_array_equal(buffer.value_target[rows], z)
        expected = (np.float64(reference_numpy.initial_priorities(g, td, discount)) + PRIORITY_EPS) ** alpha
        np.testing.assert_array_equal(buffer.priority[rows][:-1], expected)
        fresh = rng.normal(size=g.length).astype(np.float32)
        assert buffer.update_targets(game_id, g.policies, fresh, 1.5, training_step=k + 1)
        bootstrap = 0.0 if g.terminated else 1.5
        np.testing.assert_array_equal(buffer.value_target[rows], reference_numpy.n_step_targets(
            g.rewards, fresh, bootstrap, td, discount))


def test_decoded_game_is_a_read_only_view_with_the_same_values() -> None:
    rng = np.random.default_rng(3)
    g = random_game(rng, 30, terminated=False)
    message = pb.Game.FromString(encode_game(g, "k").SerializeToString())
    back = decode_game(message, 4, 2)
    for name in ("observations", "actions", "rewards", "policies", "root_values"):
        np.testing.assert_array_equal(getattr(back, name), getattr(g, name))
        assert not getattr(back, name).flags.writeable  # a view of the message's bytes, not a copy
    assert back.bootstrap_value == g.bootstrap_value and back.terminated == g.terminated
    bad = random_game(rng, 5, terminated=True)
    bad.actions[2] = 2
    with pytest.raises(WireError, match="actions': values must be in"):
        decode_game(encode_game(bad, "k"), 4, 2)
    bad.actions[2] = -1
    with pytest.raises(WireError, match="actions': values must be in"):
        decode_game(encode_game(bad, "k"), 4, 2)
