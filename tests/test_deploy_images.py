"""`muzero images` where it needs no engine: what it says, how it refuses, what it reads."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from muzero_cli import offline_images

BIN = Path(sys.executable).parent


def test_help_says_what_it_builds_and_what_grafana_does() -> None:
    result = subprocess.run([str(BIN / "muzero"), "images", "--help"], capture_output=True, text=True,
                            check=True, timeout=60)
    for words in ("debootstrap", "docker import", "--no-index", "Grafana", "--print-env", "--mirror"):
        assert words in result.stdout, words


def test_without_docker_it_says_so_and_fails(tmp_path) -> None:
    # a PATH with python and nothing else: no docker command
    (tmp_path / "python3").symlink_to(sys.executable)
    result = subprocess.run([str(BIN / "muzero"), "images"], capture_output=True, text=True, timeout=60,
                            env={**os.environ, "PATH": str(tmp_path)})
    assert result.returncode == 1
    assert "docker command is not installed" in result.stdout


def test_mirror_comes_from_apt_sources_of_either_format(tmp_path) -> None:
    deb822 = tmp_path / "debian.sources"
    deb822.write_text("Types: deb\nURIs: http://mirror.example/debian\nSuites: bookworm\n\n"
                      "Types: deb\nURIs: http://mirror.example/debian-security\n")
    one_line = tmp_path / "sources.list"
    one_line.write_text("# comment\ndeb [arch=amd64] http://other.example/debian bookworm main\n")
    assert offline_images.default_mirror([deb822, one_line]) == "http://mirror.example/debian"
    assert offline_images.default_mirror([tmp_path / "none", one_line]) == "http://other.example/debian"
    assert offline_images.default_mirror([tmp_path / "none"]) == "http://deb.debian.org/debian"


def test_a_changed_recipe_is_a_different_image() -> None:
    redis = offline_images.REDIS
    same = offline_images.RootfsImage(redis.variable, redis.tag, redis.packages, redis.prepare, redis.changes)
    more = offline_images.RootfsImage(redis.variable, redis.tag, (*redis.packages, "curl"), redis.prepare,
                                      redis.changes)
    assert same.recipe("http://m/debian") == redis.recipe("http://m/debian")
    assert more.recipe("http://m/debian") != redis.recipe("http://m/debian")
    assert redis.recipe("http://other/debian") != redis.recipe("http://m/debian")
    tags = [image.tag for image in offline_images.ROOTFS_IMAGES]
    variables = [image.variable for image in offline_images.ROOTFS_IMAGES]
    assert len(set(tags)) == 3 and set(variables) == {"MUZERO_BASE_IMAGE", "REDIS_IMAGE", "PROMETHEUS_IMAGE"}
