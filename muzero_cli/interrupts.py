"""Ctrl-C and SIGTERM as KeyboardInterrupt, for commands that checkpoint when interrupted.

Installed explicitly rather than left to Python's default: a process started in the background
by a non-interactive shell (`nohup muzero train ... &`) inherits an *ignored* SIGINT, and Python
then never raises KeyboardInterrupt for it; SIGTERM (`kill`, `docker stop`) would end the
process at once, without its checkpoint. A handled signal is also reset to the default in the
children it starts, so that a grid's runs can be interrupted in turn."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from typing import Any

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


@contextlib.contextmanager
def stop_signals_interrupt() -> Iterator[None]:
    """SIGINT and SIGTERM raise KeyboardInterrupt in the main thread inside this block."""
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
