"""An exclusive lock on a folder's data, held for as long as any process given its descriptor
lives (flock: the lock belongs to the open file, which every child it is passed to shares).

`muzero up` locks its run folder and hands the descriptor to every service and to its
redis-server; LocalRedis locks its data folder and hands it to its redis-server. So a second
`muzero up` on the folder, or a second redis-server on the same append-only file, waits for the
last process of the first to end (a SIGKILLed `up`'s children end within seconds: see
parent_death.py) and refuses if it does not. The file holds the pid that took the lock."""

from __future__ import annotations

import fcntl
import os
import time
from pathlib import Path


class FolderLocked(RuntimeError):
    """Another process holds the lock: the message names the file and the pid that took it."""


class FolderLock:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.fd: int | None = None

    @property
    def held(self) -> bool:
        return self.fd is not None

    def holder(self) -> str:
        try:
            return self.path.read_text().strip() or "unknown"
        except OSError:
            return "unknown"

    def acquire(self, wait_s: float, what: str) -> FolderLock:
        """Takes the lock, waiting up to `wait_s` for a holder to end; FolderLocked if it does
        not. `what`: what holds such a lock, for the message."""
        if self.fd is not None:
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o600)
        deadline = time.monotonic() + wait_s
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() >= deadline:
                    os.close(fd)
                    raise FolderLocked(f"{what} still holds {self.path} (taken by pid {self.holder()}; "
                                       f"waited {wait_s:.0f} s): stop it first") from None
                time.sleep(0.1)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def release(self) -> None:
        """Closes this process's descriptor: the lock ends once no child holds it either."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
