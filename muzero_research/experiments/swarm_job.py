"""One run of a Swarm grid, inside its job's container on a worker:

    python -m muzero_research.experiments.swarm_job --redis URL --grid ID --run KEY --attempt N

It claims the run in the grid's Redis (grid_store: a job of an attempt the grid has given up on
stops at once), restores the run's last snapshot if one reached the manager, and runs the same
`muzero train` command as the local grid: resumed from the snapshot's checkpoint, or from the
start. While it trains it pushes its progress, and a snapshot at every checkpoint the run can
resume from exactly (run_snapshot); at the end the whole folder and the outcome. SIGTERM (the
service removed: the grid interrupted) stops the run as Ctrl-C does, with a checkpoint, and the
folder goes back as `stopped`. Its exit status is 0 whenever the outcome reached Redis: the grid
reads the run's fate there, not from Swarm."""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import redis

from muzero_core.config import load_config
from muzero_research.experiments import grid_store, run_snapshot
from muzero_research.experiments.run_process import (
    FRESH,
    RESUME,
    checkpoint_step,
    child_env,
    steps_done,
    train_arguments,
)

log = logging.getLogger("muzero.swarm_job")
POLL_S = 2.0  # progress and snapshots to Redis
HOLD_S = 0.25  # new checkpoints held (a small run writes several a second)
CONNECT_S = 120.0  # the grid's Redis may still be starting, or its name not yet in Swarm's DNS


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="swarm_job", description=__doc__.split("\n\n")[0])
    parser.add_argument("--redis", required=True, help="the grid's Redis, as the job's network names it")
    parser.add_argument("--grid", required=True, help="the grid's id (its keys' prefix)")
    parser.add_argument("--run", required=True, help="the run's key: its folder under the grid's runs/")
    parser.add_argument("--attempt", type=int, required=True, help="the attempt this job is")
    parser.add_argument("--root", default="/data/grid", help="where the run's folder goes here")
    return parser.parse_args(argv)


def connect(url: str, grid: str) -> grid_store.GridStore:
    deadline = time.monotonic() + CONNECT_S
    while True:
        store = grid_store.GridStore.connect(url, grid)
        try:
            store.client.ping()
            return store
        except redis.RedisError as exc:
            if time.monotonic() > deadline:
                raise SystemExit(f"swarm_job: the grid's Redis {url} did not answer in "
                                 f"{CONNECT_S:.0f} s: {exc}") from exc
            time.sleep(2)


def log_tail(path: Path, lines: int = 20) -> str:
    try:
        return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return ""


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s swarm_job %(message)s")
    args = parse_args(argv)
    owner = os.environ.get("MUZERO_TASK_ID") or socket.gethostname()
    node = os.environ.get("MUZERO_NODE") or socket.gethostname()
    store = connect(args.redis, args.grid)
    if not store.claim(args.run, args.attempt, owner, node):
        log.info("%s: attempt %d is no longer the run's (or the run is over): nothing to do",
                 args.run, args.attempt)
        return 0
    config_text = store.config(args.run)
    run_dir = Path(args.root) / args.run
    config_file = run_dir.with_suffix(".yaml")
    config_file.parent.mkdir(parents=True, exist_ok=True)
    config_file.write_text(config_text)
    config = load_config(str(config_file))
    blob = store.snapshot(args.run)
    if blob:
        run_snapshot.unpack(blob, run_dir)
    pushed = checkpoint_step(run_dir) if blob else None
    how = RESUME if pushed is not None else FRESH
    if how == FRESH:
        shutil.rmtree(run_dir, ignore_errors=True)  # a snapshot without a checkpoint: start again
        run_dir.mkdir(parents=True)
    log.info("%s: attempt %d on %s, %s", args.run, args.attempt, node,
             f"resuming from step {pushed}" if how == RESUME else "from the start")
    command = train_arguments(config_file, run_dir, config.training_steps, how)
    stopping: list[int] = []
    with open(run_dir / "train.log", "ab") as train_log:
        process = subprocess.Popen(command, stdout=train_log, stderr=subprocess.STDOUT, env=child_env())

        def stop(signum: int, _frame: object) -> None:  # the trainer checkpoints on SIGINT
            stopping.append(signum)
            if process.poll() is None:
                process.send_signal(signal.SIGINT)

        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, stop)
        newest = -1 if pushed is None else pushed
        held = run_dir.with_name(f".{run_dir.name}.held")  # checkpoints the run has rotated away
        last_push = time.monotonic()
        while process.poll() is None:
            time.sleep(HOLD_S)
            run_snapshot.hold_checkpoints(run_dir, held, newest)
            if time.monotonic() - last_push < POLL_S:
                continue
            last_push = time.monotonic()
            found = run_snapshot.consistent_snapshot(run_dir, config, newest, held)
            if not store.push(args.run, owner, steps_done(run_dir), found):
                log.warning("%s: the run was given to another attempt: stopping this one", args.run)
                process.kill()
                process.wait()
                return 0
            if found is not None:
                newest = found[0]
                log.info("%s: snapshot of step %d pushed (%d bytes)", args.run, newest, len(found[1]))
    code = process.returncode
    total = config.pretrain_steps + config.training_steps
    done = steps_done(run_dir)
    if code == 0 and done >= total:
        state, detail = grid_store.FINISHED, ""
    elif stopping:
        state, detail = grid_store.STOPPED, f"stopped at step {done} (signal {stopping[0]})"
    else:
        tail = log_tail(run_dir / "train.log")
        state, detail = grid_store.FAILED, f"muzero train exit code {code}:\n{tail}"
    final = run_snapshot.pack(run_dir)  # the process has ended: its files are whole
    accepted = store.push(args.run, owner, done, (checkpoint_step(run_dir) or done, final), final=state,
                          exit_code=code, detail=detail)
    log.info("%s: %s (exit code %d)%s", args.run, state, code,
             "" if accepted else "; not accepted: the run is another attempt's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
