"""The games a distributed run keeps in Redis, saved beside its newest checkpoint in the layout
`muzero train` writes (checkpoints/step_<N>.npz), so that `muzero diagnose` reads a `muzero up`
folder like an embedded run's."""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from muzero_core.checkpoint import list_checkpoints
from muzero_core.config import MuZeroConfig
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.self_play import env_spaces
from services.replay.replay_store import RedisReplayStore

log = logging.getLogger("muzero.up")


def export_replay(config: MuZeroConfig, redis_url: str, prefixes: Sequence[str],
                  checkpoints: Path) -> Path | None:
    """Write the stored games (of every replay shard's prefix) as the newest checkpoint's .npz;
    None when there is no checkpoint or no game. A game that does not decode is left out (replay
    skips it the same way)."""
    found = list_checkpoints(checkpoints) if checkpoints.is_dir() else []
    if not found:
        return None
    obs_dim, actions = env_spaces(config)
    replay = ReplayBuffer.from_config(config, obs_dim, actions)
    replay.max_games = max(1, len(prefixes)) * config.replay_buffer_size  # every shard's window
    replay.max_positions = len(prefixes) * config.replay_max_positions
    skipped = []
    for prefix in prefixes:
        store = RedisReplayStore(redis_url, prefix, config.replay_buffer_size, obs_dim, actions)
        for game_id, game in store.load(on_undecodable=lambda gid, exc: skipped.append(gid)):
            # game ids are per shard: kept for one, numbered afresh across several
            replay.add_game(game, game_id if len(prefixes) == 1 else None)
    if skipped:
        log.warning("replay export: %d stored games did not decode and were left out", len(skipped))
    if replay.num_games == 0:
        return None
    path = found[-1].with_suffix(".npz")
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        np.savez(f, **replay.state_arrays())
    os.replace(tmp, path)
    log.info("saved the %d games in Redis beside %s (for `muzero diagnose`)", replay.num_games,
             found[-1].name)
    return path
