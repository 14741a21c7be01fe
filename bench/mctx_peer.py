"""The fastest peer's search, timed on this project's benchmark network, for side-by-side ratios.

mctx (DeepMind's MCTS in JAX, compiled with jit) runs `muzero_policy` on the network that
`muzero bench` times: the paper's CartPole sizes (observation 4 -> [16] -> state 8, dynamics
(8 + one-hot of 2 actions) -> [16] -> 8, reward, value and policy heads of one 16-unit layer,
ELU), 21-bin categorical supports decoded through h^-1, states min-max scaled after h and g,
random weights. 50 simulations, Dirichlet root noise 0.25 / 0.25, pUCT 1.25 / 19652.

Q normalisation decides how deep trees grow, so it is matched: by default min-max over every
visited edge of the tree, as this project's search (and the paper's reference) does it;
`--q mctx` uses mctx's default (parent and siblings), which grows deeper trees from a random
network and so runs slower. Compare like with like, and always in the same sitting: run this
right before and right after `muzero bench`, and quote ratios.

Needs its own environment (JAX is no dependency of the project):

    python3 -m venv .peer && .peer/bin/pip install jax==0.10.2 jaxlib==0.10.2 mctx numpy
    JAX_PLATFORMS=cpu .peer/bin/python bench/mctx_peer.py --batch 1 8 32 128 512

Prints one JSON object {batch size: simulations per second}, the median of 7 timed blocks."""

from __future__ import annotations

import argparse
import json
import statistics
import time

import jax
import jax.numpy as jnp
import mctx
import numpy as np

OBSERVATION, STATE, HIDDEN, ACTIONS, SUPPORT, SIMULATIONS = 4, 8, 16, 2, 10, 50
EPS = 0.001  # of h(x) = sign(x)(sqrt(|x| + 1) - 1) + eps x


def init_network(seed: int) -> dict[str, list[tuple[jax.Array, jax.Array]]]:
    """Each sub-network as [(W, b), (W, b)]: one hidden layer, fan-in scaled normal weights."""
    rng = np.random.default_rng(seed)

    def two_layers(n_in: int, n_out: int) -> list[tuple[jax.Array, jax.Array]]:
        return [(jnp.asarray(rng.standard_normal((a, b)) / np.sqrt(a), jnp.float32),
                 jnp.zeros(b, jnp.float32)) for a, b in ((n_in, HIDDEN), (HIDDEN, n_out))]

    bins = 2 * SUPPORT + 1
    return {"representation": two_layers(OBSERVATION, STATE), "dynamics": two_layers(STATE + ACTIONS, STATE),
            "reward": two_layers(STATE, bins), "value": two_layers(STATE, bins),
            "policy": two_layers(STATE, ACTIONS)}


def forward(layers: list[tuple[jax.Array, jax.Array]], x: jax.Array) -> jax.Array:
    (w1, b1), (w2, b2) = layers
    return jax.nn.elu(x @ w1 + b1) @ w2 + b2


def min_max(state: jax.Array) -> jax.Array:
    low, high = state.min(-1, keepdims=True), state.max(-1, keepdims=True)
    return (state - low) / jnp.maximum(high - low, 1e-5)


def decode(logits: jax.Array) -> jax.Array:
    """Expectation over the support, then h^-1 (written without float32 cancellation)."""
    y = jnp.sum(jax.nn.softmax(logits, -1) * jnp.arange(-SUPPORT, SUPPORT + 1, dtype=jnp.float32), -1)
    c = jnp.abs(y) + 1 + EPS
    root = 2 * c / (jnp.sqrt(1 + 4 * EPS * c) + 1)
    return jnp.sign(y) * (root * root - 1)


def recurrent_fn(params, key, action, state):
    raw = forward(params["dynamics"], jnp.concatenate([state, jax.nn.one_hot(action, ACTIONS)], -1))
    reward = decode(forward(params["reward"], raw))  # from the state before scaling, as here
    next_state = min_max(raw)
    output = mctx.RecurrentFnOutput(reward=reward, discount=jnp.full_like(reward, 0.997),
                                    prior_logits=forward(params["policy"], next_state),
                                    value=decode(forward(params["value"], next_state)))
    return output, next_state


def tree_min_max_q(tree: mctx.Tree, node_index: jax.Array, epsilon: float = 1e-8) -> jax.Array:
    """Children's Q at a node, scaled by the min and max Q over every visited edge of the tree;
    unvisited children get 0 (one tree: mctx applies this per batch element)."""
    visited = tree.children_visits > 0
    edge_q = tree.children_rewards + tree.children_discounts * tree.children_values
    low = jnp.min(jnp.where(visited, edge_q, jnp.inf))
    high = jnp.max(jnp.where(visited, edge_q, -jnp.inf))
    q = tree.qvalues(node_index)
    scaled = jnp.where(high > low, (q - low) / jnp.maximum(high - low, epsilon), q)
    return jnp.where(tree.children_visits[node_index] > 0, scaled, 0.0)


def make_policy(q_mode: str):
    extra = {} if q_mode == "mctx" else {"qtransform": tree_min_max_q}

    @jax.jit
    def policy(params, key, observations):
        state = min_max(forward(params["representation"], observations))
        root = mctx.RootFnOutput(prior_logits=forward(params["policy"], state),
                                 value=decode(forward(params["value"], state)), embedding=state)
        return mctx.muzero_policy(params, key, root, recurrent_fn, num_simulations=SIMULATIONS,
                                  dirichlet_fraction=0.25, dirichlet_alpha=0.25, pb_c_init=1.25,
                                  pb_c_base=19652.0, **extra).action_weights
    return policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, nargs="+", default=[1, 128], help="batch sizes (trees)")
    parser.add_argument("--q", choices=("tree", "mctx"), default="tree", help="Q normalisation (above)")
    parser.add_argument("--blocks", type=int, default=7, help="timed blocks per batch size")
    args = parser.parse_args()
    params = init_network(0)
    policy = make_policy(args.q)
    rng = np.random.default_rng(1)
    result = {}
    for batch in args.batch:
        observations = jnp.asarray(rng.standard_normal((batch, OBSERVATION)), jnp.float32)
        policy(params, jax.random.PRNGKey(0), observations).block_until_ready()  # compile
        calls = max(3, 4000 // batch)
        rates = []
        for block in range(args.blocks):
            start = time.perf_counter()
            for i in range(calls):
                weights = policy(params, jax.random.PRNGKey(block * calls + i), observations)
            weights.block_until_ready()
            rates.append(batch * SIMULATIONS * calls / (time.perf_counter() - start))
        result[str(batch)] = round(statistics.median(rates))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
