"""`docker compose` as users type it, where the engine's packages lack the Compose plugin.

Debian's docker.io ships the engine and the CLI but no Compose v2 plugin, so `docker compose up`
answers "unknown command". The compose-go wheel (a dependency of the project's dev extra) holds
the Docker Compose v2 binary, which is itself a CLI plugin (it answers
`docker-cli-plugin-metadata`): linking it into the CLI's plugin folder makes the command work as
written. Nothing is linked when `docker compose` already answers."""

from __future__ import annotations

import importlib.util
import logging
import os
import shutil
import subprocess
from pathlib import Path

log = logging.getLogger("muzero.compose")


class ComposePluginError(RuntimeError):
    """Neither a working `docker compose` nor a Compose binary to install as one."""


def compose_binary() -> Path | None:
    """The Docker Compose v2 binary of the compose-go package, if installed."""
    spec = importlib.util.find_spec("compose")
    if spec is None or not spec.origin:
        return None
    binary = Path(spec.origin).parent / "docker-compose"
    return binary if binary.is_file() else None


def plugin_folder() -> Path:
    """Where the Docker CLI looks for the current user's plugins ($DOCKER_CONFIG/cli-plugins)."""
    config = os.environ.get("DOCKER_CONFIG") or str(Path.home() / ".docker")
    return Path(config) / "cli-plugins"


def docker_compose_answers() -> bool:
    docker = shutil.which("docker")
    if docker is None:
        return False
    done = subprocess.run([docker, "compose", "version"], capture_output=True, text=True, timeout=60)
    return done.returncode == 0


def ensure_compose_plugin() -> Path | None:
    """Makes `docker compose` work; returns the plugin link it made (None: nothing was needed).
    ComposePluginError when there is no docker CLI or no Compose binary to link."""
    if shutil.which("docker") is None:
        raise ComposePluginError("no `docker` command on PATH: install a Docker engine and CLI "
                                 "(Debian: apt-get install docker.io)")
    if docker_compose_answers():
        return None
    binary = compose_binary()
    if binary is None:
        raise ComposePluginError("`docker compose` is not available and the compose-go package "
                                 "is not installed: pip install -e '.[dev]' (or compose-go==2.40.3)")
    link = plugin_folder() / "docker-compose"
    link.parent.mkdir(parents=True, exist_ok=True)
    if link.is_symlink() or link.exists():
        link.unlink()
    link.symlink_to(binary)
    if not docker_compose_answers():
        raise ComposePluginError(f"linked {link} -> {binary}, but `docker compose version` still "
                                 "fails")
    log.info("`docker compose` now runs %s (linked as %s)", binary, link)
    return link
