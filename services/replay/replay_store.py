"""Redis as the durable store of games and priorities.

Layout under a key prefix P (one run per prefix; standalone Redis):
  P:game:<id>   hash: the game's arrays as raw little-endian bytes, plus its scalars
  P:prio:<id>   string: float32 |error| priorities, one per position (SETRANGE updates one)
  P:order       list: stored game ids, oldest first (window eviction pops from the left)
  P:keys        hash: game key -> id, so that a retried AddGames stores nothing twice
  P:positions   counter: the stored games' positions (sum of their `length`), for the position cap
  P:next_id     counter; P:counters hash of totals; P:fingerprint the run's config fingerprint
  P:index_epoch counter: index rebuilds, so that each index numbers its positions apart (replay.py)
  P:probe       string: what the replay's health loop writes to learn that Redis takes writes
  P:schedule    hash: the run schedule's counts (muzero_core/schedule.py), which a restarted
                replay goes on from as `muzero train --resume` does from its checkpoint

A game is written, indexed and the window trimmed (oldest first, beyond max_games games or
max_positions positions) by one Lua script, so a crash leaves either the whole game or none of
it. Nothing is pickled: arrays are bytes, scalars are strings."""

from __future__ import annotations

import json
import logging
import re
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import redis
from redis.backoff import EqualJitterBackoff
from redis.retry import Retry

from muzero_core.game import GameRecord

log = logging.getLogger("muzero.replay_store")

# P:positions, counted from the stored games when it is missing: a Redis written before the
# counter existed (or one whose counter was deleted) is capped correctly from its first write.
STORED_POSITIONS_LUA = """
local function stored_positions(p)
  local n = redis.call('GET', p .. ':positions')
  if n then return tonumber(n) end
  local total = 0
  for _, id in ipairs(redis.call('LRANGE', p .. ':order', 0, -1)) do
    total = total + (tonumber(redis.call('HGET', p .. ':game:' .. id, 'length')) or 0)
  end
  redis.call('SET', p .. ':positions', total)
  return total
end
"""

STORED_POSITIONS = STORED_POSITIONS_LUA + "return stored_positions(KEYS[1])\n"

# ARGV[14] max games, ARGV[15] max positions (0: no cap). The eviction rule is
# muzero_core.replay_buffer.over_window's: the oldest go while either limit is exceeded, never the
# game just written, so one longer than the cap is stored alone (refusing it would leave its actor
# retrying for ever; its length is bounded by the time limit, so memory stays bounded).
ADD_GAME = STORED_POSITIONS_LUA + """
local p = KEYS[1]
local existing = redis.call('HGET', p .. ':keys', ARGV[1])
if existing then return {0, tonumber(existing)} end
local positions = stored_positions(p) + tonumber(ARGV[7])  -- written back below
local id = redis.call('INCR', p .. ':next_id')
local g = p .. ':game:' .. id
redis.call('HSET', g, 'key', ARGV[1], 'observations', ARGV[2], 'actions', ARGV[3],
           'rewards', ARGV[4], 'policies', ARGV[5], 'root_values', ARGV[6], 'length', ARGV[7],
           'terminated', ARGV[8], 'bootstrap_value', ARGV[9], 'training_step', ARGV[10],
           'actor_id', ARGV[11], 'weights_version', ARGV[12])
redis.call('SET', p .. ':prio:' .. id, ARGV[13])
redis.call('HSET', p .. ':keys', ARGV[1], id)
redis.call('RPUSH', p .. ':order', id)
redis.call('HINCRBY', p .. ':counters', 'games_added_total', 1)
redis.call('HINCRBY', p .. ':counters', 'positions_added_total', tonumber(ARGV[7]))
local result = {1, id}
local max_games, max_positions = tonumber(ARGV[14]), tonumber(ARGV[15])
local games = redis.call('LLEN', p .. ':order')
while games > 1 and (games > max_games or (max_positions > 0 and positions > max_positions)) do
  local old = redis.call('LPOP', p .. ':order')
  local old_fields = redis.call('HMGET', p .. ':game:' .. old, 'key', 'length')
  redis.call('DEL', p .. ':game:' .. old, p .. ':prio:' .. old)
  if old_fields[1] then redis.call('HDEL', p .. ':keys', old_fields[1]) end
  positions = positions - (tonumber(old_fields[2]) or 0)
  games = games - 1
  table.insert(result, tonumber(old))
end
redis.call('SET', p .. ':positions', positions)
return result
"""

# 0: evicted, 1: written, 2: refused, the stored targets come from newer weights (checked here,
# in the same atomic step as the write, so two reanalysers racing cannot undo each other)
UPDATE_TARGETS = """
local stored = redis.call('HGET', KEYS[1], 'training_step')
if not stored then return 0 end
if tonumber(stored) > tonumber(ARGV[4]) then return 2 end
redis.call('HSET', KEYS[1], 'policies', ARGV[1], 'root_values', ARGV[2], 'bootstrap_value', ARGV[3],
           'training_step', ARGV[4])
return 1
"""

# SETRANGE creates a missing key: checked in the same atomic step, so that a priority update
# racing an eviction cannot recreate P:prio:<id> of a game that is gone (an orphan for ever).
# ARGV[1] game ids and ARGV[2] byte offsets, decimal and space-separated; ARGV[3] the float32
# bytes, 4 per position. Three arguments whatever the batch size: building and packing three
# per position (384 at batch 128) cost the replay more CPU than sampling the batch.
# Returns the positions written.
UPDATE_PRIORITIES = """
local p = KEYS[1]
local values = ARGV[3]
local offsets = {}
for o in string.gmatch(ARGV[2], '%d+') do offsets[#offsets + 1] = tonumber(o) end
local written, i = 0, 0
for id in string.gmatch(ARGV[1], '%d+') do
  i = i + 1
  local key = p .. ':prio:' .. id
  if redis.call('EXISTS', key) == 1 then
    redis.call('SETRANGE', key, offsets[i], string.sub(values, 4 * i - 3, 4 * i))
    written = written + 1
  end
end
return written
"""

TARGETS_UPDATED, TARGETS_EVICTED, TARGETS_STALE = "updated", "evicted", "stale"
_TARGET_OUTCOMES = {0: TARGETS_EVICTED, 1: TARGETS_UPDATED, 2: TARGETS_STALE}


class StoreUnavailable(ConnectionError):
    """Redis cannot be reached (or answered with an error): retry later."""
    reason = "redis_unreachable"  # the health problem it is reported as


class StoreFull(StoreUnavailable):
    """Redis refused a write: it is at maxmemory (with an eviction policy that keeps keys)."""
    reason = "redis_full"


class StoreReadOnly(StoreUnavailable):
    """Redis is a replica (REPLICAOF, or a failover demoted it): it answers reads, refuses writes."""
    reason = "redis_readonly"


class StorePersistenceFailed(StoreUnavailable):
    """Redis refuses writes (MISCONF) because it cannot persist them: its RDB snapshot or its
    append-only file failed (a full or unwritable disk) and stop-writes-on-bgsave-error is on."""
    reason = "redis_misconfigured_persistence"


# a MISCONF error, alone or inside a pipeline's ("Command # 1 (...) of pipeline caused error: ...")
_MISCONF = re.compile(r"(^|error: )MISCONF ")
_PIPELINE_PREFIX = re.compile(r"^Command # \d+ \(.*\) of pipeline caused error: ", re.DOTALL)


def _said(exc: Exception) -> str:
    """What Redis said, without the pipelined command (which quotes a game's bytes)."""
    return _PIPELINE_PREFIX.sub("", str(exc))[:500]


class FingerprintMismatch(RuntimeError):
    """Redis holds games of a run with a different config under this prefix."""


@dataclass(frozen=True)
class OrderTail:
    """What the end of P:order looks like: its length, its last entry and P:next_id, raw (an
    entry written by hand may not be a number). The index is right when these match its own."""
    length: int
    last: bytes | None
    next_id: bytes | None


@dataclass
class AddResult:
    stored: bool  # False: a game with this key was already stored
    game_id: int
    evicted: list[int]


def _f32(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype="<f4").tobytes()


class RedisReplayStore:
    def __init__(self, url: str, prefix: str, max_games: int, observation_dim: int,
                 action_count: int, max_positions: int = 0) -> None:
        self.prefix = prefix
        self.max_games = max_games
        self.max_positions = max_positions  # 0: no cap beyond max_games
        self.observation_dim = observation_dim
        self.action_count = action_count
        self.client = redis.Redis.from_url(
            url, socket_timeout=10, socket_connect_timeout=5, health_check_interval=10,
            retry=Retry(EqualJitterBackoff(cap=1.0, base=0.05), 3),  # jitter: replicas do not retry in step
            retry_on_error=[redis.ConnectionError, redis.TimeoutError])
        self._add = self.client.register_script(ADD_GAME)
        self._update_targets = self.client.register_script(UPDATE_TARGETS)
        self._update_priorities = self.client.register_script(UPDATE_PRIORITIES)
        self._stored_positions = self.client.register_script(STORED_POSITIONS)

    def _key(self, *parts: object) -> str:
        return ":".join([self.prefix, *map(str, parts)])

    def _call(self, fn, *args):
        try:
            return fn(*args)
        except redis.exceptions.OutOfMemoryError as exc:
            raise StoreFull(f"Redis is out of memory ({exc}): free memory or raise its maxmemory") from exc
        except redis.exceptions.ReadOnlyError as exc:
            raise StoreReadOnly(f"Redis is a read-only replica ({_said(exc)}): point --redis-url at the "
                                "primary, or run REPLICAOF NO ONE on it") from exc
        except (redis.ConnectionError, redis.TimeoutError, redis.BusyLoadingError) as exc:
            raise StoreUnavailable(f"Redis unavailable: {exc}") from exc
        except redis.ResponseError as exc:
            if _MISCONF.search(str(exc)):
                raise StorePersistenceFailed(
                    f"Redis refuses writes, it cannot persist them ({_said(exc)}): fix its disk (see its "
                    "log and INFO persistence)") from exc
            raise

    def ping(self) -> str | None:
        """None when Redis answers, else what went wrong (connection refused, bad password...)."""
        try:
            self.client.ping()
            return None
        except redis.RedisError as exc:
            return f"{type(exc).__name__}: {exc}"

    def check_writable(self) -> None:
        """Raises the StoreUnavailable that says why Redis takes no writes now (unreachable, a
        replica, a persistence error, full), else returns: a real write, since a replica or a
        MISCONF Redis answers reads (and, as a replica, PING) as if all were well."""
        self._call(self.client.set, self._key("probe"), repr(time.time()), 60)

    def fingerprint_state(self, fingerprint: dict) -> str:
        """'ours', 'missing' (Redis lost it: wiped, or a new server without our files) or
        'foreign' (another run's fingerprint under this prefix)."""
        stored = self._call(self.client.get, self._key("fingerprint"))
        if stored is None:
            return "missing"
        ours = stored.decode(errors="replace") == json.dumps(fingerprint, sort_keys=True)
        return "ours" if ours else "foreign"

    def order_tail(self) -> OrderTail:
        """LLEN and LINDEX -1 of P:order and P:next_id, at one instant (MULTI)."""
        def read() -> list:
            pipe = self.client.pipeline(transaction=True)
            pipe.llen(self._key("order"))
            pipe.lindex(self._key("order"), -1)
            pipe.get(self._key("next_id"))
            return pipe.execute()
        length, last, next_id = self._call(read)
        return OrderTail(int(length), last, next_id)

    def next_index_epoch(self, after: int | None) -> int:
        """A number no earlier index of this prefix had (0 for the first): INCR of P:index_epoch,
        above `after` (this process's last) where Redis lost the counter (a wiped Redis)."""
        epoch = int(self._call(self.client.incr, self._key("index_epoch"))) - 1
        if after is not None and epoch <= after:
            epoch = after + 1
            self._call(self.client.set, self._key("index_epoch"), epoch + 1)
        return epoch

    def claim_fingerprint(self, fingerprint: dict) -> None:
        """Record the run's fingerprint, or refuse if the prefix holds another run's games."""
        text = json.dumps(fingerprint, sort_keys=True)
        key = self._key("fingerprint")
        self._call(self.client.setnx, key, text)
        stored = self._call(self.client.get, key).decode()
        if stored != text:
            theirs = json.loads(stored)
            diff = [f"{k}: stored {theirs.get(k)!r}, here {v!r}" for k, v in fingerprint.items()
                    if theirs.get(k) != v]
            raise FingerprintMismatch(f"Redis prefix '{self.prefix}' holds another run's games "
                                      f"({'; '.join(diff)}); use another --redis-prefix")

    def add_games(self, games: list[tuple[str, GameRecord, str, int]]) -> list[AddResult]:
        """Store (key, game, actor_id, weights_version, ...) tuples; each one all or nothing."""
        calls = []
        for key, game, actor_id, version, *_ in games:  # the replay adds its value targets
            raw_priorities = game.priorities if game.priorities is not None else np.zeros(game.length)
            calls.append((
                key, _f32(game.observations), np.ascontiguousarray(game.actions, "<i8").tobytes(),
                _f32(game.rewards), _f32(game.policies), _f32(game.root_values), game.length,
                int(game.terminated), repr(float(game.bootstrap_value)), game.training_step,
                actor_id, version, _f32(raw_priorities), self.max_games, self.max_positions))

        def execute() -> list:
            # EVALSHA straight away: a pipelined registered script would first ask Redis whether
            # it knows the script (SCRIPT EXISTS), one more round trip per group of games
            pipe = self.client.pipeline(transaction=False)
            for args in calls:
                pipe.evalsha(self._add.sha, 1, self.prefix, *args)
            return pipe.execute()
        try:
            replies = self._call(execute)
        except redis.exceptions.NoScriptError:
            # a restarted (or flushed) Redis forgot the script; nothing of this group ran, since
            # every call in it named the same unknown script: load it and send the group again
            self._call(self.client.script_load, ADD_GAME)
            replies = self._call(execute)
        return [AddResult(bool(r[0]), int(r[1]), [int(x) for x in r[2:]]) for r in replies]

    def stored_positions(self) -> int:
        """The positions of the stored games, from P:positions (counted first where it is missing:
        a Redis written by older code)."""
        return int(self._call(self._stored_positions, [self.prefix]))

    def game_ids(self, on_bad_entry: Callable[[bytes], None] | None = None) -> list[int]:
        """The ids in P:order, oldest first. An entry that is no game id (written by hand, or by
        something else) is passed to `on_bad_entry` and skipped (raised without one), so that one
        bad entry cannot stop the replay at every start."""
        ids = []
        for raw in self._call(self.client.lrange, self._key("order"), 0, -1):
            if raw.isdigit() and len(raw) < 19:  # ids INCR hands out: decimal, positive, int64
                ids.append(int(raw))
            elif on_bad_entry is None:
                raise ValueError(f"{self._key('order')} holds {raw[:40]!r}, not a game id")
            else:
                on_bad_entry(raw)
        return ids

    def load(self, chunk: int = 256, on_undecodable: Callable[[int, Exception], None] | None = None,
             on_bad_entry: Callable[[bytes], None] | None = None) -> Iterator[tuple[int, GameRecord]]:
        """Every stored game, oldest first, with its stored priorities. A game whose fields do not
        decode is passed to `on_undecodable` and skipped (raised without one); so is an entry of
        the order list that is no game id, to `on_bad_entry`."""
        ids = self.game_ids(on_bad_entry)
        for start in range(0, len(ids), chunk):
            part = ids[start:start + chunk]
            pipe = self.client.pipeline(transaction=False)
            for gid in part:
                pipe.hgetall(self._key("game", gid))
                pipe.get(self._key("prio", gid))
            replies = self._call(pipe.execute)
            for gid, fields, prio in zip(part, replies[::2], replies[1::2]):
                if not fields:  # evicted between LRANGE and HGETALL
                    continue
                try:
                    game = self._decode(fields, prio)
                except (KeyError, ValueError) as exc:
                    if on_undecodable is None:
                        raise
                    on_undecodable(gid, exc)
                    continue
                yield gid, game

    def _decode(self, f: dict[bytes, bytes], prio: bytes | None) -> GameRecord:
        t = int(f[b"length"])
        game = GameRecord(
            observations=np.frombuffer(f[b"observations"], "<f4").reshape(t + 1, self.observation_dim).copy(),
            actions=np.frombuffer(f[b"actions"], "<i8").copy(),
            rewards=np.frombuffer(f[b"rewards"], "<f4").copy(),
            policies=np.frombuffer(f[b"policies"], "<f4").reshape(t, self.action_count).copy(),
            root_values=np.frombuffer(f[b"root_values"], "<f4").copy(),
            terminated=bool(int(f[b"terminated"])), bootstrap_value=float(f[b"bootstrap_value"]),
            training_step=int(f[b"training_step"]),
            priorities=np.frombuffer(prio, "<f4").astype(np.float32) if prio else None)
        return game

    def update_priorities(self, game_ids: np.ndarray, offsets: np.ndarray, values: np.ndarray) -> int:
        """Write priorities of positions whose game is still stored; returns how many."""
        if not len(game_ids):
            return 0
        ids = " ".join(map(str, np.asarray(game_ids, np.int64).tolist()))
        byte_offsets = " ".join(map(str, (4 * np.asarray(offsets, np.int64)).tolist()))
        return int(self._call(self._update_priorities, [self.prefix], [ids, byte_offsets, _f32(values)]))

    def update_targets(self, game_id: int, policies: np.ndarray, root_values: np.ndarray,
                       bootstrap_value: float, training_step: int) -> str:
        """Fresh targets for a stored game: TARGETS_UPDATED, or TARGETS_EVICTED (nothing is
        recreated), or TARGETS_STALE (the stored ones come from newer weights and stay)."""
        done = self._call(self._update_targets, [self._key("game", game_id)],
                          [_f32(policies), _f32(root_values), repr(float(bootstrap_value)), training_step])
        return _TARGET_OUTCOMES[int(done)]

    def save_schedule(self, counts: dict[str, dict[str, float]]) -> None:
        """The schedule's counts (`RunSchedule.counts`), as one hash of section.name fields."""
        fields = {f"{section}.{name}": repr(float(value)) for section, values in counts.items()
                  for name, value in values.items()}
        self._call(lambda: self.client.hset(self._key("schedule"), mapping=fields))

    def load_schedule(self) -> dict[str, dict[str, float]] | None:
        """What `save_schedule` wrote, or None (a new run, or one written before the counts were)."""
        raw = self._call(self.client.hgetall, self._key("schedule"))
        if not raw:
            return None
        counts: dict[str, dict[str, float]] = {}
        for field, value in raw.items():
            section, _, name = field.decode().partition(".")
            counts.setdefault(section, {})[name] = float(value)
        return counts

    def counters(self) -> dict[str, int]:
        raw = self._call(self.client.hgetall, self._key("counters"))
        return {k.decode(): int(v) for k, v in raw.items()}

    def clear(self) -> None:
        """Delete every key under the prefix (tests, and a user starting over)."""
        keys = list(self.client.scan_iter(match=f"{self.prefix}:*", count=1000))
        for start in range(0, len(keys), 1000):
            self.client.delete(*keys[start:start + 1000])
