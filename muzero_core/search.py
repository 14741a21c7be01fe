"""Batched MCTS: B trees searched together, each stored as arrays (mctx's layout).

Node 0 is the root; node i > 0 was expanded at simulation i. Edge statistics live on the child
node: N(s, a) = visits[child], Q(s, a) = reward[child] + discount * value_sum[child] / visits[child].
A node's visit count includes its own expansion (mctx's convention), so a fresh node's pUCT
already weighs its priors.

Each simulation: `select` walks every tree to a leaf edge, one batched model call evaluates all
B leaves, `expand_and_backup` writes them in. `search` runs that loop in compiled code with the
MLP of `inference.py`; `search_with_model` runs the same kernels with any Python model (tests,
other networks)."""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numba as nb
import numpy as np

from muzero_core.config import MuZeroConfig
from muzero_core.inference import JIT, InferenceWeights, initial_inference, recurrent_inference


class SearchParams(NamedTuple):
    num_simulations: int
    discount: float
    pb_c_init: float
    pb_c_base: float
    dirichlet_alpha: float
    exploration_fraction: float


class Tree(NamedTuple):
    visits: np.ndarray  # [B, N] int32
    value_sum: np.ndarray  # [B, N] float32, sum of backed-up returns
    reward: np.ndarray  # [B, N] float32, predicted reward on the edge into the node
    state: np.ndarray  # [B, N, S] float32
    parent: np.ndarray  # [B, N] int32
    action: np.ndarray  # [B, N] int32, action on the edge into the node
    children: np.ndarray  # [B, N, A] int32, -1 where unexpanded
    prior: np.ndarray  # [B, N, A] float32
    minmax: np.ndarray  # [B, 2] float32, min and max Q over the tree's visited edges
    node_count: np.ndarray  # [B] int32


class SearchResult(NamedTuple):
    visit_counts: np.ndarray  # [B, A], summing to num_simulations
    value: np.ndarray  # [B], visit-weighted mean of the root's action values
    root_value: np.ndarray  # [B], the network's value at the root
    tree: Tree


def new_tree(batch: int, num_nodes: int, action_count: int, state_dim: int) -> Tree:
    minmax = np.empty((batch, 2), dtype=np.float32)
    minmax[:, 0] = np.inf
    minmax[:, 1] = -np.inf
    return Tree(
        visits=np.zeros((batch, num_nodes), np.int32),
        value_sum=np.zeros((batch, num_nodes), np.float32),
        reward=np.zeros((batch, num_nodes), np.float32),
        state=np.zeros((batch, num_nodes, state_dim), np.float32),
        parent=np.full((batch, num_nodes), -1, np.int32),
        action=np.full((batch, num_nodes), -1, np.int32),
        children=np.full((batch, num_nodes, action_count), -1, np.int32),
        prior=np.zeros((batch, num_nodes, action_count), np.float32),
        minmax=minmax,
        node_count=np.ones(batch, np.int32),
    )


@nb.njit(**JIT)
def set_roots(tree: Tree, states: np.ndarray, priors: np.ndarray, values: np.ndarray,
              noise: np.ndarray, exploration_fraction: float) -> None:
    """Root priors mixed with Dirichlet noise: (1 - fraction) p + fraction noise."""
    for b in range(states.shape[0]):
        tree.state[b, 0] = states[b]
        for a in range(priors.shape[1]):
            tree.prior[b, 0, a] = (1 - exploration_fraction) * priors[b, a] + \
                exploration_fraction * noise[b, a]
        tree.visits[b, 0] = 1
        tree.value_sum[b, 0] = values[b]


@nb.njit(**JIT)
def _select_one(tree: Tree, b: int, pb_c_init: float, pb_c_base: float,
                discount: float) -> tuple[int, int]:
    low, high = tree.minmax[b, 0], tree.minmax[b, 1]
    node = 0
    while True:
        parent_visits = tree.visits[b, node]
        pb_c = (pb_c_init + np.log((parent_visits + pb_c_base + 1) / pb_c_base)) * \
            np.sqrt(parent_visits)
        best_action = 0
        best_score = -np.inf
        for a in range(tree.children.shape[2]):
            child = tree.children[b, node, a]
            q = 0.0
            n = 0
            if child >= 0:
                n = tree.visits[b, child]
                q = tree.reward[b, child] + discount * tree.value_sum[b, child] / n
                if high > low:
                    q = (q - low) / (high - low)
            score = q + tree.prior[b, node, a] * pb_c / (1 + n)
            if score > best_score:
                best_score = score
                best_action = a
        child = tree.children[b, node, best_action]
        if child < 0:
            return node, best_action
        node = child


@nb.njit(**JIT)
def select(tree: Tree, params: SearchParams, parents: np.ndarray, actions: np.ndarray) -> None:
    """For every tree, the (node, action) edge whose child the next simulation expands."""
    for b in range(parents.shape[0]):
        parents[b], actions[b] = _select_one(tree, b, params.pb_c_init, params.pb_c_base,
                                             params.discount)


@nb.njit(**JIT)
def gather_states(tree: Tree, parents: np.ndarray) -> np.ndarray:
    out = np.empty((parents.shape[0], tree.state.shape[2]), dtype=np.float32)
    for b in range(parents.shape[0]):
        out[b] = tree.state[b, parents[b]]
    return out


@nb.njit(**JIT)
def expand_and_backup(tree: Tree, params: SearchParams, parents: np.ndarray, actions: np.ndarray,
                      states: np.ndarray, rewards: np.ndarray, priors: np.ndarray,
                      values: np.ndarray) -> None:
    discount = params.discount
    for b in range(parents.shape[0]):
        node = tree.node_count[b]
        tree.node_count[b] = node + 1
        parent = parents[b]
        tree.children[b, parent, actions[b]] = node
        tree.parent[b, node] = parent
        tree.action[b, node] = actions[b]
        tree.state[b, node] = states[b]
        tree.reward[b, node] = rewards[b]
        tree.prior[b, node] = priors[b]
        value = values[b]
        while node >= 0:  # backup: G^k = r + discount G^{k+1}, along the path to the root
            tree.visits[b, node] += 1
            tree.value_sum[b, node] += value
            if node > 0:
                q = tree.reward[b, node] + discount * tree.value_sum[b, node] / tree.visits[b, node]
                tree.minmax[b, 0] = min(tree.minmax[b, 0], q)
                tree.minmax[b, 1] = max(tree.minmax[b, 1], q)
                value = tree.reward[b, node] + discount * value
            node = tree.parent[b, node]


@nb.njit(**JIT)
def root_summary(tree: Tree, discount: float) -> tuple[np.ndarray, np.ndarray]:
    """Root visit counts [B, A] and the visit-weighted mean of the root's Q [B]."""
    batch, _, action_count = tree.children.shape
    counts = np.zeros((batch, action_count), dtype=np.float32)
    value = np.zeros(batch, dtype=np.float32)
    for b in range(batch):
        total = 0.0
        for a in range(action_count):
            child = tree.children[b, 0, a]
            if child >= 0:
                n = tree.visits[b, child]
                counts[b, a] = n
                q = tree.reward[b, child] + discount * tree.value_sum[b, child] / n
                value[b] += n * q
                total += n
        value[b] /= max(total, 1.0)
    return counts, value


@nb.njit(**JIT)
def _run_compiled(w: InferenceWeights, tree: Tree, params: SearchParams) -> None:
    batch = tree.node_count.shape[0]
    parents = np.empty(batch, np.int32)
    actions = np.empty(batch, np.int32)
    for _ in range(params.num_simulations):
        select(tree, params, parents, actions)
        states, rewards, priors, values = recurrent_inference(w, gather_states(tree, parents), actions)
        expand_and_backup(tree, params, parents, actions, states, rewards, priors, values)


def dirichlet_noise(rng: np.random.Generator, batch: int, action_count: int,
                    alpha: float) -> np.ndarray:
    return rng.dirichlet([alpha] * action_count, size=batch).astype(np.float32)


def _prepare(params: SearchParams, states: np.ndarray, priors: np.ndarray, values: np.ndarray,
             rng: np.random.Generator | None) -> Tree:
    batch, action_count = priors.shape
    tree = new_tree(batch, params.num_simulations + 1, action_count, states.shape[1])
    if rng is None:  # no exploration noise (evaluation)
        noise, fraction = np.zeros_like(priors, dtype=np.float32), 0.0
    else:
        noise = dirichlet_noise(rng, batch, action_count, params.dirichlet_alpha)
        fraction = params.exploration_fraction
    set_roots(tree, np.ascontiguousarray(states, np.float32), np.ascontiguousarray(priors, np.float32),
              np.ascontiguousarray(values, np.float32), noise, fraction)
    return tree


def _result(tree: Tree, params: SearchParams, root_values: np.ndarray) -> SearchResult:
    counts, value = root_summary(tree, params.discount)
    return SearchResult(counts, value, root_values, tree)


def search(weights: InferenceWeights, observations: np.ndarray, params: SearchParams,
           rng: np.random.Generator | None) -> SearchResult:
    """Search from B observations with the compiled network. `rng=None`: no root noise."""
    obs = np.ascontiguousarray(observations, dtype=np.float32)
    states, priors, values = initial_inference(weights, obs)
    tree = _prepare(params, states, priors, values, rng)
    _run_compiled(weights, tree, params)
    return _result(tree, params, values)


RecurrentModel = Callable[[np.ndarray, np.ndarray],
                          tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


def search_with_model(recurrent: RecurrentModel, states: np.ndarray, priors: np.ndarray,
                      values: np.ndarray, params: SearchParams,
                      rng: np.random.Generator | None) -> SearchResult:
    """The same search driven from Python: `recurrent(states [B, S], actions [B])` returns
    (next states, rewards, priors, values). One call per simulation for all B trees."""
    tree = _prepare(params, states, priors, values, rng)
    batch = priors.shape[0]
    parents = np.empty(batch, np.int32)
    actions = np.empty(batch, np.int32)
    for _ in range(params.num_simulations):
        select(tree, params, parents, actions)
        out = recurrent(gather_states(tree, parents), actions.copy())
        next_states, rewards, next_priors, next_values = (np.ascontiguousarray(x, np.float32) for x in out)
        expand_and_backup(tree, params, parents, actions, next_states, rewards, next_priors, next_values)
    return _result(tree, params, np.asarray(values, np.float32))


def visit_policy(visit_counts: np.ndarray, temperature: float) -> np.ndarray:
    """p_a = N(a)^(1/T) / sum_b N(b)^(1/T); T = 0 is greedy (ties to the lowest action)."""
    if temperature == 0:
        out = np.zeros_like(visit_counts, dtype=np.float64)
        out[np.arange(len(visit_counts)), visit_counts.argmax(1)] = 1.0
        return out
    logits = np.log(np.maximum(visit_counts.astype(np.float64), 1e-30)) / temperature
    logits -= logits.max(1, keepdims=True)
    p = np.exp(logits)
    return p / p.sum(1, keepdims=True)


def choose_actions(visit_counts: np.ndarray, temperature: float,
                   rng: np.random.Generator) -> np.ndarray:
    p = visit_policy(visit_counts, temperature)
    if temperature == 0:
        return p.argmax(1)
    u = rng.random((len(p), 1))
    return np.minimum((p.cumsum(1) < u).sum(1), p.shape[1] - 1)


def params_from_config(config: MuZeroConfig) -> SearchParams:
    return SearchParams(config.num_simulations, config.discount, config.pb_c_init,
                        config.pb_c_base, config.dirichlet_alpha, config.exploration_fraction)
