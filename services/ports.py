"""Free loopback ports for the processes `muzero up` (and the tests) start."""

from __future__ import annotations

import socket
import threading

_handed_out: set[int] = set()
_handed_out_lock = threading.Lock()


def free_port() -> int:
    """A loopback port free now and never returned before by this process: the OS may hand the
    same free port out twice before anyone binds it, and two services would then share it."""
    with _handed_out_lock:
        while True:
            with socket.socket() as s:
                s.bind(("127.0.0.1", 0))
                port = s.getsockname()[1]
            if port not in _handed_out:
                _handed_out.add(port)
                return port


__all__ = ["free_port"]
