"""What a Swarm grid keeps in its Redis: each run's config, its state, and its last snapshot.

The manager's `muzero experiment --swarm` (swarm_grid) registers every run and starts a Swarm job
per attempt; the job (swarm_job, in a container on a worker) claims its run, pushes progress and a
snapshot of its folder at every checkpoint, and its outcome at the end. Redis lives on the
manager, so a run's last snapshot outlives the worker that made it.

Fencing: each attempt is numbered by the client, and each job that starts claims the run with
its own task id. A push counts only from the run's current owner, so a job on a node the grid
gave up on (cut off, then back) cannot overwrite the snapshot or the outcome of the attempt that
replaced it, and a run is counted once.

    <prefix>:run:<key>            hash: config, total_steps, attempt, owner, node, state, step,
                                  snapshot_step, exit_code, detail, updated
    <prefix>:run:<key>:snapshot   the newest snapshot (run_snapshot's tar.gz)
"""

from __future__ import annotations

from dataclasses import dataclass

import redis

QUEUED, RUNNING, FINISHED, FAILED, STOPPED = "queued", "running", "finished", "failed", "stopped"
FINAL_STATES = (FINISHED, FAILED, STOPPED)

# `updated` is Redis's own clock (TIME): the client compares it with Redis's clock too, so the
# machines' clocks need not agree
NOW = "local t = redis.call('TIME'); local now = t[1] .. '.' .. string.format('%06d', tonumber(t[2]))"
CLAIM = NOW + """
if redis.call('HGET', KEYS[1], 'attempt') ~= ARGV[1] then return 0 end
local state = redis.call('HGET', KEYS[1], 'state')
if state == 'finished' or state == 'failed' or state == 'stopped' then return 0 end
redis.call('HSET', KEYS[1], 'owner', ARGV[2], 'node', ARGV[3], 'state', 'running', 'updated', now)
return 1
"""
# ARGV: owner, step, snapshot step ('' without a snapshot), final state ('' while running),
# exit code, detail, the snapshot's bytes
PUSH = NOW + """
if redis.call('HGET', KEYS[1], 'owner') ~= ARGV[1] then return 0 end
if redis.call('HGET', KEYS[1], 'state') ~= 'running' then return 0 end
if ARGV[3] ~= '' then
  redis.call('SET', KEYS[2], ARGV[7])
  redis.call('HSET', KEYS[1], 'snapshot_step', ARGV[3])
end
redis.call('HSET', KEYS[1], 'step', ARGV[2], 'updated', now)
if ARGV[4] ~= '' then
  redis.call('HSET', KEYS[1], 'state', ARGV[4], 'exit_code', ARGV[5], 'detail', ARGV[6])
end
return 1
"""
# a new attempt, unless the run has finished (its outcome may have come in since the client
# looked): returns the attempt's number, or 0
NEW_ATTEMPT = NOW + """
if redis.call('HGET', KEYS[1], 'state') == 'finished' then return 0 end
local attempt = redis.call('HINCRBY', KEYS[1], 'attempt', 1)
redis.call('HSET', KEYS[1], 'state', 'queued', 'owner', '', 'node', '', 'detail', '', 'updated', now)
return attempt
"""
DETAIL_CHARS = 2000


@dataclass(frozen=True)
class RunRecord:
    """A run's hash as read back (everything but the snapshot's bytes)."""
    key: str
    attempt: int
    owner: str
    node: str
    state: str
    step: int
    snapshot_step: int | None
    exit_code: int | None
    detail: str
    updated: float  # when the job (or the client) last wrote the record, by Redis's clock

    @classmethod
    def parse(cls, key: str, fields: dict[bytes, bytes]) -> RunRecord:
        text = {k.decode(): v.decode(errors="replace") for k, v in fields.items() if k != b"config"}

        def number(name: str) -> int | None:
            return int(text[name]) if text.get(name, "").lstrip("-").isdigit() else None

        return cls(key, number("attempt") or 0, text.get("owner", ""), text.get("node", ""),
                   text.get("state", QUEUED), number("step") or 0, number("snapshot_step"),
                   number("exit_code"), text.get("detail", ""), float(text.get("updated") or 0))


class GridStore:
    def __init__(self, client: redis.Redis, grid_id: str) -> None:
        self.client = client
        self.prefix = f"muzero-grid:{grid_id}"
        self._claim = client.register_script(CLAIM)
        self._push = client.register_script(PUSH)
        self._new_attempt = client.register_script(NEW_ATTEMPT)

    @classmethod
    def connect(cls, url: str, grid_id: str) -> GridStore:
        return cls(redis.Redis.from_url(url, socket_timeout=30, socket_connect_timeout=10), grid_id)

    def _key(self, run: str) -> str:
        return f"{self.prefix}:run:{run}"

    # the client's side ----------------------------------------------------------------------
    def register(self, run: str, config_yaml: str, total_steps: int,
                 snapshot: tuple[int, bytes] | None) -> None:
        """The run's config; `snapshot` (the local folder's, to resume from) replaces the stored
        one only when it is newer."""
        key = self._key(run)
        self.client.hset(key, mapping={"config": config_yaml, "total_steps": total_steps})
        stored = self.record(run).snapshot_step
        if snapshot is not None and (stored is None or snapshot[0] > stored):
            pipe = self.client.pipeline()
            pipe.set(f"{key}:snapshot", snapshot[1])
            pipe.hset(key, "snapshot_step", snapshot[0])
            pipe.execute()

    def new_attempt(self, run: str) -> int:
        """The next attempt's number (whatever job held the run loses it), or 0 if the run has
        finished meanwhile."""
        return int(self._new_attempt(keys=[self._key(run)]))

    def now(self) -> float:
        """Redis's clock, which `updated` is written in."""
        seconds, micros = self.client.time()
        return seconds + micros / 1e6

    def record(self, run: str) -> RunRecord:
        return RunRecord.parse(run, self.client.hgetall(self._key(run)))

    def records(self, runs: list[str]) -> dict[str, RunRecord]:
        pipe = self.client.pipeline()
        for run in runs:
            pipe.hgetall(self._key(run))
        return {run: RunRecord.parse(run, fields) for run, fields in zip(runs, pipe.execute())}

    def snapshot(self, run: str) -> bytes | None:
        return self.client.get(f"{self._key(run)}:snapshot")

    # the job's side -------------------------------------------------------------------------
    def config(self, run: str) -> str:
        """The run's config, as YAML (the grid's, with this invocation's --steps and --set)."""
        config = self.client.hget(self._key(run), "config")
        if config is None:
            raise KeyError(f"{self._key(run)}: no such run registered")
        return config.decode()

    def claim(self, run: str, attempt: int, owner: str, node: str) -> bool:
        return bool(self._claim(keys=[self._key(run)], args=[attempt, owner, node]))

    def push(self, run: str, owner: str, step: int, snapshot: tuple[int, bytes] | None = None,
             final: str = "", exit_code: int = 0, detail: str = "") -> bool:
        """Progress, a snapshot, or the outcome; False if this job no longer owns the run."""
        snapshot_step, blob = snapshot if snapshot is not None else ("", b"")
        key = self._key(run)
        if len(detail) > DETAIL_CHARS:  # its first line and its end (a traceback's last lines)
            first = detail.split("\n", 1)[0][:200]
            detail = f"{first}\n...\n{detail[-(DETAIL_CHARS - len(first) - 5):]}"
        return bool(self._push(keys=[key, f"{key}:snapshot"],
                               args=[owner, step, snapshot_step, final, exit_code, detail, blob]))
