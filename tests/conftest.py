"""Shared fixtures: small networks and configs for fast tests; the Docker engine and the images
that the container tests share, the images built while the other tests run."""

from __future__ import annotations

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


def uses_images(item: pytest.Item) -> bool:
    return "image_variables" in getattr(item, "fixturenames", ())


@pytest.hookimpl(trylast=True)  # after -m and -k have deselected: only the tests that will run
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    """The container tests go last, and where an engine already answers `muzero images` starts
    now: the images build (minutes on a fresh machine) while the other tests run."""
    container = [item for item in items if uses_images(item)]
    if not container:
        return
    items[:] = [item for item in items if not uses_images(item)] + container
    # not for --collect-only, and not in xdist's workers (each would build the same images)
    if config.option.collectonly or hasattr(config, "workerinput") or not engine_answers():
        return
    folder = Path(tempfile.mkdtemp(prefix="muzero-test-images-"))
    try:
        config.stash[IMAGE_BUILD] = ImageBuild.start(folder)
    except OSError as exc:  # the fixture starts it again and fails there, with the reason
        shutil.rmtree(folder, ignore_errors=True)
        print(f"conftest: muzero images did not start: {exc}")


def pytest_unconfigure(config: pytest.Config) -> None:
    build = config.stash.get(IMAGE_BUILD, None)
    if build is not None:
        build.stop()  # a run cut short before the container tests: no build left behind
        shutil.rmtree(build.env_file.parent, ignore_errors=True)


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
    the build started at collection, or one started now where no engine answered then."""
    build = request.config.stash.get(IMAGE_BUILD, None)
    if build is None:
        build = ImageBuild.start(tmp_path_factory.mktemp("images"))
    return build.variables()
