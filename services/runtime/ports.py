"""Free loopback ports for the processes `muzero up` (and the tests) start.

They are picked below the kernel's ephemeral range (where outgoing connections take their source
ports): a port from inside it, free when picked, can be taken by any client socket before a
restarted service binds it again, and the restart then fails."""

from __future__ import annotations

import random
import socket
import threading
from pathlib import Path

_handed_out: set[int] = set()
_handed_out_lock = threading.Lock()
_rng = random.Random()
LOWEST = 10000  # below: ports that well-known servers use
EPHEMERAL_RANGE_FILE = Path("/proc/sys/net/ipv4/ip_local_port_range")


def ephemeral_range() -> tuple[int, int]:
    """The kernel's range for source ports of outgoing connections (Linux's default if unknown)."""
    try:
        low, high = map(int, EPHEMERAL_RANGE_FILE.read_text().split())
        return low, high
    except (OSError, ValueError):
        return 32768, 60999


def _bindable(port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_port() -> int:
    """A loopback port free now, outside the ephemeral range where there is room, and never
    returned before by this process (two services would otherwise share it)."""
    low, high = ephemeral_range()
    outside = [(LOWEST, low - 1), (high + 1, 65535)]
    outside = [(a, b) for a, b in outside if b - a >= 1000]
    with _handed_out_lock:
        for _ in range(200 if outside else 0):
            a, b = _rng.choice(outside)
            port = _rng.randint(a, b)
            if port not in _handed_out and _bindable(port):
                _handed_out.add(port)
                return port
        while True:  # no room outside the range (or all taken): any port the kernel gives
            with socket.socket() as s:
                s.bind(("127.0.0.1", 0))
                port = s.getsockname()[1]
            if port not in _handed_out:
                _handed_out.add(port)
                return port


__all__ = ["ephemeral_range", "free_port"]
