"""Sense checks on games, reanalysis targets and batches where they enter replay or the learner.

The codec checks structure (dtypes, shapes, byte counts, NaN); this module checks that the values
are ones the learner can train on: magnitudes (so that n-step targets, priorities and the loss
stay finite in float32), policies that are distributions, lengths within the environment's time
limit and key sizes. A game that passes cannot overflow anything downstream. Self-play never
calls these: they run where data crosses a trust boundary."""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from muzero_core.config import MuZeroConfig
from muzero_core.game import GameRecord
from muzero_core.replay_buffer import Batch
from muzero_core.targets import initial_priorities  # compiled: the replay computes it per game
from services.wire import muzero_pb2 as pb

# Far beyond any environment's observations and returns, far inside float32: a learner trains on
# games at these bounds with a finite loss (tests/test_poison.py checks it), and n-step returns of
# td_steps such rewards stay below 1e10.
MAX_ABS_OBSERVATION = 1e6
MAX_ABS_VALUE = 1e6  # rewards, search values, bootstrap values
POLICY_SUM_TOLERANCE = 1e-3  # float32 visit-count distributions sum to 1 within ~1e-6
MAX_KEY_BYTES = 128  # actors send 32-character uuids
MAX_ACTOR_ID_BYTES = 256
NO_TIME_LIMIT_STEPS = 100_000  # an environment without a time limit of its own


class GameRejected(ValueError):
    """A game or its targets hold values the learner cannot train on; the text names the field."""


@dataclass(frozen=True)
class GameLimits:
    max_steps: int  # the longest game accepted: the time limit plus slack

    @classmethod
    def from_config(cls, config: MuZeroConfig) -> GameLimits:
        """max_episode_steps (or the environment's registered time limit) plus 10 %: games end
        at the time limit, so anything much longer did not come from this environment."""
        limit = config.max_episode_steps or _registered_time_limit(config.env_id) or NO_TIME_LIMIT_STEPS
        return cls(max_steps=limit + limit // 10 + 1)


def _registered_time_limit(env_id: str) -> int | None:
    try:
        return gym.spec(env_id).max_episode_steps
    except gym.error.Error:
        return None


def check_game_message(message: pb.Game, limits: GameLimits) -> None:
    """What can be checked before the arrays are decoded: key sizes and the declared length."""
    key_bytes = len(message.game_key.encode())
    if key_bytes > MAX_KEY_BYTES:
        raise GameRejected(f"game_key: {key_bytes} bytes, the limit is {MAX_KEY_BYTES}")
    actor_bytes = len(message.actor_id.encode())
    if actor_bytes > MAX_ACTOR_ID_BYTES:
        raise GameRejected(f"actor_id: {actor_bytes} bytes, the limit is {MAX_ACTOR_ID_BYTES}")
    shape = message.observations.shape
    if shape and shape[0] - 1 > limits.max_steps:
        raise GameRejected(f"observations: {shape[0] - 1} steps, more than the {limits.max_steps} "
                           "this environment's time limit allows")


def _bounded(field: str, values: np.ndarray | float, bound: float) -> None:
    largest = float(np.max(np.abs(values))) if np.size(values) else 0.0
    if not math.isfinite(largest):
        raise GameRejected(f"{field}: contains NaN or infinity")
    if largest > bound:
        raise GameRejected(f"{field}: |value| up to {largest:.3g}, the limit is {bound:.0e}")


def check_policies(field: str, policies: np.ndarray) -> None:
    if (policies < 0).any():
        raise GameRejected(f"{field}: negative probabilities")
    sums = policies.sum(axis=-1, dtype=np.float64).reshape(-1)  # one per row, in C order
    worst = int(np.argmax(np.abs(sums - 1)))
    if abs(sums[worst] - 1) > POLICY_SUM_TOLERANCE:
        raise GameRejected(f"{field}: row {worst} sums to {sums[worst]:.6g}, not 1")


def check_targets(policies: np.ndarray, root_values: np.ndarray, bootstrap_value: float) -> None:
    """Reanalysis results, as for a game's own."""
    check_policies("policies", policies)
    _bounded("root_values", root_values, MAX_ABS_VALUE)
    _bounded("bootstrap_value", bootstrap_value, MAX_ABS_VALUE)


def check_game(game: GameRecord, limits: GameLimits) -> None:
    """A decoded game's values; its priorities (when set) must be finite too."""
    if game.length > limits.max_steps:
        raise GameRejected(f"actions: {game.length} steps, more than the {limits.max_steps} allowed")
    _bounded("observations", game.observations, MAX_ABS_OBSERVATION)
    _bounded("rewards", game.rewards, MAX_ABS_VALUE)
    check_targets(game.policies, game.root_values, game.bootstrap_value)
    if game.priorities is not None:
        _bounded("priorities", game.priorities, np.finfo(np.float32).max)


def checked_priorities(game: GameRecord, td_steps: int, discount: float) -> np.ndarray:
    """The game's initial priorities, which the bounds above keep finite."""
    priorities = initial_priorities(game, td_steps, discount)
    _bounded("priorities", priorities, np.finfo(np.float32).max)
    return priorities


MAX_ABS_TARGET = 1e12  # n-step targets: sums of up to td_steps + 1 values of MAX_ABS_VALUE
MAX_TARGET_STEP = 1 << 53  # training steps: exact as the float the target age is computed in
WEIGHT_TOLERANCE = 1e-5  # importance weights are scaled so that the largest is 1


def _within(field: str, values: np.ndarray, low: float, high: float) -> None:
    """Every value in [low, high] (NaN is outside any range)."""
    if values.size and not (np.all(values >= low) and np.all(values <= high)):
        bad = values[~((values >= low) & (values <= high))].reshape(-1)[0]
        raise GameRejected(f"{field}: {bad!r} is outside [{low:g}, {high:g}]")


def _flags(field: str, values: np.ndarray) -> None:
    if values.size and not np.all((values == 0) | (values == 1)):
        raise GameRejected(f"{field}: values must be 0 or 1")


def check_batch(batch: Batch, action_count: int | None = None) -> None:
    """A batch from replay, before the learner trains on it: the codec has checked dtypes, shapes
    and finiteness (`decode_batch`); here every field's values. `action_count`: the actions'
    range (None: only non-negative)."""
    _bounded("observations", batch.observations, MAX_ABS_OBSERVATION)
    _bounded("bootstrap_observations", batch.bootstrap_observations, MAX_ABS_OBSERVATION)
    for name in ("target_rewards", "target_values"):
        _bounded(name, getattr(batch, name), MAX_ABS_TARGET)
    # discount^h, 0 where nothing follows: anything above 1 multiplies the bootstrapped value
    _within("bootstrap_discounts", batch.bootstrap_discounts, 0.0, 1.0)
    _within("weights", batch.weights, 0.0, 1.0 + WEIGHT_TOLERANCE)
    _within("actions", batch.actions, 0, (action_count - 1) if action_count else np.iinfo(np.int64).max)
    _within("position_ids", batch.position_ids, 0, np.iinfo(np.int64).max)
    _within("target_steps", batch.target_steps, 0, MAX_TARGET_STEP)
    for name in ("mask", "policy_mask", "target_mask"):
        _flags(name, getattr(batch, name))
    # a window's observations exist up to its end and no further; a search policy only before it
    if (batch.policy_mask > batch.mask).any():
        raise GameRejected("policy_mask: set where mask is not (a policy past the end of a game)")
    if (batch.mask > batch.target_mask).any():
        raise GameRejected("target_mask: not set where mask is (a target left out inside a game)")
    if batch.mask.size and not batch.mask[:, 0].all():
        raise GameRejected("mask: a window's first observation must exist")
    check_policies("target_policies", batch.target_policies)
