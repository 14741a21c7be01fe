"""Shared fixtures: small networks and configs for fast tests."""

from __future__ import annotations

import pytest
import torch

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
