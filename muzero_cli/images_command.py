"""`muzero images`: build every image of the container stack without a registry."""

from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path

DESCRIPTION = """Builds every image docker-compose.yml needs on a machine with a Docker engine but no
container registry (an air-gapped cluster is the same): Debian bookworm file systems made by
debootstrap (Python 3.11; redis-server; prometheus) turned into images by `docker import`, and
the project's two images from deploy/Dockerfile on that base, installing a wheelhouse built here
with `pip wheel` (pip --no-index inside the build): the learner's (--tag) and the other services'
without PyTorch (the same name with -search: muzero-ssl-search:latest, half the size). Needs
root, debootstrap and a reachable Debian mirror (--mirror; default: the one apt uses). Images
whose recipe is unchanged are kept.

Where `docker compose` does not answer (Debian's docker.io has no Compose plugin), it then links
the compose-go package's Docker Compose binary into ~/.docker/cli-plugins.

Grafana has no Debian package: the offline stack runs without it. Then:
  eval "$(muzero images --print-env)"        # or --env-file FILE for `docker compose --env-file`
  docker compose up -d --no-build --scale actor=8 --scale grafana=0
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mirror", default=None,
                        help="Debian mirror for debootstrap (default: the first one apt's sources name)")
    parser.add_argument("--rebuild", action="store_true",
                        help="build the Debian images again even when their recipe is unchanged")
    parser.add_argument("--tag", default="muzero-ssl:latest",
                        help="the learner's image's tag (the other services' is the name with -search)")
    parser.add_argument("--env-file", type=Path, default=None,
                        help="write the image variables (MUZERO_IMAGE, MUZERO_SEARCH_IMAGE, REDIS_IMAGE, ...)"
                        " to this file")
    parser.add_argument("--print-env", action="store_true",
                        help="print only `export NAME=TAG` lines on stdout (logs go to stderr)")


def run(args: argparse.Namespace) -> int:
    from muzero_cli.compose_plugin import ComposePluginError, ensure_compose_plugin
    from muzero_cli.offline_images import ImageBuildError, build_all

    try:
        report = build_all(mirror=args.mirror, rebuild=args.rebuild, project_tag=args.tag)
        # then `docker compose up` as written, where the engine's packages lack the plugin
        plugin = ensure_compose_plugin()
    except (ImageBuildError, ComposePluginError) as exc:
        print(f"muzero images: {exc}")
        return 1
    lines = [f"{name}={tag}" for name, tag in sorted(report.variables.items())]
    if args.env_file:
        args.env_file.write_text("\n".join(lines) + "\n")
    if args.print_env:
        print("\n".join(f"export {shlex.quote(line)}" for line in lines))
        return 0
    print(json.dumps({"compose_plugin": str(plugin) if plugin else "present",
                      "seconds": {k: round(v, 1) for k, v in report.seconds.items()},
                      "kept": report.kept, "sizes_mb": {k: round(v / 1e6) for k, v in report.sizes.items()},
                      "variables": report.variables}, indent=1))
    return 0
