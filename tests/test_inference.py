"""The compiled inference path gives the torch module's outputs on random inputs."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from reference_maths import dynamics_step

from muzero_core.inference import export_weights, initial_inference, recurrent_inference
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.support import support_to_scalar


@pytest.mark.parametrize(("hidden", "space"), [((16,), "transformed"), ((32, 24), "transformed"),
                                              ((16,), "value")])
def test_compiled_inference_matches_torch(hidden: tuple[int, ...], space: str) -> None:
    torch.manual_seed(3)
    shape = NetworkShape(observation_dim=6, action_count=3, state_dim=10, hidden=hidden,
                         reward_support_size=7, value_support_size=20, support_space=space)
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
        s1, reward_logits = dynamics_step(net, s, torch.from_numpy(actions))
        r1 = support_to_scalar(reward_logits, shape.reward_support_size, space)
        p1, v1 = net.predict(s1)
    tol = {"rtol": 1e-4, "atol": 1e-4}
    # the two read-outs differ on these untrained heads: the test tells them apart
    assert np.abs(support_to_scalar(v, 20, "value").numpy()
                  - support_to_scalar(v, 20, "transformed").numpy()).max() > 0.1
    np.testing.assert_allclose(states, s.numpy(), **tol)
    np.testing.assert_allclose(priors, torch.softmax(p, -1).numpy(), **tol)
    np.testing.assert_allclose(values, support_to_scalar(v, 20, space).numpy(), **tol)
    np.testing.assert_allclose(next_states, s1.numpy(), **tol)
    np.testing.assert_allclose(rewards, r1.numpy(), **tol)
    np.testing.assert_allclose(next_priors, torch.softmax(p1, -1).numpy(), **tol)
    np.testing.assert_allclose(next_values, support_to_scalar(v1, 20, space).numpy(), **tol)


def test_states_are_min_max_scaled(small_network) -> None:
    weights = export_weights(small_network)
    obs = np.random.default_rng(1).standard_normal((50, 4)).astype(np.float32)
    states = initial_inference(weights, obs)[0]
    np.testing.assert_allclose(states.min(1), 0.0, atol=1e-6)
    np.testing.assert_allclose(states.max(1), 1.0, atol=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_inference_matches_torch_at_trained_magnitudes(seed: int) -> None:
    """Trained networks have larger weights than fresh ones: values across CartPole's whole
    range (hundreds) and rewards far from 0. Both paths run in float32 (fastmath reorders the
    sums), so they agree to rounding, amplified by the support decode: h^-1 roughly squares its
    argument, doubling the relative error. 2e-5 of (1 + |x|) is ~300 float32 roundoffs, far
    above what a 16-unit MLP and a 41-bin expectation accumulate (~3e-6 measured here), and below
    any value gap a search would act on (a gap this small between two actions is a tie)."""
    torch.manual_seed(seed)
    shape = NetworkShape(observation_dim=4, action_count=2, state_dim=8, hidden=(16,),
                         reward_support_size=5, value_support_size=20)
    net = MuZeroNetwork(shape)
    with torch.no_grad():
        for name, p in net.named_parameters():
            if "weight" in name:
                p.mul_(2.5)
        for head in (net.value, net.reward):
            head[-1].weight.mul_(3.0)
        # a value head that has learned CartPole's large returns leans to the upper bins
        net.value[-1].bias.add_(0.3 * torch.arange(-20, 21, dtype=torch.float32))
    weights = export_weights(net)
    rng = np.random.default_rng(seed)
    obs = (rng.standard_normal((256, 4)) * 2).astype(np.float32)
    actions = rng.integers(0, 2, 256).astype(np.int32)
    states, _, values = initial_inference(weights, obs)
    _, rewards, _, next_values = recurrent_inference(weights, states, actions)
    with torch.no_grad():
        s = net.represent(torch.from_numpy(obs))
        s1, reward_logits = dynamics_step(net, s, torch.from_numpy(actions))
        expected = {"values": support_to_scalar(net.predict(s)[1], 20).numpy(),
                    "next_values": support_to_scalar(net.predict(s1)[1], 20).numpy(),
                    "rewards": support_to_scalar(reward_logits, 5).numpy()}
    assert np.abs(expected["values"]).max() > 100  # the regime this test is about
    for name, got in (("values", values), ("next_values", next_values), ("rewards", rewards)):
        error = np.abs(got - expected[name]) / (1 + np.abs(expected[name]))
        assert error.max() < 2e-5, (name, float(error.max()))


def test_exported_weights_are_a_copy_that_training_does_not_move() -> None:
    """Actors search with exported weights while the learner trains on: every array, the biases
    as well as the (transposed) matrices, must keep the values of the moment of export."""
    torch.manual_seed(0)
    network = MuZeroNetwork(NetworkShape(4, 2, 8, (16,), 5, 5))
    weights = export_weights(network)
    before = [a.copy() for a in weights if isinstance(a, tuple) for a in a]
    with torch.no_grad():
        for p in network.parameters():
            p.add_(1.0)
    after = [a for a in weights if isinstance(a, tuple) for a in a]
    assert len(after) == len(before) > 0
    for old, new in zip(before, after):
        np.testing.assert_array_equal(old, new)


def test_the_processes_that_only_search_never_import_torch() -> None:
    """An actor, the evaluator and reanalysis decode weights to arrays and search with them: a
    fresh interpreter that loads their services, and runs a search on received weights, has no
    torch in sys.modules (each would carry ~180 MB and seconds of start-up for nothing)."""
    import subprocess
    import sys

    script = """
import sys
import numpy as np
import services.serve as serve
from muzero_core.inference import initial_inference, weights_from_arrays
from muzero_core.network_shape import NetworkShape
for kind in ("actor", "evaluator", "reanalyze"):
    serve.service_class(kind)
shape = NetworkShape(4, 2, 8, (16,), 5, 20, "value")
rng = np.random.default_rng(0)
state = {k: rng.standard_normal(v).astype(np.float32) for k, v in shape.parameter_layout().items()}
print(initial_inference(weights_from_arrays(shape, state), np.zeros((2, 4), np.float32))[2].shape)
print(sorted(m for m in sys.modules if m == "torch" or m.startswith("torch.")))
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["(2,)", "[]"], done.stdout


def test_weights_from_arrays_is_the_torch_export() -> None:
    torch.manual_seed(1)
    shape = NetworkShape(5, 3, 8, (12, 10), 6, 9, "value")
    net = MuZeroNetwork(shape)
    assert shape.parameter_layout() == {k: tuple(v.shape) for k, v in net.state_dict().items()}
    from muzero_core.inference import weights_from_arrays
    from muzero_core.support import bin_values

    exported = export_weights(net)
    again = weights_from_arrays(shape, {k: v.numpy().copy() for k, v in net.state_dict().items()})
    for a, b, name in zip(exported, again, exported._fields, strict=True):
        if isinstance(a, tuple):
            pairs = zip(a, b, strict=True)
            assert all(np.array_equal(x, y) and x.dtype == np.float32 for x, y in pairs), name
        elif isinstance(a, np.ndarray):
            assert np.array_equal(a, b), name
        else:
            assert a == b, name
    np.testing.assert_array_equal(exported.value_bin_values, bin_values(9).numpy())
