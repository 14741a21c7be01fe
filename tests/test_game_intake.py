"""The replay's game intake (services/replay/game_intake.py): the fast path accepts what the checked path
(codec.decode_game + game_validation) accepts, with the same arrays and priorities, and every game
it does not accept gets the checked path's error, text and type."""

from __future__ import annotations

import numpy as np
import pytest
from service_helpers import make_game

from muzero_core.targets import targets_and_priorities
from services.replay.game_intake import intake_game
from services.replay.game_validation import GameLimits, GameRejected, check_game, checked_priorities
from services.wire.codec import WireError, decode_game, encode_game

LIMITS = GameLimits(max_steps=551)


def _checked(message):
    game = decode_game(message, 4, 2)
    check_game(game, LIMITS)
    game.priorities = checked_priorities(game, 50, 0.997)
    return game


def test_a_good_game_is_taken_as_the_checked_path_takes_it() -> None:
    rng = np.random.default_rng(0)
    for length, terminated in ((1, True), (7, False), (200, True)):
        game = make_game(length, 1.0, rng)
        game.terminated = terminated
        game.bootstrap_value = 0.0 if terminated else 3.5
        message = encode_game(game, "k")
        taken, want = intake_game(message, 4, 2, LIMITS, 50, 0.997), _checked(message)
        for name in ("observations", "actions", "rewards", "policies", "root_values", "priorities"):
            np.testing.assert_array_equal(getattr(taken.game, name), getattr(want, name), err_msg=name)
        assert (taken.game.terminated, taken.game.bootstrap_value) == (want.terminated, want.bootstrap_value)
        z, _ = targets_and_priorities(want.rewards, want.root_values, want.bootstrap_value, 50, 0.997)
        np.testing.assert_array_equal(taken.value_targets, z)


def _spoiled(what: str):
    rng = np.random.default_rng(1)
    game = make_game(6, 1.0, rng)
    if what == "nan observation":
        game.observations[2, 1] = np.nan
    elif what == "huge reward":
        game.rewards[3] = 1e7
    elif what == "negative policy":
        game.policies[1] = [-0.5, 1.5]
    elif what == "policy sum":
        game.policies[4] = [0.2, 0.2]
    elif what == "action out of range":
        game.actions[0] = 2
    elif what == "infinite root value":
        game.root_values[5] = np.inf
    elif what == "huge bootstrap":
        game.terminated, game.bootstrap_value = False, 1e9
    message = encode_game(game, "k")
    if what == "wrong dtype":
        message.rewards.dtype = "float64"
    elif what == "short bytes":
        message.policies.data = message.policies.data[:-4]
    elif what == "no key":
        message.game_key = ""
    return message


@pytest.mark.parametrize("what", ["nan observation", "huge reward", "negative policy", "policy sum",
                                  "action out of range", "infinite root value", "huge bootstrap",
                                  "wrong dtype", "short bytes", "no key"])
def test_a_bad_game_gets_the_checked_paths_error(what: str) -> None:
    with pytest.raises((WireError, GameRejected)) as want:
        _checked(_spoiled(what))
    with pytest.raises(type(want.value)) as got:
        intake_game(_spoiled(what), 4, 2, LIMITS, 50, 0.997)
    assert str(got.value) == str(want.value)
