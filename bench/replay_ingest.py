"""`muzero bench services`' ingest rows alone, for comparing replay code in one sitting (issue 32).

    ALONE=1 PYTHONPATH=TREE .venv/bin/python bench/replay_ingest.py ACTORS SECONDS [SPY_PREFIX]

A redis-server and one real replay (`muzero serve replay`, from the tree on PYTHONPATH), a full
window pushed first, then for each actor count the bench's `ingest` row (64 simulated actors
pushing as fast as acknowledged beside a learner-like sampler) and, with ALONE=1, the same row
with no sampler. SPY_PREFIX: py-spy records the replay during each measured window
(SPY_PREFIX-N.txt, raw). Prints one JSON object. Skips the learner and weights figures, which
take a minute of `muzero bench services` and do not depend on the replay's code."""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import muzero_bench.bench_services as bs
from muzero_core.config import load_config
from services.runtime.local_redis import LocalRedis
from services.wire.codec import encode_game
from services.wire.fingerprint import make_fingerprint


def main() -> None:
    actors = [int(x) for x in sys.argv[1].split(",")]
    seconds = float(sys.argv[2])
    spy = sys.argv[3] if len(sys.argv) > 3 else ""
    alone = os.environ.get("ALONE") == "1"
    config = load_config("cartpole", bs.OVERRIDES)
    fingerprint = make_fingerprint(config, 4, 2).SerializeToString()
    recorded = bs.record_games(64)
    games = [encode_game(g, game_key="", actor_id="bench").SerializeToString() for g in recorded]
    ppg = float(np.mean([g.length for g in recorded]))
    out = {"tree": bs.__file__, "alone": alone, "rows": []}
    orig = bs.run_in_processes
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        redis = LocalRedis(d / "redis").start()
        rp = bs.Service("replay", bs.OVERRIDES, ["--redis-url", redis.url, "--redis-prefix", "b0"], d)
        try:
            client = redis.client()
            rpid = int(client.info("server")["process_id"])
            rp.wait_serving()
            bs.fill(rp.address, fingerprint, games, config.replay_buffer_size)
            for n in actors:
                prof = {}

                def wrapped(jobs, gate, arrivals, timeout, on_go=None, _n=n, prof=prof):
                    def go():
                        if spy:
                            prof["p"] = subprocess.Popen(
                                [str(Path(sys.executable).parent / "py-spy"), "record", "-p",
                                 str(rp.process.pid), "-d", str(int(seconds)), "-r", "100",
                                 "--nonblocking", "-f", "raw", "-o", f"{spy}-{_n}.txt", "--threads"],
                                stdout=subprocess.DEVNULL, stderr=open(f"{spy}-{_n}.err", "w"))
                        if on_go:
                            on_go()
                    return orig(jobs, gate, arrivals, timeout, on_go=go)

                bs.run_in_processes = wrapped
                row = bs.ingest([rp], rpid, fingerprint, games, ppg, n, seconds, config.batch_size)
                row.pop("positions_per_game", None)
                out["rows"].append(row)
                if alone:
                    bs.run_in_processes = orig
                    row = bs.ingest([rp], rpid, fingerprint, games, ppg, n, seconds, config.batch_size,
                                    sampler=False)
                    row.pop("positions_per_game", None)
                    out.setdefault("alone_rows", []).append(row)
                if "p" in prof:
                    prof["p"].wait(60)
        finally:
            bs.run_in_processes = orig
            rp.stop()
            redis.stop()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
