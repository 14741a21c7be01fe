"""Which replay shard is where, and which one an actor pushes to: the part of sharding that
every service's flags need, kept free of heavy imports (the CLI parses these flags at every
start, container health probes included)."""

from __future__ import annotations

import hashlib


def replay_addresses(value: str) -> list[str]:
    """`host:port[,host:port...]`: one replay, or the shards of one, in a fixed order."""
    addresses = [a.strip() for a in value.split(",")]
    if not all(addresses):
        raise ValueError(f"replay address list '{value}' has an empty entry")
    if len(set(addresses)) != len(addresses):
        raise ValueError(f"replay address list '{value}' names a shard twice")
    return addresses


def shard_for(actor_id: str, shards: int) -> int:
    """The shard an actor pushes to: stable across restarts and processes (not Python's hash;
    not crc32 either, whose low bits put actor-0..actor-3 all on one of two shards)."""
    digest = hashlib.blake2b(actor_id.encode(), digest_size=8).digest()
    return int.from_bytes(digest, "little") % shards
