"""A pushed game from its wire message to what the replay stores: the cheap path for the common
case, the checked path (codec + game_validation) for everything else.

The replay takes each game through decoding (`codec.decode_game`), the value checks
(`game_validation.check_game`), its n-step targets and initial priorities, and the index's own
`GameRecord.validate`: about 40 numpy calls and four passes over the arrays, a third of the
replay's CPU per game (py-spy, issue 32). Here a well-formed game is read as views of the
request's bytes after a few comparisons of dtypes, shapes and byte counts, and every value check
(finite, magnitudes, policies that are distributions, actions in range) is one compiled pass
that releases the GIL. Anything the fast path does not accept goes through the checked path,
which raises the same errors with the same texts as before (or accepts the game: the fast path
only ever sends more games there, never accepts one the checked path would refuse)."""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numba as nb
import numpy as np

from muzero_core.game import GameRecord
from muzero_core.targets import targets_and_priorities
from services.replay.game_validation import (
    MAX_ABS_OBSERVATION,
    MAX_ABS_VALUE,
    POLICY_SUM_TOLERANCE,
    GameLimits,
    check_game,
    check_game_message,
    checked_priorities,
)
from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_game

_LITTLE = sys.byteorder == "little"  # views of the wire's little-endian bytes need no swap
_F32_MAX = float(np.finfo(np.float32).max)


@dataclass(frozen=True)
class IntakeGame:
    """A game ready for Redis and the index: its priorities set, its value targets computed
    once (the index would compute them again otherwise)."""
    game: GameRecord
    value_targets: np.ndarray  # z_t, t = 0..T, float32


@nb.njit(cache=True, nogil=True)
def _values_ok(observations: np.ndarray, actions: np.ndarray, rewards: np.ndarray,
               policies: np.ndarray, root_values: np.ndarray, bootstrap_value: float,
               action_count: int, max_observation: float, max_value: float,
               tolerance: float) -> bool:
    """Every check of decode_game's values and check_game, in one pass (NaN fails every
    comparison, so `not abs(x) <= bound` catches it with infinity)."""
    for i in range(observations.shape[0]):
        for j in range(observations.shape[1]):
            if not abs(observations[i, j]) <= max_observation:
                return False
    for t in range(actions.shape[0]):
        if actions[t] < 0 or actions[t] >= action_count:
            return False
        if not abs(rewards[t]) <= max_value or not abs(root_values[t]) <= max_value:
            return False
        total = 0.0
        for a in range(policies.shape[1]):
            p = policies[t, a]
            if not (p >= 0.0 and p <= 1.0 + tolerance):  # finite and a probability
                return False
            total += np.float64(p)
        if abs(total - 1.0) > tolerance:
            return False
    return abs(bootstrap_value) <= max_value


def _view(tensor: pb.Tensor, dtype: str, shape: tuple[int, ...], itemsize: int) -> np.ndarray | None:
    """The tensor's bytes as a read-only array if dtype and shape are exactly these, else None."""
    if tensor.dtype != dtype or tuple(tensor.shape) != shape:
        return None
    data = tensor.data  # read once: each read of a bytes field makes a new bytes object
    count = 1
    for d in shape:
        count *= d
    if len(data) != count * itemsize:
        return None
    return np.frombuffer(data, dtype=dtype).reshape(shape)


def _fast(message: pb.Game, observation_dim: int, action_count: int,
          limits: GameLimits) -> GameRecord | None:
    if not _LITTLE or not message.game_key:
        return None
    obs_shape = tuple(message.observations.shape)
    if len(obs_shape) != 2 or obs_shape[1] != observation_dim:
        return None
    t = obs_shape[0] - 1
    if not 1 <= t <= limits.max_steps:
        return None
    observations = _view(message.observations, "float32", obs_shape, 4)
    actions = _view(message.actions, "int64", (t,), 8)
    rewards = _view(message.rewards, "float32", (t,), 4)
    policies = _view(message.policies, "float32", (t, action_count), 4)
    root_values = _view(message.root_values, "float32", (t,), 4)
    if observations is None or actions is None or rewards is None or policies is None or root_values is None:
        return None
    bootstrap = float(message.bootstrap_value)
    if not _values_ok(observations, actions, rewards, policies, root_values, bootstrap, action_count,
                      MAX_ABS_OBSERVATION, MAX_ABS_VALUE, POLICY_SUM_TOLERANCE):
        return None
    return GameRecord(observations=observations, actions=actions, rewards=rewards, policies=policies,
                      root_values=root_values, terminated=message.terminated,
                      bootstrap_value=bootstrap, training_step=int(message.training_step))


def intake_game(message: pb.Game, observation_dim: int, action_count: int, limits: GameLimits,
                td_steps: int, discount: float) -> IntakeGame:
    """The game a message holds, checked, with its priorities and value targets. Raises WireError
    or GameRejected (texts as codec.decode_game and game_validation name them)."""
    check_game_message(message, limits)  # key sizes: cheap, and before anything is decoded
    game = _fast(message, observation_dim, action_count, limits)
    if game is None:  # something is unusual: the checked path says what (or accepts it)
        game = decode_game(message, observation_dim, action_count)
        check_game(game, limits)
    z, priorities = targets_and_priorities(game.rewards, game.root_values, game.bootstrap_value,
                                           td_steps, discount)
    if not np.isfinite(priorities).all() or np.abs(priorities).max() > _F32_MAX:
        priorities = checked_priorities(game, td_steps, discount)  # raises with the field named
    # stored with the game, so that a rebuilt index samples as this one does
    game.priorities = priorities
    return IntakeGame(game, z)


def warm_up(observation_dim: int, action_count: int) -> None:
    """Compile (or load from numba's cache) the checks now, not inside the first AddGames: with
    read-only arrays, as views of a request's bytes are."""
    def view(shape: tuple[int, ...], dtype: str) -> np.ndarray:
        return np.frombuffer(np.zeros(shape, dtype).tobytes(), dtype).reshape(shape)
    policies = np.frombuffer(np.full((1, action_count), 1.0 / action_count, np.float32).tobytes(),
                             np.float32).reshape(1, action_count)
    _values_ok(view((2, observation_dim), "float32"), view((1,), "int64"), view((1,), "float32"),
               policies, view((1,), "float32"), 0.0, action_count, MAX_ABS_OBSERVATION, MAX_ABS_VALUE,
               POLICY_SUM_TOLERANCE)
