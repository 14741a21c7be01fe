"""A redis-server of our own, for `muzero up` (and for the tests).

It listens on loopback only, on a free port, and keeps its append-only file in the run's folder,
so a run resumed from the same folder finds its games again. One redis-server at a time per
folder: it holds the folder's lock (folder_lock.py) for as long as it lives, and a second one
waits for it to end or is refused, so two never write one append-only file. It dies with the
process that started it (parent_death.py: SIGTERM, so it flushes its file first). A password,
when given, goes in a config file only its owner can read, not on the command line (where `ps`
shows it to every local user)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import redis

from services.runtime.folder_lock import FolderLock, FolderLocked
from services.runtime.parent_death import die_with_parent
from services.runtime.ports import free_port

LOCK_FILE = "redis.lock"
CONFIG_FILE = "redis.conf"  # 0600: the password
LOCK_WAIT_S = 15.0  # for a redis-server still on the folder (its parent just died) to end

INSTALL_HINT = ("install one (Debian/Ubuntu: apt-get install redis-server; macOS: brew install "
                "redis), or pass --redis-url of a Redis that runs")


def ping(url: str, timeout: float = 2.0) -> str | None:
    """None when a Redis answers at `url` within `timeout` seconds, else what went wrong."""
    client = redis.Redis.from_url(url, socket_connect_timeout=timeout, socket_timeout=timeout)
    try:
        client.ping()
        return None
    except redis.RedisError as exc:
        return f"{type(exc).__name__}: {exc}"
    finally:
        client.close()


class LocalRedis:
    """`redis-server` on 127.0.0.1:<free port>, its files in `directory`; `stop()` ends it."""

    def __init__(self, directory: Path, appendonly: bool = True, password: str | None = None,
                 fsync: str = "everysec", inherit_fds: tuple[int, ...] = ()) -> None:
        """`inherit_fds`: descriptors redis-server keeps open too (`muzero up`'s run-folder lock,
        so that the folder stays locked until this server has ended as well)."""
        if shutil.which("redis-server") is None:
            raise RuntimeError(f"redis-server is not installed: {INSTALL_HINT}")
        self.directory = directory
        self.directory.mkdir(parents=True, exist_ok=True)
        self.port = free_port()
        self.appendonly = appendonly
        self.password = password
        self.fsync = fsync
        self.inherit_fds = inherit_fds
        self.lock = FolderLock(directory / LOCK_FILE)
        self.process: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        auth = f":{self.password}@" if self.password else ""
        return f"redis://{auth}127.0.0.1:{self.port}/0"

    @property
    def exited(self) -> bool:
        """Started, and no longer running."""
        return self.process is not None and self.process.poll() is not None

    def client(self) -> redis.Redis:
        return redis.Redis.from_url(self.url)

    def _config_file(self) -> Path:
        """The settings that must not be on the command line, in a file only we can read."""
        path = self.directory / CONFIG_FILE
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.fchmod(fd, 0o600)  # an older file may have had other modes
        with os.fdopen(fd, "w") as f:
            f.write(f"requirepass {self.password}\n" if self.password else "")
        return path

    def launch(self) -> subprocess.Popen:
        """Starts redis-server without waiting for it (a restart: replay waits for Redis itself).
        Same port and folder each time, so a restarted server loads the same append-only file.
        Raises RuntimeError when another redis-server holds the folder (after LOCK_WAIT_S)."""
        try:  # kept across restarts: held from the first start until stop()
            self.lock.acquire(LOCK_WAIT_S, "a redis-server")
        except FolderLocked as exc:
            raise RuntimeError(f"another redis-server runs on the data in {self.directory}: {exc}") from None
        assert self.lock.fd is not None
        command = ["redis-server", str(self._config_file()), "--port", str(self.port),
                   "--bind", "127.0.0.1", "--save", "", "--dir", str(self.directory),
                   "--appendonly", "yes" if self.appendonly else "no", "--appendfsync", self.fsync,
                   "--logfile", str(self.directory / "redis.log")]
        self.process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True,  # Ctrl-C reaches us, not it
                                        pass_fds=(self.lock.fd, *self.inherit_fds),
                                        preexec_fn=die_with_parent(signal.SIGTERM))
        return self.process

    def start(self, timeout: float = 20.0) -> LocalRedis:
        process = self.launch()
        deadline = time.monotonic() + timeout
        while (problem := ping(self.url, 1.0)) is not None:
            if process.poll() is not None:
                raise RuntimeError(f"redis-server exited with code {process.returncode}: see "
                                   f"{self.directory / 'redis.log'}")
            if time.monotonic() > deadline:
                self.kill()
                raise RuntimeError(f"redis-server on port {self.port} did not answer in {timeout:.0f} s "
                                   f"({problem}); see {self.directory / 'redis.log'}")
            time.sleep(0.05)
        return self

    def stop(self, timeout: float = 10.0) -> None:
        """SIGTERM: Redis flushes its append-only file and exits."""
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            self.process.send_signal(signal.SIGCONT)  # a frozen server would never see the SIGTERM
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.kill()
        if self.process is None or self.process.poll() is not None:
            self.lock.release()

    def kill(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.kill()
            self.process.wait(10)
        self.lock.release()
