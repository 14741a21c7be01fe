"""Acting with the search: self-play over N environments at once (gymnasium's vector API, one
batched search per step), greedy evaluation episodes, and reanalysis of stored games."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from muzero_core.action_repeat import ActionRepeat
from muzero_core.config import ConfigError, MuZeroConfig
from muzero_core.game import GameRecord
from muzero_core.inference import InferenceWeights, bootstrap_values
from muzero_core.observation_history import ObservationHistory
from muzero_core.search import SearchParams, choose_actions, params_from_config, search

REANALYSE_CHUNK = 512  # positions per batched search when reanalysing a long game


def make_frame_env(config: MuZeroConfig) -> gym.Env:
    """The configured environment, one frame per step (before any action repeat)."""
    if config.env_variant:
        # imported here: it needs Box2D, which CartPole runs should not
        from muzero_core.reference_lunarlander import make_reference_env

        return make_reference_env(config.max_episode_steps)
    kwargs = {"max_episode_steps": config.max_episode_steps} if config.max_episode_steps else {}
    try:
        return gym.make(config.env_id, **kwargs)
    except gym.error.Error as exc:  # NameNotFound, VersionNotFound, a missing dependency...
        raise ConfigError(f"config key 'env_id': gymnasium cannot make {config.env_id!r} ({exc})") from exc


def make_env(config: MuZeroConfig) -> gym.Env:
    """The environment the agent plays: one decision per step, `action_repeat` frames each, and
    the last `observation_history` decisions in each observation."""
    env = make_frame_env(config)
    if config.action_repeat > 1:
        env = ActionRepeat(env, config.action_repeat)
    return ObservationHistory(env, config.observation_history) if config.observation_history > 1 else env


def env_spaces(config: MuZeroConfig) -> tuple[int, int]:
    """(observation size, action count) of the configured environment."""
    env = make_env(config)
    try:
        obs_space, act_space = env.observation_space, env.action_space
    finally:
        env.close()
    if not isinstance(act_space, gym.spaces.Discrete):
        raise ConfigError(f"config key 'env_id': {config.env_id} has {type(act_space).__name__} "
                          "actions; MuZero here needs discrete ones (a Discrete action space)")
    if obs_space.shape is None or len(obs_space.shape) != 1:
        raise ConfigError(f"config key 'env_id': {config.env_id} observes {obs_space}; the "
                          "networks here need a vector observation (one dimension)")
    return int(obs_space.shape[0]), int(act_space.n)


@dataclass
class _GameInProgress:
    observations: list[np.ndarray] = field(default_factory=list)
    actions: list[int] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    policies: list[np.ndarray] = field(default_factory=list)
    root_values: list[float] = field(default_factory=list)


# Mixed into every self-play episode seed (see evaluation_seed for the evaluations' stream).
_SELF_PLAY_STREAM = 0x5E1F_71A7


def episode_seed(play_seed: int, env_index: int, episode: int) -> int:
    """The reset seed of environment `env_index`'s `episode`-th game in self-play seeded
    `play_seed`. Each game's start is a function of these three alone, so that a game in
    progress can be rebuilt from its seed and its actions (SelfPlay.load_state_dict)."""
    stream = (_SELF_PLAY_STREAM, int(play_seed), int(env_index), int(episode))
    return int(np.random.SeedSequence(stream).generate_state(1)[0] & 0x7FFF_FFFF)


class SelfPlay:
    """N environments stepped together; `step` plays one move in each and returns finished games.

    Each environment is reset with a seed of its own per game (episode_seed), never from the
    stream a previous game left, so the state of play is small: the random generator, each
    environment's game count and the moves of its game in progress (state_dict)."""

    def __init__(self, config: MuZeroConfig, num_envs: int, seed: int) -> None:
        self.config = config
        self.seed = seed
        self.params = params_from_config(config)
        self.envs = [make_env(config) for _ in range(num_envs)]
        self.rng = np.random.default_rng(seed)
        self.episodes = [0] * num_envs  # games started by each environment
        self.observations = np.stack([self._reset(i) for i in range(num_envs)])
        self.games = [_GameInProgress() for _ in range(num_envs)]
        self.env_steps = 0
        self.episode_returns: list[float] = []

    def _reset(self, i: int) -> np.ndarray:
        obs, _ = self.envs[i].reset(seed=episode_seed(self.seed, i, self.episodes[i]))
        self.episodes[i] += 1
        return np.asarray(obs)

    def step(self, weights: InferenceWeights, training_step: int) -> list[GameRecord]:
        obs = self.observations.astype(np.float32)
        result = search(weights, obs, self.params, self.rng)
        counts = result.visit_counts
        actions = choose_actions(counts, self.config.temperature(training_step), self.rng)
        policies = counts / counts.sum(1, keepdims=True)
        next_obs = []
        finished: list[tuple[int, np.ndarray, bool]] = []
        for i, (env, game) in enumerate(zip(self.envs, self.games)):
            observation, reward, terminated, truncated, _ = env.step(int(actions[i]))
            game.observations.append(obs[i])
            game.actions.append(int(actions[i]))
            game.rewards.append(float(reward))
            game.policies.append(policies[i])
            game.root_values.append(float(result.value[i]))
            if terminated or truncated:
                finished.append((i, np.asarray(observation, np.float32), bool(terminated)))
                observation = self._reset(i)
            next_obs.append(np.asarray(observation))
        self.env_steps += len(actions)
        self.observations = np.stack(next_obs)
        if not finished:
            return []
        boot = bootstrap_values(weights, np.stack([o for _, o, _ in finished]))
        records = []
        for (i, final_obs, done_by_termination), value in zip(finished, boot):
            game = self.games[i]
            records.append(GameRecord(
                observations=np.stack([*game.observations, final_obs]).astype(np.float32),
                actions=np.array(game.actions, np.int64),
                rewards=np.array(game.rewards, np.float32),
                policies=np.stack(game.policies).astype(np.float32),
                root_values=np.array(game.root_values, np.float32),
                terminated=done_by_termination,
                bootstrap_value=0.0 if done_by_termination else float(value),
                training_step=training_step))
            self.episode_returns.append(float(np.sum(game.rewards)))
            self.games[i] = _GameInProgress()
        return records

    def state_dict(self) -> dict[str, Any]:
        """What `load_state_dict` needs to go on exactly as this object would: numbers, lists
        and arrays only (a checkpoint loads with torch's weights_only)."""
        games = []
        for game in self.games:
            games.append({
                "actions": list(game.actions), "rewards": list(game.rewards),
                "root_values": list(game.root_values),
                "observations": np.array(game.observations, np.float32).tolist(),
                "policies": np.array(game.policies, np.float32).tolist()})
        return {"seed": self.seed, "episodes": list(self.episodes), "env_steps": self.env_steps,
                "rng": self.rng.bit_generator.state, "games": games}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Rebuilds the games in progress: each environment is reset with its game's seed and
        replays the game's moves; the observations must come out as they were stored (the
        environment is deterministic given its seed), else ValueError."""
        if len(state["games"]) != len(self.envs):
            raise ValueError(f"the saved self-play has {len(state['games'])} environments, this "
                             f"one {len(self.envs)}")
        self.seed = int(state["seed"])
        self.env_steps = int(state["env_steps"])
        self.rng.bit_generator.state = state["rng"]
        observations = []
        for i, saved in enumerate(state["games"]):
            self.episodes[i] = int(state["episodes"][i]) - 1  # _reset counts the game again
            observation = self._reset(i)
            stored = np.array(saved["observations"], np.float32).reshape(-1, *observation.shape)
            for t, action in enumerate(saved["actions"]):
                if not np.allclose(observation.astype(np.float32), stored[t], atol=1e-6):
                    raise ValueError(f"environment {i} does not replay its game: move {t} starts "
                                     "from another observation than the one saved")
                observation, *_ = self.envs[i].step(int(action))
            observations.append(np.asarray(observation))
            game = self.games[i] = _GameInProgress()
            game.observations = list(stored)
            game.actions = [int(a) for a in saved["actions"]]
            game.rewards = [float(r) for r in saved["rewards"]]
            game.root_values = [float(v) for v in saved["root_values"]]
            game.policies = [np.asarray(policy, np.float32) for policy in saved["policies"]]
        self.observations = np.stack(observations)

    def close(self) -> None:
        for env in self.envs:
            env.close()


# Mixed into every evaluation seed so that evaluation episodes never share a stream with self-play.
_EVALUATION_STREAM = 0x5EED_E7A1


EVALUATION_PROTOCOLS = ("greedy", "reference")


def evaluation_seed(run_seed: int, training_step: int, protocol: str = "greedy") -> int:
    """The first episode seed of the evaluation at `training_step` of the run seeded `run_seed`.

    Derived from both, so that runs with different seeds are evaluated on independent episodes
    (a fixed offset would give every run of a grid the same terrain and starting states) and a
    rerun of the same seed is evaluated on the same ones; each protocol has its own stream."""
    stream = (_EVALUATION_STREAM, int(run_seed), int(training_step),
              EVALUATION_PROTOCOLS.index(protocol))
    return int(np.random.SeedSequence(stream).generate_state(1, np.uint32)[0])


def evaluate_protocol(config: MuZeroConfig, weights: InferenceWeights, training_step: int,
                      protocol: str, stop: threading.Event | None = None) -> list[float] | None:
    """The rewards of one evaluation: eval_episodes greedy episodes, or the reference code's one
    test episode (most-visited action, root noise on, the acting budget as that code had it);
    None if `stop` was set first."""
    seed = evaluation_seed(config.seed, training_step, protocol)
    if protocol == "reference":
        return evaluate(config, weights, 1, seed, root_noise=True, stop=stop)
    return evaluate(config, weights, config.eval_episodes, seed, stop=stop,
                    simulations=greedy_simulations(config))


def greedy_simulations(config: MuZeroConfig) -> int:
    """Simulations per move of the greedy evaluations."""
    return config.eval_simulations or config.num_simulations


def evaluate(config: MuZeroConfig, weights: InferenceWeights, episodes: int, seed: int,
             root_noise: bool = False, stop: threading.Event | None = None,
             temperature: float = 0.0, simulations: int | None = None) -> list[float] | None:
    """Total reward of `episodes` episodes playing the most-visited action (or, with a
    `temperature` > 0, an action drawn from the visits as self-play draws it); the root's Dirichlet
    noise only with `root_noise` (the reference code's test worker kept it on). Returns None as
    soon as `stop` is set: a service asked to stop should not play on for a minute of LunarLander
    episodes whose result nobody will read. `simulations` replaces num_simulations for this
    search."""
    params = params_from_config(config)
    if simulations is not None:
        params = params._replace(num_simulations=simulations)
    envs = [make_env(config) for _ in range(episodes)]
    obs = np.stack([env.reset(seed=seed + i)[0] for i, env in enumerate(envs)]).astype(np.float32)
    returns = np.zeros(episodes)
    active = np.ones(episodes, bool)
    rng = np.random.default_rng(seed)
    while active.any():
        if stop is not None and stop.is_set():
            break
        idx = np.flatnonzero(active)
        result = search(weights, obs[idx], params, rng if root_noise else None)
        actions = choose_actions(result.visit_counts, temperature, rng)
        for j, i in enumerate(idx):
            o, r, term, trunc, _ = envs[i].step(int(actions[j]))
            returns[i] += r
            obs[i] = o
            if term or trunc:
                active[i] = False
    for env in envs:
        env.close()
    return None if active.any() else returns.tolist()


def reanalyse(weights: InferenceWeights, observations: np.ndarray, params: SearchParams,
              rng: np.random.Generator, stored_policies: np.ndarray | None = None,
              ) -> tuple[np.ndarray, np.ndarray, float]:
    """Fresh search policies [T, A] and values [T] for o_0..o_{T-1}, and the network's value of
    o_T (the bootstrap for a truncated game).

    Given the game's `stored_policies` (reanalyze_targets: network-value, the reference code's
    refresh) nothing is searched: the values are the network's value of each observation and the
    policies come back as they were."""
    t_len = len(observations) - 1
    if stored_policies is not None:
        if stored_policies.shape[0] != t_len:
            raise ValueError(f"{stored_policies.shape[0]} stored policies for a game of {t_len} moves")
        values = bootstrap_values(weights, observations)  # one representation call, no tree
        return stored_policies.astype(np.float32), values[:t_len].astype(np.float32), float(values[t_len])
    policies, values = [], []
    for start in range(0, t_len, REANALYSE_CHUNK):
        chunk = observations[start:min(start + REANALYSE_CHUNK, t_len)]
        result = search(weights, chunk, params, rng)
        policies.append(result.visit_counts / result.visit_counts.sum(1, keepdims=True))
        values.append(result.value)
    boot = float(bootstrap_values(weights, observations[t_len:])[0])
    return np.concatenate(policies).astype(np.float32), np.concatenate(values).astype(np.float32), boot
