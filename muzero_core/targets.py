"""The n-step value targets and initial priorities, in compiled code: the replay's per-game hot path.

z_t = sum_{i<n} discount^i u_{t+i} + discount^n nu_{t+n} with n = min(td_steps, T - t): rewards
past the end are 0 and nu_T is the bootstrap value (0 for a terminated game), so z_T = nu_T.
The initial priority of position t is |nu_t - z_t|.

The tests hold a readable numpy version (tests/reference_maths.py); this one gives the same values
bit for bit: the kernel adds the same float64 terms in the same order and rounds to float32 once
at the end, with the discount's powers taken from the same pow calls (Python's
float power for the reward terms, numpy's array power for the bootstrap term, as the reference
does). That is why there is no fastmath here: reassociating the sum would change the last bit.
The numpy version costs ~50 numpy calls per game at td_steps=50 (a fifth of the replay's CPU);
this is one call doing T * td_steps multiply-adds."""

from __future__ import annotations

import functools

import numba as nb
import numpy as np

from muzero_core.game import GameRecord


@functools.lru_cache(maxsize=16)
def _powers(td_steps: int, discount: float) -> tuple[np.ndarray, np.ndarray]:
    """discount^i for the reward terms (Python pow, as the reference's loop) and for the
    bootstrap term (numpy's power on an int array, as the reference's `discount ** horizon`:
    numpy may use a SIMD pow whose last bit differs from libm's)."""
    rewards = np.array([discount ** i for i in range(td_steps + 1)], np.float64)
    bootstrap = np.asarray(discount ** np.arange(td_steps + 1), np.float64)
    rewards.flags.writeable = bootstrap.flags.writeable = False  # shared by every call
    return rewards, bootstrap


@nb.njit(cache=True, nogil=True)
def _targets_kernel(rewards: np.ndarray, root_values: np.ndarray, bootstrap_value: float,
                    td_steps: int, reward_powers: np.ndarray, bootstrap_powers: np.ndarray,
                    z_out: np.ndarray, priority_out: np.ndarray) -> None:
    t_len = rewards.shape[0]
    for t in range(t_len + 1):
        horizon = min(td_steps, t_len - t)  # cut at the end of the game, where it bootstraps
        z = 0.0
        for i in range(horizon):
            z += reward_powers[i] * rewards[t + i]
        tail = root_values[t + horizon] if t + horizon < t_len else bootstrap_value
        z += bootstrap_powers[horizon] * tail
        z_out[t] = np.float32(z)
        if t < t_len:
            # in float64 then rounded once: the float32 difference, correctly rounded, whether
            # root_values came as float32 or float64 (as the reference's numpy promotion gives)
            priority_out[t] = np.float32(abs(root_values[t] - np.float64(z_out[t])))


def targets_and_priorities(rewards: np.ndarray, root_values: np.ndarray, bootstrap_value: float,
                           td_steps: int, discount: float) -> tuple[np.ndarray, np.ndarray]:
    """(z_t for t = 0..T, |nu_t - z_t| for t < T), float32."""
    # float64 copies (exact from float32): one compiled signature whatever the caller holds
    r = np.ascontiguousarray(rewards, np.float64)
    v = np.ascontiguousarray(root_values, np.float64)
    if r.ndim != 1 or v.shape != r.shape:
        raise ValueError(f"rewards {r.shape} and root_values {v.shape} must be one value per step")
    reward_powers, bootstrap_powers = _powers(int(td_steps), float(discount))
    z = np.empty(len(r) + 1, np.float32)
    priorities = np.empty(len(r), np.float32)
    _targets_kernel(r, v, float(bootstrap_value), int(td_steps), reward_powers, bootstrap_powers,
                    z, priorities)
    return z, priorities


def n_step_targets(rewards: np.ndarray, root_values: np.ndarray, bootstrap_value: float,
                   td_steps: int, discount: float) -> np.ndarray:
    """z_t for t = 0..T, float32."""
    return targets_and_priorities(rewards, root_values, bootstrap_value, td_steps, discount)[0]


def initial_priorities(game: GameRecord, td_steps: int, discount: float) -> np.ndarray:
    """|nu_t - z_t|, float32."""
    return targets_and_priorities(game.rewards, game.root_values, game.bootstrap_value, td_steps,
                                  discount)[1]
