"""`muzero bench`: the core's throughputs in one process, printed as one JSON object.

- mcts_simulations_per_s: {B: simulations/s} on the paper's CartPole network (obs 4 -> [16] ->
  state 8, heads of one 16-unit layer, 21-bin supports, ELU), 50 simulations, 2 actions, with
  root noise; median of timed blocks, as `bench/mctx_peer.py` times the peer.
- selfplay_env_steps_per_s: the cartpole preset's self-play (its num_envs environments).
- learner_steps_per_s: batch 128, K = 10, both new losses on.
- batch_build_ms: one prioritised batch of 128 windows of K = 10 from a full replay."""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable

import numpy as np
import torch

from muzero_core.config import load_config
from muzero_core.game import GameRecord
from muzero_core.inference import export_weights
from muzero_core.learner import Learner
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.search import SearchParams, search
from muzero_core.self_play import SelfPlay

BATCH_SIZES = (1, 8, 32, 128, 512)
PAPER_CARTPOLE = NetworkShape(observation_dim=4, action_count=2, state_dim=8, hidden=(16,),
                              reward_support_size=10, value_support_size=10)


def _median_rate(work: Callable[[], float], blocks: int, min_seconds: float) -> float:
    """Median over `blocks` of (units of work / second); each block repeats until min_seconds."""
    work()  # warm up (compilation, caches)
    rates = []
    for _ in range(blocks):
        done, start = 0.0, time.perf_counter()
        while (elapsed := time.perf_counter() - start) < min_seconds:
            done += work()
        rates.append(done / elapsed)
    return statistics.median(rates)


def bench_search(blocks: int, min_seconds: float) -> dict[str, float]:
    torch.manual_seed(0)
    weights = export_weights(MuZeroNetwork(PAPER_CARTPOLE))
    params = SearchParams(50, 0.997, 1.25, 19652.0, 0.25, 0.25)
    rng = np.random.default_rng(0)
    out = {}
    for batch in BATCH_SIZES:
        obs = rng.standard_normal((batch, 4)).astype(np.float32)

        def one_search(obs: np.ndarray = obs) -> float:
            search(weights, obs, params, rng)
            return obs.shape[0] * params.num_simulations

        out[str(batch)] = round(_median_rate(one_search, blocks, min_seconds))
    return out


def synthetic_replay(config, games: int, length: int, seed: int = 0) -> ReplayBuffer:
    rng = np.random.default_rng(seed)
    replay = ReplayBuffer.from_config(config, 4, 2)
    for _ in range(games):
        replay.add_game(GameRecord(
            observations=rng.standard_normal((length + 1, 4)).astype(np.float32),
            actions=rng.integers(0, 2, length), rewards=np.ones(length, np.float32),
            policies=rng.dirichlet([1, 1], length).astype(np.float32),
            root_values=rng.uniform(0, 300, length).astype(np.float32), terminated=True))
    return replay


def run_benchmarks(quick: bool = False) -> dict[str, object]:
    torch.set_num_threads(1)  # as in `muzero train`, where the other core plays
    blocks, seconds = (3, 0.05) if quick else (7, 0.5)
    config = load_config("cartpole", ["reconstruction_weight=1", "consistency_weight=1",
                                      "batch_size=128", "unroll_steps=10"])
    result: dict[str, object] = {"mcts_simulations_per_s": bench_search(blocks, seconds)}

    play = SelfPlay(config, config.num_envs, seed=0)
    torch.manual_seed(0)
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))

    def play_step() -> float:
        play.step(weights, 0)
        return config.num_envs

    result["selfplay_env_steps_per_s"] = round(_median_rate(play_step, blocks, seconds * 2))
    result["selfplay_num_envs"] = config.num_envs
    play.close()

    replay = synthetic_replay(config, games=50 if quick else 500, length=200)
    rng = np.random.default_rng(0)
    learner = Learner(config, NetworkShape.from_config(config, 4, 2), seed=0)

    def learner_step() -> float:
        batch = replay.sample_batch(128, rng)
        _, priorities = learner.train_step(batch)
        replay.update_priorities(batch.position_ids, priorities)
        return 1.0

    result["learner_steps_per_s"] = round(_median_rate(learner_step, blocks, seconds * 2), 1)

    def build() -> float:
        replay.update_priorities(np.arange(replay.head_id, replay.head_id + 128), np.ones(128))
        replay.sample_batch(128, rng)  # after a priority update, as in training
        return 1.0

    result["batch_build_ms"] = round(1000.0 / _median_rate(build, blocks, seconds), 3)
    result["replay_positions"] = replay.num_positions
    result["threads"] = {"search": 1, "torch": torch.get_num_threads(), "cpus": os.cpu_count()}
    return result
