"""Which run a Redis key prefix belongs to: claimed by `muzero up` before anything is started, so
that two runs never share keys by accident.

Each run folder has a run id (OUT/run_id, made at its first start). The claim is P:run, set only
if absent (SET NX): {"run_id", "out", "host"}. A run finding its own id goes on (a restart on its
folder); another's is refused, named. A prefix holding games but no claim (written before runs
claimed prefixes, or by `muzero serve` alone) is refused on a shared Redis (it may be another
run's) and adopted on the run's own redis-server (whose data is this folder's by construction)."""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path

import redis

RUN_ID_FILE = "run_id"


class RunConflict(RuntimeError):
    """The prefix belongs to another run: the message names it and what to do."""


def run_id_of(out: Path) -> str:
    path = out / RUN_ID_FILE
    if path.is_file() and (text := path.read_text().strip()):
        return text
    out.mkdir(parents=True, exist_ok=True)
    run_id = uuid.uuid4().hex
    path.write_text(run_id + "\n")
    return run_id


def claim_key(prefix: str) -> str:
    return f"{prefix}:run"


def _holds_games(client: redis.Redis, prefix: str) -> bool:
    return bool(client.exists(f"{prefix}:order", f"{prefix}:fingerprint", f"{prefix}:next_id"))


def claim_prefixes(client: redis.Redis, prefixes: list[str], run_id: str, out: Path, shown_url: str,
                   own_redis: bool) -> None:
    """Claims every prefix for this run, or raises RunConflict (claiming none it had not held)."""
    mine = json.dumps({"run_id": run_id, "out": str(out.resolve()), "host": os.uname().nodename})
    taken: list[str] = []
    try:
        for prefix in prefixes:
            key = claim_key(prefix)
            had_games = _holds_games(client, prefix)
            if client.set(key, mine, nx=True):
                taken.append(key)
                if had_games and not own_redis:
                    raise RunConflict(
                        f"the Redis at {shown_url} holds games under the prefix {prefix!r} that no run "
                        f"claimed (another run's, from before runs claimed their prefix?): give "
                        f"--redis-prefix of your own; if they are this folder's, claim them with "
                        f"`redis-cli SET {key} '{mine}'`")
                continue
            raw = client.get(key)
            try:
                theirs = json.loads(raw or b"{}")
            except ValueError:
                theirs = {}
            if theirs.get("run_id") != run_id:
                raise RunConflict(
                    f"the prefix {prefix!r} in the Redis at {shown_url} belongs to another run (folder "
                    f"{theirs.get('out', '?')} on {theirs.get('host', '?')}, run id "
                    f"{theirs.get('run_id', '?')}): give --redis-prefix of your own, or --out that "
                    f"folder to resume that run")
    except BaseException:
        if taken:
            client.delete(*taken)
        raise
