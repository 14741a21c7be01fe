"""The replay's CPU per game, per batch and per priority update, in process (issue 32).

    .venv/bin/python bench/replay_cost.py [--games 2000] [--batches 600] [--batch-size 128]

A ReplayServicer on a redis-server of its own, its handlers called directly (no gRPC): a full
window first, then `--games` AddGames of recorded CartPole games (200 steps) from 8 threads (so
that the group commit groups), `--batches` SampleBatch (each reply serialised, as gRPC would),
then one UpdatePriorities per batch. Prints one JSON object: ms of this process's CPU per call
(CPU time, not wall time: on a shared machine it drifts far less than throughput does) and the
bytes of each message. Run it from a copy of another tree (PYTHONPATH=that tree) to compare code
in one sitting."""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
import uuid
from pathlib import Path

import numpy as np
from prometheus_client import CollectorRegistry

import muzero_bench.bench_services as bs
from muzero_core.config import load_config
from services.replay.replay_service import ReplayServicer
from services.replay.replay_store import RedisReplayStore
from services.runtime.local_redis import LocalRedis
from services.runtime.metrics import ReplayMetrics
from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_batch, encode_array, encode_game
from services.wire.fingerprint import make_fingerprint

WRITERS = 8


class _Context:
    def abort(self, code, text):
        raise RuntimeError(f"{code}: {text}")

    def is_active(self) -> bool:
        return True


def measure(games: int, batches: int, batch_size: int) -> dict:
    config = load_config("cartpole", bs.OVERRIDES)
    fp = make_fingerprint(config, 4, 2)
    wire = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in bs.record_games(64)]
    with tempfile.TemporaryDirectory() as tmp:
        redis = LocalRedis(Path(tmp) / "redis").start()
        try:
            store = RedisReplayStore(redis.url, "cost", config.replay_buffer_size, 4, 2)
            servicer = ReplayServicer(config, fp, store, ReplayMetrics(CollectorRegistry()))
            servicer.rebuild()
            ctx = _Context()

            def request(i: int) -> bytes:
                game = pb.Game.FromString(wire[i % len(wire)])
                game.game_key = uuid.uuid4().hex
                return pb.AddGamesRequest(fingerprint=fp, games=[game]).SerializeToString()

            window = config.replay_buffer_size
            requests = [request(i) for i in range(games + window)]
            for r in requests[:window]:
                servicer.AddGames(pb.AddGamesRequest.FromString(r), ctx)
            todo = requests[window:]
            per = len(todo) // WRITERS

            def writer(k: int) -> None:
                for r in todo[k * per:(k + 1) * per]:
                    servicer.AddGames(pb.AddGamesRequest.FromString(r), ctx)

            cpu0 = time.process_time()
            threads = [threading.Thread(target=writer, args=(k,)) for k in range(WRITERS)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            add_cpu = time.process_time() - cpu0
            sample = pb.SampleBatchRequest(fingerprint=fp, batch_size=batch_size,
                                           max_wait_s=1.0).SerializeToString()
            cpu0 = time.process_time()
            replies = [servicer.SampleBatch(pb.SampleBatchRequest.FromString(sample), ctx).SerializeToString()
                       for _ in range(batches)]
            sample_cpu = time.process_time() - cpu0
            rng = np.random.default_rng(0)
            updates = []
            for raw in replies:
                ids = decode_batch(pb.SampleBatchResponse.FromString(raw).batch).position_ids
                priorities = rng.uniform(0.1, 2, len(ids)).astype(np.float32)
                updates.append(pb.UpdatePrioritiesRequest(
                    fingerprint=fp, position_ids=encode_array(ids),
                    priorities=encode_array(priorities)).SerializeToString())
            cpu0 = time.process_time()
            for u in updates:
                servicer.UpdatePriorities(pb.UpdatePrioritiesRequest.FromString(u), ctx)
            update_cpu = time.process_time() - cpu0
            return {"add_games_cpu_ms": round(1000 * add_cpu / (per * WRITERS), 3),
                    "sample_batch_cpu_ms": round(1000 * sample_cpu / batches, 3),
                    "update_priorities_cpu_ms": round(1000 * update_cpu / batches, 3),
                    "batch_size": batch_size, "unroll_steps": config.unroll_steps,
                    "add_request_bytes": len(requests[0]), "sample_reply_bytes": len(replies[0]),
                    "update_request_bytes": len(updates[0])}
        finally:
            redis.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=2000)
    parser.add_argument("--batches", type=int, default=600)
    parser.add_argument("--batch-size", type=int, default=128)
    args = parser.parse_args()
    print(json.dumps({"tree": str(Path(bs.__file__).parents[1]),
                      **measure(args.games, args.batches, args.batch_size)}))


if __name__ == "__main__":
    main()
