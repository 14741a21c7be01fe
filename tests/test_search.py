"""The batched search: against brute force on a known model, visit accounting, and the compiled
path against the same search driven by the torch network."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from reference_maths import dynamics_step

from muzero_core.inference import export_weights
from muzero_core.search import SearchParams, choose_actions, search, search_with_model, visit_policy
from muzero_core.support import support_to_scalar

DEPTH = 3
INNER = 2 ** DEPTH - 1  # nodes 0..6 branch, 7..14 are depth-3 leaves
ABSORBING = 2 ** (DEPTH + 1) - 1


class TreeModel:
    """A known deterministic model: a binary tree of depth 3 (node i, action a -> 2i+1+a) with
    fixed rewards, then an absorbing state with reward 0; every value estimate is 0."""

    def __init__(self, seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.rewards = rng.uniform(0, 1, size=(INNER, 2)).astype(np.float32)
        self.priors = rng.dirichlet([1.0, 1.0], size=ABSORBING + 1).astype(np.float32)

    def __call__(self, states: np.ndarray, actions: np.ndarray):
        node = states[:, 0].astype(np.int64)
        inner = node < INNER
        nxt = np.where(inner, 2 * node + 1 + actions, ABSORBING)
        reward = np.where(inner, self.rewards[np.minimum(node, INNER - 1), actions], 0.0)
        return (nxt[:, None].astype(np.float32), reward.astype(np.float32), self.priors[nxt],
                np.zeros(len(node), np.float32))

    def brute_force(self, discount: float) -> np.ndarray:
        """The best discounted return after each first action, over every action sequence."""
        best = np.full(2, -np.inf)
        for seq in itertools.product([0, 1], repeat=DEPTH):
            node, total = 0, 0.0
            for k, a in enumerate(seq):
                total += discount ** k * self.rewards[node, a]
                node = 2 * node + 1 + a
            best[seq[0]] = max(best[seq[0]], total)
        return best


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_search_agrees_with_brute_force(seed: int) -> None:
    model = TreeModel(seed)
    discount = 0.9
    best = model.brute_force(discount)
    gaps = []
    for sims in (500, 4000):
        params = SearchParams(sims, discount, 1.25, 19652.0, 0.25, 0.25)
        result = search_with_model(model, np.zeros((1, 1), np.float32), model.priors[:1],
                                   np.zeros(1, np.float32), params, rng=None)
        assert result.visit_counts[0].argmax() == best.argmax()
        assert result.value[0] <= best.max() + 1e-5
        gaps.append(best.max() - result.value[0])
    # the search value is a visit-weighted mean; it closes in on the best return as visits grow
    assert gaps[1] < gaps[0]
    assert gaps[1] < 0.04 * best.max()


def test_visit_counts_sum_to_simulations(small_network) -> None:
    weights = export_weights(small_network)
    rng = np.random.default_rng(0)
    for sims in (1, 7, 50):
        params = SearchParams(sims, 0.997, 1.25, 19652.0, 0.25, 0.25)
        result = search(weights, rng.standard_normal((16, 4)), params, rng)
        np.testing.assert_array_equal(result.visit_counts.sum(1), np.full(16, sims))
        assert (result.tree.node_count == sims + 1).all()
        # the root's own count is its expansion plus one per simulation
        np.testing.assert_array_equal(result.tree.visits[:, 0], np.full(16, sims + 1))


def test_compiled_search_matches_search_driven_by_torch(small_network) -> None:
    """The compiled path (numba network) builds the same trees as the torch network does."""
    net = small_network
    shape = net.shape
    rng_obs = np.random.default_rng(1)
    obs = rng_obs.standard_normal((8, 4)).astype(np.float32)
    params = SearchParams(30, 0.997, 1.25, 19652.0, 0.25, 0.25)

    def recurrent(states, actions):
        with torch.no_grad():
            s, reward_logits = dynamics_step(net, torch.from_numpy(states), torch.from_numpy(actions))
            r = support_to_scalar(reward_logits, shape.reward_support_size)
            p, v = net.predict(s)
            return (s.numpy(), r.numpy(), torch.softmax(p, -1).numpy(),
                    support_to_scalar(v, shape.value_support_size).numpy())

    with torch.no_grad():
        s0 = net.represent(torch.from_numpy(obs))
        p0, v0 = net.predict(s0)
    torch_result = search_with_model(recurrent, s0.numpy(), torch.softmax(p0, -1).numpy(),
                                     support_to_scalar(v0, shape.value_support_size).numpy(),
                                     params, np.random.default_rng(5))
    compiled = search(export_weights(net), obs, params, np.random.default_rng(5))
    np.testing.assert_array_equal(compiled.visit_counts, torch_result.visit_counts)
    np.testing.assert_allclose(compiled.value, torch_result.value, rtol=1e-4, atol=1e-4)
    np.testing.assert_array_equal(compiled.tree.children, torch_result.tree.children)


def test_root_noise_changes_priors_only_at_the_root(small_network) -> None:
    weights = export_weights(small_network)
    obs = np.random.default_rng(0).standard_normal((4, 4))
    params = SearchParams(10, 0.997, 1.25, 19652.0, 0.25, 0.25)
    clean = search(weights, obs, params, None)
    noisy = search(weights, obs, params, np.random.default_rng(0))
    assert not np.allclose(clean.tree.prior[:, 0], noisy.tree.prior[:, 0])
    np.testing.assert_allclose(noisy.tree.prior[:, 0].sum(1), 1.0, rtol=1e-5)


def test_visit_policy_temperature() -> None:
    counts = np.array([[30.0, 10.0, 10.0]])
    np.testing.assert_allclose(visit_policy(counts, 1.0), [[0.6, 0.2, 0.2]])
    sharp = visit_policy(counts, 0.5)
    np.testing.assert_allclose(sharp, [[900 / 1100, 100 / 1100, 100 / 1100]])
    np.testing.assert_array_equal(visit_policy(counts, 0.0), [[1.0, 0.0, 0.0]])
    rng = np.random.default_rng(0)
    picks = choose_actions(np.repeat(counts, 20000, 0), 1.0, rng)
    np.testing.assert_allclose(np.bincount(picks, minlength=3) / 20000, [0.6, 0.2, 0.2], atol=0.02)
