"""The compiled inference path gives the torch module's outputs on random inputs."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from muzero_core.inference import export_weights, initial_inference, recurrent_inference
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.support import support_to_scalar


@pytest.mark.parametrize("hidden", [(16,), (32, 24)])
def test_compiled_inference_matches_torch(hidden: tuple[int, ...]) -> None:
    torch.manual_seed(3)
    shape = NetworkShape(observation_dim=6, action_count=3, state_dim=10, hidden=hidden,
                         reward_support_size=7, value_support_size=20)
    net = MuZeroNetwork(shape)
    weights = export_weights(net)
    rng = np.random.default_rng(0)
    obs = rng.standard_normal((33, 6)).astype(np.float32) * 3
    actions = rng.integers(0, 3, size=33).astype(np.int32)

    states, priors, values = initial_inference(weights, obs)
    next_states, rewards, next_priors, next_values = recurrent_inference(weights, states, actions)
    with torch.no_grad():
        s = net.represent(torch.from_numpy(obs))
        p, v = net.predict(s)
        s1 = net.dynamics_step(s, torch.from_numpy(actions))
        r1 = support_to_scalar(net.reward(s1), shape.reward_support_size)
        p1, v1 = net.predict(s1)
    tol = {"rtol": 1e-4, "atol": 1e-4}
    np.testing.assert_allclose(states, s.numpy(), **tol)
    np.testing.assert_allclose(priors, torch.softmax(p, -1).numpy(), **tol)
    np.testing.assert_allclose(values, support_to_scalar(v, 20).numpy(), **tol)
    np.testing.assert_allclose(next_states, s1.numpy(), **tol)
    np.testing.assert_allclose(rewards, r1.numpy(), **tol)
    np.testing.assert_allclose(next_priors, torch.softmax(p1, -1).numpy(), **tol)
    np.testing.assert_allclose(next_values, support_to_scalar(v1, 20).numpy(), **tol)


def test_states_are_min_max_scaled(small_network) -> None:
    weights = export_weights(small_network)
    obs = np.random.default_rng(1).standard_normal((50, 4)).astype(np.float32)
    states = initial_inference(weights, obs)[0]
    np.testing.assert_allclose(states.min(1), 0.0, atol=1e-6)
    np.testing.assert_allclose(states.max(1), 1.0, atol=1e-5)
