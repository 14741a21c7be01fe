"""The password of a run's own redis-server: made once per run folder, kept in a file only its
owner can read (DIR/redis/password), so that a restart on the folder uses the same one and no
other local user can read or write the run's games."""

from __future__ import annotations

import os
import secrets
from pathlib import Path

PASSWORD_FILE = "password"


def run_password(directory: Path) -> str:
    path = directory / PASSWORD_FILE
    directory.mkdir(parents=True, exist_ok=True)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        os.chmod(path, 0o600)
        password = path.read_text().strip()
        if password:
            return password
        fd = os.open(path, os.O_WRONLY | os.O_TRUNC)
    password = secrets.token_hex(24)  # hex: nothing a URL or redis.conf would need quoted
    with os.fdopen(fd, "w") as f:
        f.write(password + "\n")
    return password
