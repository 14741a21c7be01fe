"""Shared fixtures: small networks and configs for fast tests; the Docker engine and the images
that the container tests share, the images built while the other tests run."""

from __future__ import annotations

# first, before any helper imports grpc: it turns gRPC's fork support off (services/__init__.py)
import services  # noqa: F401

# isort: split
import shutil
import tempfile
from pathlib import Path

import pytest
import torch
from container_helpers import Engine, ImageBuild, NoEngine, engine_answers

from muzero_core.config import MuZeroConfig, load_config
from muzero_core.networks import MuZeroNetwork, NetworkShape


@pytest.fixture
def cartpole_config() -> MuZeroConfig:
    return load_config("cartpole")


@pytest.fixture
def small_network() -> MuZeroNetwork:
    torch.manual_seed(0)
    return MuZeroNetwork(NetworkShape(observation_dim=4, action_count=2, state_dim=8, hidden=(16,),
                                      reward_support_size=5, value_support_size=20))


@pytest.fixture(scope="session")
def redis_server(tmp_path_factory):
    """A private redis-server for the session; each test uses its own key prefix."""
    from service_helpers import RedisServer

    server = RedisServer(tmp_path_factory.mktemp("redis")).start()
    yield server
    server.stop()


IMAGE_BUILD = pytest.StashKey[ImageBuild]()
# under xdist: the controller's folder for the build, handed to each worker in its workerinput
SHARED_BUILD = pytest.StashKey[Path]()
SHARED_BUILD_KEY = "muzero_image_build"


def uses_images(item: pytest.Item) -> bool:
    return "image_variables" in getattr(item, "fixturenames", ())


def start_build(config: pytest.Config, folder: Path) -> None:
    try:
        config.stash[IMAGE_BUILD] = ImageBuild.start(folder)
    except OSError as exc:  # the fixture (or a worker's) says so, with the reason
        print(f"conftest: muzero images did not start: {exc}")
        ImageBuild.not_started(folder, str(exc))


def shared_build_folder(config: pytest.Config) -> Path | None:
    """In an xdist worker, the folder where the controller builds the images."""
    folder = getattr(config, "workerinput", {}).get(SHARED_BUILD_KEY)
    return Path(folder) if folder else None


@pytest.hookimpl(trylast=True)  # after -m and -k have deselected: only the tests that will run
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    """The container tests go last, and where an engine already answers `muzero images` starts
    now: the images build (minutes on a fresh machine) while the other tests run. Under xdist a
    worker only says that it has such tests: the controller builds, once, for every worker."""
    container = [item for item in items if uses_images(item)]
    if not container:
        return
    items[:] = [item for item in items if not uses_images(item)] + container
    if config.option.collectonly:
        return
    if hasattr(config, "workerinput"):
        shared = shared_build_folder(config)
        if shared is not None:
            (shared / "wanted").touch()
        return
    if engine_answers():
        folder = Path(tempfile.mkdtemp(prefix="muzero-test-images-"))
        start_build(config, folder)
        if IMAGE_BUILD not in config.stash:  # no worker reads it: the fixture builds elsewhere
            shutil.rmtree(folder, ignore_errors=True)


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node) -> None:
    """xdist's controller, for each worker: the folder of the one build they share."""
    if SHARED_BUILD not in node.config.stash:
        node.config.stash[SHARED_BUILD] = Path(tempfile.mkdtemp(prefix="muzero-test-images-"))
    node.workerinput[SHARED_BUILD_KEY] = str(node.config.stash[SHARED_BUILD])


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_node_collection_finished(node, ids) -> None:
    """xdist's controller: the build starts once a worker has collected a container test (before
    any test is scheduled, so a worker's fixture finds it started or knows it was not)."""
    config = node.config
    folder = config.stash.get(SHARED_BUILD, None)
    if folder is None or IMAGE_BUILD in config.stash or not (folder / "wanted").is_file():
        return
    if engine_answers():  # else the worker with the container tests starts both of its own
        start_build(config, folder)


def pytest_unconfigure(config: pytest.Config) -> None:
    build = config.stash.get(IMAGE_BUILD, None)
    if build is not None:
        build.stop()  # a run cut short before the container tests: no build left behind
        shutil.rmtree(build.folder, ignore_errors=True)
    shared = config.stash.get(SHARED_BUILD, None)
    if shared is not None:
        shutil.rmtree(shared, ignore_errors=True)


@pytest.fixture(scope="session")
def docker_engine(tmp_path_factory):
    """The engine that answers, or a dockerd started for the session (and stopped after it)."""
    try:
        engine = Engine.obtain(tmp_path_factory.mktemp("dockerd"))
    except NoEngine as exc:
        pytest.skip(f"no Docker engine can be started here: {exc}")
    yield engine
    engine.stop()


@pytest.fixture(scope="session")
def image_variables(request, docker_engine, tmp_path_factory) -> dict[str, str]:
    """Every image of the stack, by `muzero images` (MUZERO_IMAGE, REDIS_IMAGE, ...: their tags):
    the build started at collection (by this process or xdist's controller), or one started now
    where no engine answered then."""
    build = request.config.stash.get(IMAGE_BUILD, None)
    shared = shared_build_folder(request.config)
    if build is None and shared is not None:
        build = ImageBuild.started_in(shared)
    if build is None:
        build = ImageBuild.start(tmp_path_factory.mktemp("images"))
        request.config.stash[IMAGE_BUILD] = build  # stopped at the end, as the one at collection
    return build.variables()
