"""The K-step training windows of a batch gathered in one compiled pass (replay_buffer's hot path).

`ReplayBuffer._windows` in numpy is ~20 fancy-indexing calls per batch, half of a SampleBatch's
CPU in the replay service (py-spy, issue 32). This kernel writes the same arrays with the same
arithmetic (a masked value is the stored value times 0 or 1 in float32, as numpy's
`x * mask`), so its batches equal the numpy code's bit for bit (tests/test_batch_windows.py);
it releases the GIL, so that ingest threads run beside it."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True)
def gather_windows(rows: np.ndarray, final_rows: np.ndarray, obs: np.ndarray, action: np.ndarray,
                   reward: np.ndarray, value_target: np.ndarray, policy: np.ndarray,
                   terminated: np.ndarray, unroll_steps: int, observations: np.ndarray,
                   actions: np.ndarray, target_rewards: np.ndarray, target_values: np.ndarray,
                   target_policies: np.ndarray, mask: np.ndarray, policy_mask: np.ndarray,
                   target_mask: np.ndarray) -> None:
    """rows and final_rows are array rows (not ids); outputs [B, K+1(, ...)] are overwritten."""
    k_len = unroll_steps
    obs_dim = obs.shape[1]
    action_count = policy.shape[1]
    uniform = np.float32(1.0 / action_count)
    for b in range(rows.shape[0]):
        row = rows[b]
        final = final_rows[b]
        ended = terminated[row]
        for k in range(k_len + 1):
            index = row + k
            inside = index <= final
            m = np.float32(1.0) if inside else np.float32(0.0)
            c = index if inside else final  # never wraps into another game
            for j in range(obs_dim):
                observations[b, k, j] = obs[c, j] * m
            target_values[b, k] = value_target[c] * m
            mask[b, k] = m
            has_policy = index < final
            policy_mask[b, k] = np.float32(1.0) if has_policy else np.float32(0.0)
            for a in range(action_count):
                target_policies[b, k, a] = policy[c, a] if has_policy else uniform
            target_mask[b, k] = np.float32(1.0) if (inside or ended) else np.float32(0.0)
            if k == 0:
                target_rewards[b, 0] = np.float32(0.0)
            else:
                previous = index - 1  # clipped[:, k - 1], masked by mask[:, k]
                target_rewards[b, k] = reward[previous if previous <= final else final] * m
            if k < k_len:
                actions[b, k] = action[index if index <= final - 1 else final - 1]


def windows_arrays(rows: np.ndarray, final_rows: np.ndarray, obs: np.ndarray, action: np.ndarray,
                   reward: np.ndarray, value_target: np.ndarray, policy: np.ndarray,
                   terminated: np.ndarray, unroll_steps: int) -> tuple[np.ndarray, ...]:
    """(observations, actions, target_rewards, target_values, target_policies, mask, policy_mask,
    target_mask) of the windows starting at array rows `rows`."""
    b, k1 = len(rows), unroll_steps + 1
    out = (np.empty((b, k1, obs.shape[1]), np.float32), np.empty((b, unroll_steps), action.dtype),
           np.empty((b, k1), np.float32), np.empty((b, k1), np.float32),
           np.empty((b, k1, policy.shape[1]), np.float32), np.empty((b, k1), np.float32),
           np.empty((b, k1), np.float32), np.empty((b, k1), np.float32))
    gather_windows(np.ascontiguousarray(rows, np.int64), np.ascontiguousarray(final_rows, np.int64),
                   obs, action, reward, value_target, policy, terminated, unroll_steps, *out)
    return out


def warm_up(observation_dim: int, action_count: int) -> None:
    """Compile (or load from numba's cache) the kernel for a buffer's array types now."""
    rows = 2
    windows_arrays(np.zeros(1, np.int64), np.ones(1, np.int64), np.zeros((rows, observation_dim), np.float32),
                   np.zeros(rows, np.int64), np.zeros(rows, np.float32), np.zeros(rows, np.float32),
                   np.zeros((rows, action_count), np.float32), np.zeros(rows, bool), 1)
