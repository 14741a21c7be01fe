"""The learner fed by replay over gRPC against the same learner on in-process batches, for 1 and
2 replay shards, in one sitting (issue 32 item 3). Prints one JSON object.

    .venv/bin/python bench/learner_ratio.py [--shards 1,2] [--seconds 15] [--rounds 1]

For each shard count it times the in-process learner, then right after it the learner service fed
by that many shards (their replays filled to a full window first, nobody else pushing), from
3 s after its first step; the ratio is of those two neighbouring windows, so that a drift of the
shared machine shows between rows rather than as a false ratio. It reuses
`muzero bench services`' own pieces (muzero_bench/bench_services.py)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from muzero_bench.bench_services import (  # noqa: E402
    OVERRIDES,
    Service,
    encode_game,
    fill,
    learner_fed_by_replay,
    learner_in_process,
    load_config,
    make_fingerprint,
    record_games,
)
from services.runtime.local_redis import LocalRedis  # noqa: E402


def fed(shards: int, directory: Path, redis: LocalRedis, fingerprint: bytes, games: list[bytes],
        window: int, seconds: float) -> float:
    replays = [Service("replay", OVERRIDES, ["--redis-url", redis.url, "--redis-prefix",
                                             f"ratio-{shards}-{i}-{os.getpid()}"],
                       directory, name=f"replay-{shards}-{i}") for i in range(shards)]
    try:
        for replay in replays:
            replay.wait_serving()
        for replay in replays:
            fill(replay.address, fingerprint, games, window)
        run_dir = directory / f"learner-{shards}"
        run_dir.mkdir()
        return learner_fed_by_replay(replays, OVERRIDES, run_dir, seconds)
    finally:
        for replay in replays:
            replay.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shards", default="1,2")
    parser.add_argument("--seconds", type=float, default=15.0)
    parser.add_argument("--rounds", type=int, default=1)
    args = parser.parse_args()
    config = load_config("cartpole", OVERRIDES)
    fingerprint = make_fingerprint(config, 4, 2).SerializeToString()
    games = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in record_games(64)]
    rounds = []
    with tempfile.TemporaryDirectory(prefix="muzero-learner-ratio-") as tmp:
        directory = Path(tmp)
        redis = LocalRedis(directory / "redis").start()
        try:
            for r in range(args.rounds):
                round_dir = directory / f"round{r}"
                round_dir.mkdir()
                row: dict[str, object] = {}
                for shards in (int(s) for s in args.shards.split(",")):
                    # in process right before each fed run: the ratio of two neighbouring windows
                    in_process, train_ms = learner_in_process(config, 10.0)
                    steps = fed(shards, round_dir, redis, fingerprint, games, config.replay_buffer_size,
                                args.seconds)
                    row[f"in_process_before_{shards}_shard_steps_per_s"] = round(in_process, 1)
                    row[f"fed_by_{shards}_shard_steps_per_s"] = round(steps, 1)
                    row[f"ratio_{shards}_shard"] = round(steps / in_process, 3)
                rounds.append(row)
                print(json.dumps(row), file=sys.stderr, flush=True)
        finally:
            redis.stop()
    print(json.dumps({"machine": {"cpus": os.cpu_count(), "load": os.getloadavg()}, "rounds": rounds},
                     indent=1))


if __name__ == "__main__":
    main()
