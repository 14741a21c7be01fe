"""Every image the container stack needs, built where no container registry can be reached.

Nothing is pulled. The three base file systems come from Debian packages (`debootstrap
--variant=minbase`, turned into images by `docker import`): Python 3.11 for the project image,
`redis-server`, and `prometheus`. The project's two images (the learner's, and the
other services' without PyTorch) are deploy/Dockerfile on that base, installing from a wheelhouse
built here on the host (`pip wheel`), with `pip --no-index` inside the build.
Grafana has no Debian package, so there is no offline Grafana image: the stack runs without it.

An image whose tag exists and whose recipe (packages, settings) is unchanged is kept: the cache
only saves time, a missing or stale image is built again."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

log = logging.getLogger("muzero.images")

REPO = Path(__file__).resolve().parents[1]
DOCKERFILE = REPO / "deploy" / "Dockerfile"
WHEELHOUSE = REPO / "deploy" / "wheelhouse"
SUITE = "bookworm"
# bookworm's Python is 3.11.2: redis-py needs async-timeout below 3.11.3, which a newer host
# Python's `pip wheel` would not fetch by itself
EXTRA_WHEELS = ("async-timeout==5.0.1",)
# the environment variable that records an imported image's recipe (docker import sets no labels)
RECIPE_VARIABLE = "MUZERO_IMAGE_RECIPE"


@dataclass(frozen=True)
class RootfsImage:
    """An image made from a debootstrap file system: packages, then what docker import sets."""
    variable: str  # the compose variable that picks this image
    tag: str
    packages: tuple[str, ...]
    # shell run inside the file system (chroot) before it is packed: users, folders, trimming
    prepare: str = ""
    changes: tuple[str, ...] = ()

    def recipe(self, mirror: str) -> str:
        text = json.dumps([SUITE, mirror, self.packages, self.prepare, self.changes, TRIM])
        return hashlib.sha256(text.encode()).hexdigest()[:16]


# what no container needs: package caches and lists, documentation, manual pages, locales
TRIM = ("rm -rf /var/cache/apt/archives/*.deb /var/lib/apt/lists/* /usr/share/doc/* /usr/share/man/* "
        "/usr/share/info/* /usr/share/locale/* /var/log/*.log /var/cache/debconf/*-old")

PYTHON = RootfsImage(
    variable="MUZERO_BASE_IMAGE", tag=f"muzero-offline/python:{SUITE}",
    packages=("python3", "python3-venv", "ca-certificates"),
    changes=('CMD ["python3"]',))

REDIS = RootfsImage(
    variable="REDIS_IMAGE", tag=f"muzero-offline/redis:{SUITE}",
    packages=("redis-server",),
    # /data owned by redis: a new named volume copies the folder's owner from the image
    prepare="mkdir -p /data && chown redis:redis /data",
    changes=("USER redis", "WORKDIR /data", "EXPOSE 6379", 'CMD ["redis-server"]'))

PROMETHEUS = RootfsImage(
    variable="PROMETHEUS_IMAGE", tag=f"muzero-offline/prometheus:{SUITE}",
    # wget: the compose health check's probe, as in the registry image
    packages=("prometheus", "wget"),
    prepare="mkdir -p /prometheus && chown prometheus:prometheus /prometheus",
    changes=("USER prometheus", "WORKDIR /prometheus", "EXPOSE 9090",
             'ENTRYPOINT ["/usr/bin/prometheus"]',
             'CMD ["--config.file=/etc/prometheus/prometheus.yml", "--storage.tsdb.path=/prometheus"]'))

ROOTFS_IMAGES = (PYTHON, REDIS, PROMETHEUS)
PROJECT_TAG = "muzero-ssl:latest"


class ImageBuildError(RuntimeError):
    """A step of the build failed; the message says which and why."""


@dataclass
class BuildReport:
    """What was built (or kept), how long each step took and how big each image is."""
    seconds: dict[str, float] = field(default_factory=dict)
    kept: list[str] = field(default_factory=list)
    sizes: dict[str, int] = field(default_factory=dict)
    variables: dict[str, str] = field(default_factory=dict)


APT_SOURCES = (Path("/etc/apt/sources.list.d/debian.sources"), Path("/etc/apt/sources.list"))


def default_mirror(sources: Sequence[Path] = APT_SOURCES) -> str:
    """The Debian mirror apt already uses here (an air-gapped site has its own), else Debian's."""
    for path in sources:
        if not path.is_file():
            continue
        for line in path.read_text().splitlines():
            words = line.split()
            if line.startswith("URIs:") and len(words) > 1 and "security" not in words[1]:
                return words[1]
            if words[:1] == ["deb"] and len(words) > 2 and "security" not in words[-2]:
                return next(w for w in words[1:] if "://" in w)
    return "http://deb.debian.org/debian"


def run(command: Sequence[str], what: str, **kwargs) -> subprocess.CompletedProcess:
    log.debug("running %s", " ".join(command))
    try:
        return subprocess.run(list(command), check=True, **kwargs)
    except FileNotFoundError as exc:
        raise ImageBuildError(f"{what}: {command[0]} is not installed") from exc
    except subprocess.CalledProcessError as exc:
        detail = (exc.stderr or b"")[-2000:]
        detail = detail.decode(errors="replace") if isinstance(detail, bytes) else detail
        raise ImageBuildError(f"{what} failed (exit {exc.returncode}): {' '.join(command)}\n"
                              f"{detail}") from exc


def image_recipe(tag: str) -> str | None:
    """The recipe recorded in an existing image, '' for an image without one, None for no image."""
    found = subprocess.run(["docker", "image", "inspect", "--format", "{{json .Config.Env}}", tag],
                           capture_output=True, text=True)
    if found.returncode != 0:
        return None
    for item in json.loads(found.stdout) or []:
        name, _, value = item.partition("=")
        if name == RECIPE_VARIABLE:
            return value
    return ""


def image_size(tag: str) -> int:
    found = run(["docker", "image", "inspect", "--format", "{{.Size}}", tag], f"size of {tag}",
                capture_output=True, text=True)
    return int(found.stdout.strip())


def build_rootfs_image(image: RootfsImage, mirror: str, work: Path) -> None:
    """debootstrap the packages into a folder, prepare and trim it, and `docker import` it."""
    rootfs = work / image.tag.replace("/", "_").replace(":", "_")
    shutil.rmtree(rootfs, ignore_errors=True)
    log.info("%s: debootstrap %s with %s from %s", image.tag, SUITE, ", ".join(image.packages), mirror)
    run(["debootstrap", "--variant=minbase", f"--include={','.join(image.packages)}", SUITE,
         str(rootfs), mirror], f"debootstrap for {image.tag}", capture_output=True)
    script = "; ".join(s for s in (image.prepare, TRIM) if s)
    run(["chroot", str(rootfs), "/bin/sh", "-ec", script], f"preparing {image.tag}", capture_output=True)
    changes = [*image.changes, f"ENV {RECIPE_VARIABLE}={image.recipe(mirror)}"]
    log.info("%s: docker import", image.tag)
    pack = subprocess.Popen(["tar", "--numeric-owner", "-C", str(rootfs), "-c", "."], stdout=subprocess.PIPE)
    try:
        command = ["docker", "import"]
        for change in changes:
            command += ["--change", change]
        run([*command, "-", image.tag], f"docker import of {image.tag}", stdin=pack.stdout,
            capture_output=True)
    finally:
        assert pack.stdout is not None
        pack.stdout.close()
        if pack.wait() != 0:
            raise ImageBuildError(f"packing {rootfs} failed (tar exit {pack.returncode})")
        shutil.rmtree(rootfs, ignore_errors=True)


def build_wheelhouse(target: Path = WHEELHOUSE) -> list[str]:
    """Wheels of every dependency of the project (not of the project itself, which the image
    builds from its source). Unchanged wheels are left as they are, so the build's layers that
    install them stay cached; stale ones are removed."""
    target.mkdir(parents=True, exist_ok=True)
    log.info("wheelhouse: pip wheel of the project's dependencies into %s", target)
    with tempfile.TemporaryDirectory(prefix="muzero-wheels-") as fresh:
        run([sys.executable, "-m", "pip", "wheel", "--quiet", "--wheel-dir", fresh, str(REPO),
             *EXTRA_WHEELS, "setuptools", "wheel"], "pip wheel", capture_output=True)
        wanted = {p.name: p for p in Path(fresh).glob("*.whl") if not p.name.startswith("muzero_ssl-")}
        for old in target.glob("*.whl"):
            if old.name not in wanted:
                old.unlink()
        for name, path in wanted.items():
            kept = target / name
            if not kept.is_file() or kept.read_bytes() != path.read_bytes():
                shutil.copyfile(path, kept)
    return sorted(wanted)


def search_tag(project_tag: str) -> str:
    """The services' image beside the learner's: muzero-ssl:latest -> muzero-ssl-search:latest
    (a name of its own, so that a registry and Kustomize tell the two apart by name)."""
    slash = project_tag.rfind("/")
    name, colon, version = project_tag[slash + 1:].partition(":")
    return f"{project_tag[:slash + 1]}{name}-search{colon}{version}"


def build_project_images(base: str, tag: str = PROJECT_TAG) -> str:
    """deploy/Dockerfile's two images: the learner's (tag) and the services' without PyTorch
    (its `search` stage, built second from the same cached layers); returns the second's tag."""
    # the classic builder: Debian's docker.io has no buildx plugin for BuildKit
    env = {**os.environ, "DOCKER_BUILDKIT": "0"}
    searching = search_tag(tag)
    for target, name in (("learner", tag), ("search", searching)):
        log.info("%s: docker build -f deploy/Dockerfile --target %s on %s from the wheelhouse", name, target,
                 base)
        run(["docker", "build", "--quiet", "--force-rm", "-f", str(DOCKERFILE), "--target", target,
             "--build-arg", f"BASE_IMAGE={base}", "-t", name, str(REPO)], f"docker build of {name}",
            env=env, capture_output=True)
    return searching


def build_all(*, mirror: str | None = None, rebuild: bool = False, project_tag: str = PROJECT_TAG,
              work_dir: Path | None = None) -> BuildReport:
    """Build (or keep) the three Debian images, then the wheelhouse and the project's two images."""
    if shutil.which("docker") is None:
        raise ImageBuildError("the docker command is not installed (apt-get install docker.io)")
    engine = subprocess.run(["docker", "version", "--format", "{{.Server.Version}}"],
                            capture_output=True, text=True)
    if engine.returncode != 0:
        raise ImageBuildError(f"no Docker engine answers: {engine.stderr.strip()}")
    mirror = mirror or default_mirror()
    report = BuildReport()
    with tempfile.TemporaryDirectory(prefix="muzero-rootfs-", dir=work_dir) as work:
        for image in ROOTFS_IMAGES:
            report.variables[image.variable] = image.tag
            if not rebuild and image_recipe(image.tag) == image.recipe(mirror):
                log.info("%s: kept (same recipe; --rebuild builds it again)", image.tag)
                report.kept.append(image.tag)
                continue
            started = time.monotonic()
            if shutil.which("debootstrap") is None:
                raise ImageBuildError("debootstrap is not installed (apt-get install debootstrap)")
            if os.geteuid() != 0:
                raise ImageBuildError("debootstrap and chroot need root")
            build_rootfs_image(image, mirror, Path(work))
            report.seconds[image.tag] = time.monotonic() - started
    started = time.monotonic()
    wheels = build_wheelhouse()
    report.seconds["wheelhouse"] = time.monotonic() - started
    log.info("wheelhouse: %d wheels", len(wheels))
    started = time.monotonic()
    searching = build_project_images(PYTHON.tag, project_tag)
    report.seconds[f"{project_tag} and {searching}"] = time.monotonic() - started
    report.variables["MUZERO_IMAGE"] = project_tag
    report.variables["MUZERO_SEARCH_IMAGE"] = searching
    for tag in [image.tag for image in ROOTFS_IMAGES] + [project_tag, searching]:
        report.sizes[tag] = image_size(tag)
    return report
