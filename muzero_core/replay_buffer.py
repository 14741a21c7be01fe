"""In-memory prioritised replay of whole games, and the K-step training windows drawn from it.

Games are stored back to back in flat arrays, one row per observation (T + 1 rows for a game of
T steps), so a batch is a handful of fancy-indexing operations. Eviction is first-in first-out
(the oldest games, while there are more than `replay_buffer_size` games or, with
`replay_max_positions`, more positions: see `over_window`), so the live rows are always one
contiguous range; every row has an id that never changes, which is what priority and target
updates refer to.

Sampling is by position: P(i) = p_i^alpha / sum_j p_j^alpha over every position that has an
action, with importance weights (N P(i))^-beta normalised by the batch maximum.

Past the end of a game, a window's observations are masked (there are none); its reward and value
targets are trained as 0 after a termination (MuZero's absorbing state: nothing follows it) and
masked after a truncation (the time limit says nothing about what would have come next).

Reanalysis picks the game whose refresh lowers the age of sampled targets most: its targets' age
times the games it will still live before first-in first-out eviction (see `pick_for_reanalysis`)."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Collection
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from muzero_core.batch_windows import windows_arrays  # compiled gather of the windows
from muzero_core.game import GameRecord
from muzero_core.targets import n_step_targets, targets_and_priorities

PRIORITY_EPS = 1e-6


class Batch(NamedTuple):
    observations: np.ndarray  # [B, K+1, O]: o_{t..t+K}, zeros past the end
    actions: np.ndarray  # [B, K]: a_{t..t+K-1}
    target_rewards: np.ndarray  # [B, K+1]: u_{t+k-1} at k >= 1; column 0 unused
    target_values: np.ndarray  # [B, K+1]: z_{t+k}
    target_policies: np.ndarray  # [B, K+1, A]: pi_{t+k}
    mask: np.ndarray  # [B, K+1]: 1 where o_{t+k} exists (t+k <= T)
    policy_mask: np.ndarray  # [B, K+1]: 1 where a search policy exists (t+k < T)
    weights: np.ndarray  # [B]: importance weights
    position_ids: np.ndarray  # [B]: ids for `update_priorities`
    target_mask: np.ndarray  # [B, K+1]: 1 where reward and value targets are trained: t+k <= T,
    # or anywhere in a terminated game (0 past its end)
    target_steps: np.ndarray  # [B] int64: training step of the weights that made each sample's targets
    # With a target network (`target_network_interval`), target_values hold only the n-step
    # rewards and the learner adds bootstrap_discounts * v(bootstrap_observations) itself;
    # without one both are empty ([B, 0, O] and [B, 0]) and target_values are whole.
    bootstrap_observations: np.ndarray  # [B, K+1, O]: o_{t+k+h}, h = min(n, T - t - k)
    bootstrap_discounts: np.ndarray  # [B, K+1]: discount^h, 0 where nothing follows (terminated)


def over_window(games: int, positions: int, max_games: int, max_positions: int) -> bool:
    """Whether the oldest game goes: more than `max_games` games, or more than `max_positions`
    positions (0: no cap), but never the last one, so that a game longer than the cap is stored
    alone (its length is bounded by the time limit, so memory is too). The Redis store's ADD_GAME
    script applies the same rule, so `muzero train` and the services keep the same games."""
    if games <= 1:
        return False
    return games > max_games or 0 < max_positions < positions


def window_games(max_games: int, max_positions: int, games: int, positions: int) -> float:
    """How many games the window holds: `max_games`, or fewer where the position cap binds first,
    estimated at the stored games' mean length."""
    if max_positions <= 0 or positions <= 0:
        return float(max_games)
    return min(float(max_games), max_positions * games / positions)


def importance_weights(priorities: np.ndarray, total: float, positions: int, beta: float) -> np.ndarray:
    """(N P(j))^-beta with P(j) = priority_j / total over N positions, scaled so that the largest
    is 1: the one computation for a single buffer and for a batch drawn across replay shards
    (services/shards/replay_shards.py passes the totals of all shards)."""
    weights = (positions * (np.asarray(priorities, np.float64) / total)) ** (-beta)
    return (weights / weights.max()).astype(np.float32)

@dataclass
class GameEntry:
    first_id: int  # row id of o_0
    length: int  # T
    terminated: bool
    bootstrap_value: float
    training_step: int


class ReplayBuffer:
    def __init__(self, observation_dim: int, action_count: int, max_games: int, unroll_steps: int,
                 td_steps: int, discount: float, alpha: float, beta: float,
                 initial_capacity: int = 4096, max_positions: int = 0,
                 fresh_bootstrap: bool = False) -> None:
        self.observation_dim = observation_dim
        self.action_count = action_count
        self.max_games = max_games
        self.max_positions = max_positions  # 0: no cap beyond max_games
        self.unroll_steps = unroll_steps
        self.td_steps = td_steps
        self.discount = discount
        self.alpha = alpha
        self.beta = beta
        # batches leave the bootstrap to the learner's target network (see Batch)
        self.fresh_bootstrap = fresh_bootstrap
        self.games: OrderedDict[int, GameEntry] = OrderedDict()  # oldest first
        self.next_game_id = 0
        self.base_id = 0  # row id stored at array row 0
        self.head_id = 0  # first live row id
        self.tail_id = 0  # one past the last live row id
        self.num_positions = 0  # rows with an action
        self._cumsum: np.ndarray | None = None
        self._first_ids: np.ndarray | None = None
        self._allocate(initial_capacity)

    @classmethod
    def from_config(cls, config, observation_dim: int, action_count: int) -> ReplayBuffer:
        return cls(observation_dim, action_count, config.replay_buffer_size, config.unroll_steps,
                   config.td_steps, config.discount, config.priority_alpha, config.priority_beta,
                   max_positions=config.replay_max_positions,
                   fresh_bootstrap=config.target_network_interval > 0)

    # storage -------------------------------------------------------------------------------
    def _allocate(self, capacity: int) -> None:
        self.obs = np.zeros((capacity, self.observation_dim), np.float32)
        self.action = np.zeros(capacity, np.int64)
        self.reward = np.zeros(capacity, np.float32)
        self.policy = np.zeros((capacity, self.action_count), np.float32)
        self.root_value = np.zeros(capacity, np.float32)
        self.value_target = np.zeros(capacity, np.float32)
        self.priority = np.zeros(capacity, np.float64)  # p^alpha; 0 on final rows
        self.final_row = np.zeros(capacity, np.int64)  # row id of the game's o_T
        self.terminated = np.zeros(capacity, bool)  # the row's game ended by termination
        self.target_step = np.zeros(capacity, np.int64)  # training step its targets come from

    def _arrays(self) -> list[np.ndarray]:
        return [self.obs, self.action, self.reward, self.policy, self.root_value,
                self.value_target, self.priority, self.final_row, self.terminated, self.target_step]

    def _make_room(self, rows: int) -> None:
        capacity = len(self.action)
        live = self.tail_id - self.head_id
        if self.tail_id - self.base_id + rows <= capacity:
            return
        start = self.head_id - self.base_id
        old = self._arrays()
        if live + rows > capacity // 2:  # grow, so that compaction stays amortised O(1)
            self._allocate(max(2 * capacity, 2 * (live + rows)))
        for src, dst in zip(old, self._arrays()):
            dst[:live] = src[start:start + live]
        self.base_id = self.head_id

    @property
    def num_games(self) -> int:
        return len(self.games)

    def add_game(self, game: GameRecord, game_id: int | None = None, *,
                 value_targets: np.ndarray | None = None, validated: bool = False) -> int:
        """Store a game (under `game_id` if given: ids must grow) and evict the oldest beyond
        max_games or max_positions (see `over_window`). The replay service, which has checked
        the game and computed its targets already (services/replay/game_intake.py), passes them as
        `value_targets` (z_0..z_T, those `targets_and_priorities` gives) with validated=True,
        so that neither is done twice per game."""
        if not validated:
            game.validate(self.observation_dim, self.action_count)
        if game_id is None:
            game_id = self.next_game_id
        elif game_id < self.next_game_id:
            raise ValueError(f"game id {game_id} is not newer than the stored ones")
        t_len = game.length
        rows = t_len + 1
        self._make_room(rows)
        first_id = self.tail_id
        s = slice(first_id - self.base_id, first_id - self.base_id + rows)
        self.obs[s] = game.observations
        self.action[s][:t_len] = game.actions
        self.action[s][t_len] = 0
        self.reward[s][:t_len] = game.rewards
        self.reward[s][t_len] = 0.0
        self.policy[s][:t_len] = game.policies
        self.policy[s][t_len] = 1.0 / self.action_count
        self.root_value[s][:t_len] = game.root_values
        self.root_value[s][t_len] = game.bootstrap_value
        if value_targets is None or game.priorities is None:
            z, initial = targets_and_priorities(game.rewards, game.root_values, game.bootstrap_value,
                                                self.td_steps, self.discount)
        else:
            z, initial = value_targets, game.priorities
        if z.shape != (rows,):
            raise ValueError(f"value targets: expected shape {(rows,)}, got {z.shape}")
        self.value_target[s] = z
        raw = game.priorities if game.priorities is not None else initial
        self.priority[s][:t_len] = (np.asarray(raw, np.float64) + PRIORITY_EPS) ** self.alpha
        self.priority[s][t_len] = 0.0
        self.final_row[s] = first_id + t_len
        self.terminated[s] = game.terminated
        self.target_step[s] = game.training_step
        self.tail_id += rows
        self.num_positions += t_len
        self.next_game_id = game_id + 1
        self.games[game_id] = GameEntry(first_id, t_len, game.terminated, game.bootstrap_value,
                                        game.training_step)
        while over_window(len(self.games), self.num_positions, self.max_games, self.max_positions):
            self.evict_oldest()
        self._cumsum = None
        self._first_ids = None
        return game_id

    def evict_oldest(self) -> int:
        game_id, entry = self.games.popitem(last=False)
        self.num_positions -= entry.length
        self.head_id = entry.first_id + entry.length + 1
        self._cumsum = None
        self._first_ids = None
        return game_id

    def evict(self, game_ids: list[int]) -> None:
        """Evict these games, which must be the oldest ones (eviction is first in, first out)."""
        for game_id in game_ids:
            if game_id not in self.games:
                continue
            oldest = next(iter(self.games))
            if oldest != game_id:
                raise ValueError(f"game {game_id} is not the oldest stored game ({oldest})")
            self.evict_oldest()

    def locate(self, position_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(game id, t) of each stored position id."""
        if self._first_ids is None:
            self._first_ids = np.fromiter((e.first_id for e in self.games.values()), np.int64,
                                          len(self.games))
            self._game_ids = np.fromiter(self.games.keys(), np.int64, len(self.games))
        index = np.searchsorted(self._first_ids, position_ids, side="right") - 1
        return self._game_ids[index], position_ids - self._first_ids[index]

    # sampling -----------------------------------------------------------------------------
    def _live(self) -> slice:
        return slice(self.head_id - self.base_id, self.tail_id - self.base_id)

    def sample_batch(self, batch_size: int, rng: np.random.Generator) -> Batch:
        if self.num_positions == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        live = self._live()
        if self._cumsum is None:
            self._cumsum = np.cumsum(self.priority[live])
        total = self._cumsum[-1]
        picks = np.searchsorted(self._cumsum, rng.random(batch_size) * total, side="right")
        picks = np.minimum(picks, len(self._cumsum) - 1)
        rows = picks + live.start
        return self._windows(rows, importance_weights(self.priority[rows], total, self.num_positions,
                                                      self.beta))

    def priority_total(self) -> float:
        """The sum of priority^alpha over the stored positions: what sampling is proportional to."""
        if self.num_positions == 0:
            return 0.0
        if self._cumsum is None:
            self._cumsum = np.cumsum(self.priority[self._live()])
        return float(self._cumsum[-1])

    def priorities_of(self, position_ids: np.ndarray) -> np.ndarray:
        """priority^alpha of stored positions (as sampling sees them)."""
        return self.priority[np.asarray(position_ids, np.int64) - self.base_id].copy()

    def batch_at(self, position_ids: np.ndarray) -> Batch:
        """The training windows starting at the given positions, with unit weights."""
        ids = np.asarray(position_ids, np.int64)
        if ((ids < self.head_id) | (ids >= self.tail_id)).any():
            raise KeyError("some position ids are not stored")
        rows = ids - self.base_id
        if (rows == self.final_row[rows] - self.base_id).any():
            raise KeyError("a game's final observation has no action to unroll from")
        return self._windows(rows, np.ones(len(rows), np.float32))

    def game_position_ids(self, game_id: int) -> np.ndarray:
        entry = self.games[game_id]
        return np.arange(entry.first_id, entry.first_id + entry.length)

    def _windows(self, rows: np.ndarray, weights: np.ndarray) -> Batch:
        k = self.unroll_steps
        final_rows = self.final_row[rows] - self.base_id
        # one compiled pass (batch_windows.py), the numpy reference's values bit for bit
        (observations, actions, target_rewards, target_values, target_policies, mask, policy_mask,
         target_mask) = windows_arrays(rows, final_rows, self.obs, self.action, self.reward,
                                       self.value_target, self.policy, self.terminated, k)
        if self.fresh_bootstrap:
            final = final_rows[:, None]
            index = rows[:, None] + np.arange(k + 1)
            inside = index <= final
            target_values, bootstrap_obs, bootstrap_discounts = self._reward_part(
                np.minimum(index, final), final, inside)
        else:
            bootstrap_obs = np.zeros((len(rows), 0, self.observation_dim), np.float32)
            bootstrap_discounts = np.zeros((len(rows), 0), np.float32)
        return Batch(observations, actions, target_rewards, target_values, target_policies, mask,
                     policy_mask, weights, rows + self.base_id, target_mask, self.target_step[rows].copy(),
                     bootstrap_obs, bootstrap_discounts)

    def _windows_reference(self, rows: np.ndarray, weights: np.ndarray) -> Batch:
        """The numpy formulation `_windows` compiles (kept as the readable reference; the tests
        compare the two)."""
        k = self.unroll_steps
        final = (self.final_row[rows] - self.base_id)[:, None]
        index = rows[:, None] + np.arange(k + 1)
        mask = index <= final
        policy_mask = index < final
        clipped = np.minimum(index, final)  # never wraps into another game
        observations = self.obs[clipped] * mask[..., None]
        actions = self.action[np.minimum(index[:, :k], final - 1)]
        target_rewards = np.zeros((len(rows), k + 1), np.float32)
        target_rewards[:, 1:] = self.reward[clipped[:, :k]] * mask[:, 1:]
        target_values = self.value_target[clipped] * mask  # z_T = 0 for a terminated game
        target_policies = np.where(policy_mask[..., None], self.policy[clipped],
                                   np.float32(1.0 / self.action_count))
        target_mask = mask | self.terminated[rows][:, None]
        if self.fresh_bootstrap:
            target_values, bootstrap_obs, bootstrap_discounts = self._reward_part(clipped, final, mask)
        else:
            bootstrap_obs = np.zeros((len(rows), 0, self.observation_dim), np.float32)
            bootstrap_discounts = np.zeros((len(rows), 0), np.float32)
        return Batch(observations.astype(np.float32), actions, target_rewards,
                     target_values.astype(np.float32), target_policies.astype(np.float32),
                     mask.astype(np.float32), policy_mask.astype(np.float32), weights,
                     rows + self.base_id, target_mask.astype(np.float32), self.target_step[rows].copy(),
                     bootstrap_obs, bootstrap_discounts)

    def _reward_part(self, clipped: np.ndarray, final: np.ndarray,
                     mask: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The n-step targets without their bootstrap: the stored target z_{t+k} less
        discount^h times the stored value it bootstrapped from (the discounted rewards of
        u_{t+k}..u_{t+k+h-1}, summed once when the game was added or refreshed), the observation
        o_{t+k+h} to bootstrap from instead, and discount^h (0 past a termination, and where the
        window is past the end of the game)."""
        horizon = np.minimum(self.td_steps, final - clipped)  # [B, K+1]: rewards left before the cut
        boot_rows = clipped + horizon
        ends_terminated = (boot_rows == final) & self.terminated[clipped]
        powers = self.discount ** horizon.astype(np.float64)
        discounts = np.where(ends_terminated | ~mask, 0.0, powers)
        # the row the targets kernel bootstrapped from holds that value (o_T's: the game's own)
        rewards = self.value_target[clipped] - powers * self.root_value[boot_rows]
        return ((rewards * mask).astype(np.float32), self.obs[boot_rows],
                discounts.astype(np.float32))

    def update_priorities(self, position_ids: np.ndarray, raw_priorities: np.ndarray) -> None:
        """Set |error| priorities for rows still stored; evicted rows are skipped."""
        ids = np.asarray(position_ids, np.int64)
        raw = np.asarray(raw_priorities, np.float64)
        if ids.shape != raw.shape or not np.isfinite(raw).all():
            raise ValueError("priorities must be finite and match position_ids in shape")
        keep = self.stored(ids)
        self.priority[ids[keep] - self.base_id] = (raw[keep] + PRIORITY_EPS) ** self.alpha
        self._cumsum = None

    def stored(self, position_ids: np.ndarray) -> np.ndarray:
        """Which ids are still stored positions (not evicted, not a final observation)."""
        ids = np.asarray(position_ids, np.int64)
        keep = (ids >= self.head_id) & (ids < self.tail_id)
        rows = np.where(keep, ids - self.base_id, 0)
        return keep & (rows != self.final_row[rows] - self.base_id)

    # reanalysis ---------------------------------------------------------------------------
    def pick_for_reanalysis(self, training_step: int, exclude: Collection[int] = (),
                            window: float | None = None) -> tuple[int, np.ndarray] | None:
        """The game (and its observations) worth refreshing most with weights of `training_step`.

        Refreshing a game brings its targets' age (training_step - its stamp) to 0, and the gain
        lasts until the game is evicted: first in, first out from a window of `window` games
        (default: this buffer's, `window_games`: fewer than max_games where the position cap
        binds), so with N stored, the i-th oldest has window - N + i more insertions to live.
        The gain per position searched is age x remaining life; the game with the largest one is
        picked (None when no game's targets are older than the weights). While the window is
        filling every game lives long and this is the oldest stamp; once it is full, the oldest
        stamp is the game evicted next, whose fresh targets would hardly be sampled. `exclude`:
        games already being reanalysed."""
        if not self.games:
            return None
        ids = np.fromiter(self.games.keys(), np.int64, len(self.games))
        stamps = np.fromiter((e.training_step for e in self.games.values()), np.int64, len(ids))
        if window is None:
            window = window_games(self.max_games, self.max_positions, len(ids), self.num_positions)
        capacity = float(window)
        life = max(capacity - len(ids), 0.0) + np.arange(1, len(ids) + 1, dtype=np.float64)
        gain = (training_step - stamps) * life
        if exclude:
            gain[np.isin(ids, np.fromiter(exclude, np.int64, len(exclude)))] = 0
        best = int(np.argmax(gain))
        if gain[best] <= 0:
            return None
        game_id = int(ids[best])
        entry = self.games[game_id]
        start = entry.first_id - self.base_id
        return game_id, self.obs[start:start + entry.length + 1].copy()

    def stored_policies(self, game_id: int) -> np.ndarray:
        """A stored game's policy targets [T, A] (for a refresh that keeps them)."""
        entry = self.games[game_id]
        start = entry.first_id - self.base_id
        return self.policy[start:start + entry.length].copy()

    def update_targets(self, game_id: int, policies: np.ndarray, root_values: np.ndarray,
                       bootstrap_value: float, training_step: int) -> bool:
        """Fresh search policies and values for a stored game; False if it was evicted, or if its
        stored targets come from newer weights than these (two reanalysers raced: the newer wins)."""
        entry = self.games.get(game_id)
        if entry is None or training_step < entry.training_step:
            return False
        t_len = entry.length
        if policies.shape != (t_len, self.action_count) or root_values.shape != (t_len,):
            raise ValueError(f"targets for game {game_id} must have {t_len} rows")
        start = entry.first_id - self.base_id
        self.policy[start:start + t_len] = policies
        self.root_value[start:start + t_len] = root_values
        if entry.terminated:
            bootstrap_value = 0.0
        self.root_value[start + t_len] = bootstrap_value
        entry.bootstrap_value = bootstrap_value
        rewards = self.reward[start:start + t_len]
        self.value_target[start:start + t_len + 1] = n_step_targets(
            rewards, root_values, bootstrap_value, self.td_steps, self.discount)
        entry.training_step = training_step
        self.target_step[start:start + t_len + 1] = training_step
        return True

    # persistence --------------------------------------------------------------------------
    def state_arrays(self) -> dict[str, np.ndarray]:
        live = self._live()
        meta = np.array([[gid, e.first_id, e.length, e.terminated, e.training_step]
                         for gid, e in self.games.items()], np.int64).reshape(-1, 5)
        bootstrap = np.array([e.bootstrap_value for e in self.games.values()], np.float64)
        out = {name: arr[live] for name, arr in zip(
            ("obs", "action", "reward", "policy", "root_value", "value_target", "priority",
             "final_row"), self._arrays())}
        ids = np.array([self.head_id, self.tail_id, self.next_game_id, self.num_positions], np.int64)
        return {**out, "meta": meta, "bootstrap": bootstrap, "ids": ids}

    def load_state_arrays(self, state: dict[str, np.ndarray]) -> None:
        head, tail, next_game, positions = (int(x) for x in state["ids"])
        rows = tail - head
        self._allocate(max(4096, 2 * rows))
        for name, dst in zip(("obs", "action", "reward", "policy", "root_value", "value_target",
                              "priority", "final_row"), self._arrays()):
            dst[:rows] = state[name]
        self.base_id = self.head_id = head
        self.tail_id = tail
        self.next_game_id = next_game
        self.num_positions = positions
        self.games = OrderedDict()
        self._first_ids = None
        for (gid, first, length, terminated, step), boot in zip(state["meta"], state["bootstrap"]):
            self.games[int(gid)] = GameEntry(int(first), int(length), bool(terminated),
                                             float(boot), int(step))
            # per-row copies of per-game facts: rebuilt, not stored (older checkpoints lack them)
            rows_of_game = slice(int(first) - head, int(first) - head + int(length) + 1)
            self.terminated[rows_of_game] = bool(terminated)
            self.target_step[rows_of_game] = int(step)
        self._cumsum = None
