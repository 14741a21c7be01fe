"""`docker compose` as typed where the engine's packages have no Compose plugin (Debian's
docker.io): the set-up links the compose-go binary in as the CLI plugin."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from muzero_cli.compose_plugin import compose_binary, ensure_compose_plugin

pytestmark = pytest.mark.skipif(shutil.which("docker") is None, reason="no docker CLI here")


def docker_compose_version(env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(["docker", "compose", "version"], capture_output=True, text=True,
                          env=env, timeout=60)


def test_the_plugin_is_linked_where_the_cli_has_none(tmp_path: Path, monkeypatch) -> None:
    config = tmp_path / "docker-config"
    monkeypatch.setenv("DOCKER_CONFIG", str(config))
    env = {**os.environ, "DOCKER_CONFIG": str(config)}
    before = docker_compose_version(env)
    link = ensure_compose_plugin()
    if before.returncode == 0:  # a system-wide plugin answers: nothing to do, nothing linked
        assert link is None and not config.exists()
        return
    assert "compose" in before.stderr  # "unknown command: docker compose" or the like
    assert link == config / "cli-plugins" / "docker-compose"
    assert link.resolve() == compose_binary().resolve()
    after = docker_compose_version(env)
    assert after.returncode == 0 and "Docker Compose version v2" in after.stdout
    assert ensure_compose_plugin() is None  # the second call finds it working
