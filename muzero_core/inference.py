"""The network's inference path for the search: the weights of `MuZeroNetwork` run in compiled
(numba) loops. At these sizes (16-unit layers) a torch call costs ~500 us of overhead while the
arithmetic takes a few; compiled loops make the search bound by arithmetic instead. Nothing
here imports torch: an actor, the evaluator and reanalysis run on weights decoded to arrays.

`tests/test_inference.py` keeps this in step with the torch module on random inputs."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

from muzero_core.network_shape import SEARCHED, NetworkShape
from muzero_core.value_scaling import EPS, bin_values_array

if TYPE_CHECKING:  # torch is imported by the learner, not by the processes that only search
    from muzero_core.networks import MuZeroNetwork

JIT = {"cache": True, "nogil": True, "fastmath": True, "error_model": "numpy"}


class InferenceWeights(NamedTuple):
    """Per sub-network, its weight matrices [in, out] and biases, as float32 tuples."""

    representation_w: tuple[np.ndarray, ...]
    representation_b: tuple[np.ndarray, ...]
    dynamics_w: tuple[np.ndarray, ...]
    dynamics_b: tuple[np.ndarray, ...]
    reward_w: tuple[np.ndarray, ...]
    reward_b: tuple[np.ndarray, ...]
    value_w: tuple[np.ndarray, ...]
    value_b: tuple[np.ndarray, ...]
    policy_w: tuple[np.ndarray, ...]
    policy_b: tuple[np.ndarray, ...]
    reward_support_size: int
    value_support_size: int
    # support_space "value": each head's scalar is its mean over these bin values h^-1(i);
    # otherwise h^-1 of its mean bin (muzero_core/support.py)
    value_space: bool
    reward_bin_values: np.ndarray
    value_bin_values: np.ndarray


def weights_from_arrays(shape: NetworkShape, state: Mapping[str, np.ndarray]) -> InferenceWeights:
    """A copy of a state dict's arrays (shape.parameter_layout's names) in the layout the
    compiled code reads: each linear layer's weight transposed to [in, out], float32."""
    parts: dict[str, tuple[np.ndarray, ...]] = {}
    sizes = shape.layer_sizes()
    for name in SEARCHED:
        layers = range(len(sizes[name]) - 1)
        # np.array copies: a CPU tensor's .numpy() shares its memory, so without the copy the
        # arrays would follow the training (a transpose of a [1, n] weight is contiguous too)
        parts[f"{name}_w"] = tuple(np.array(np.asarray(state[f"{name}.{2 * i}.weight"]).T, dtype=np.float32,
                                            order="C", copy=True) for i in layers)
        parts[f"{name}_b"] = tuple(np.array(state[f"{name}.{2 * i}.bias"], dtype=np.float32, copy=True)
                                   for i in layers)
    return InferenceWeights(**parts, reward_support_size=shape.reward_support_size,
                            value_support_size=shape.value_support_size,
                            value_space=shape.support_space == "value",
                            reward_bin_values=bin_values_array(shape.reward_support_size).astype(np.float32),
                            value_bin_values=bin_values_array(shape.value_support_size).astype(np.float32))


def export_weights(network: MuZeroNetwork) -> InferenceWeights:
    """A copy of a torch network's weights in the layout the compiled code reads."""
    state = {name: tensor.detach().cpu().numpy() for name, tensor in network.state_dict().items()}
    return weights_from_arrays(network.shape, state)


@nb.njit(**JIT)
def _dense(x: np.ndarray, w: np.ndarray, b: np.ndarray, elu: bool) -> np.ndarray:
    rows, n_in = x.shape
    n_out = w.shape[1]
    out = np.empty((rows, n_out), dtype=np.float32)
    for r in range(rows):
        acc = b.copy()
        for i in range(n_in):
            xi = x[r, i]
            for j in range(n_out):
                acc[j] += xi * w[i, j]
        if elu:
            for j in range(n_out):
                if acc[j] < 0:
                    acc[j] = np.expm1(acc[j])
        out[r] = acc
    return out


@nb.njit(**JIT)
def mlp_forward(x: np.ndarray, ws: tuple, bs: tuple) -> np.ndarray:
    h = x
    last = len(ws) - 1
    for layer in range(len(ws)):
        h = _dense(h, ws[layer], bs[layer], layer < last)
    return h


@nb.njit(**JIT)
def _scale_states(s: np.ndarray) -> None:
    for r in range(s.shape[0]):
        low = s[r].min()
        span = max(s[r].max() - low, np.float32(1e-5))
        for j in range(s.shape[1]):
            s[r, j] = (s[r, j] - low) / span


@nb.njit(**JIT)
def support_to_scalar(logits: np.ndarray, size: int, value_space: bool,
                      values: np.ndarray) -> np.ndarray:
    """support.py's support_to_scalar: h^-1 of the mean bin, or with value_space the mean over
    the bins' values."""
    out = np.empty(logits.shape[0], dtype=np.float32)
    for r in range(logits.shape[0]):
        top = logits[r].max()
        total = 0.0
        expectation = 0.0
        for j in range(logits.shape[1]):
            e = np.exp(logits[r, j] - top)
            total += e
            expectation += e * (values[j] if value_space else j - size)
        y = expectation / total
        if value_space:
            out[r] = y
            continue
        c = abs(y) + 1 + EPS  # h^-1 as in support.py, without the cancelling subtraction
        a = 2 * c / (np.sqrt(1 + 4 * EPS * c) + 1)
        out[r] = np.sign(y) * (a * a - 1)
    return out


@nb.njit(**JIT)
def _softmax_rows(logits: np.ndarray) -> np.ndarray:
    out = np.empty_like(logits)
    for r in range(logits.shape[0]):
        top = logits[r].max()
        total = 0.0
        for j in range(logits.shape[1]):
            out[r, j] = np.exp(logits[r, j] - top)
            total += out[r, j]
        for j in range(logits.shape[1]):
            out[r, j] /= total
    return out


@nb.njit(**JIT)
def _predict(w: InferenceWeights, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    priors = _softmax_rows(mlp_forward(states, w.policy_w, w.policy_b))
    values = support_to_scalar(mlp_forward(states, w.value_w, w.value_b), w.value_support_size,
                               w.value_space, w.value_bin_values)
    return priors, values


@nb.njit(**JIT)
def initial_inference(w: InferenceWeights, observations: np.ndarray):
    """h then f: (states [B, S], priors [B, A], values [B])."""
    states = mlp_forward(observations, w.representation_w, w.representation_b)
    _scale_states(states)
    priors, values = _predict(w, states)
    return states, priors, values


def bootstrap_values(weights: InferenceWeights, observations: np.ndarray) -> np.ndarray:
    """The network's values v(o) [N] of observations [N, O]: one representation and prediction
    call, no search (bootstraps, value-only refreshes, the learner's target network)."""
    return initial_inference(weights, np.ascontiguousarray(observations, np.float32))[2]


@nb.njit(**JIT)
def recurrent_inference(w: InferenceWeights, states: np.ndarray, actions: np.ndarray):
    """g then f: (next states [B, S], rewards [B], priors [B, A], values [B]).

    The first dynamics layer reads [state, one_hot(action)]: the one-hot part is one weight row."""
    w0 = w.dynamics_w[0]
    b0 = w.dynamics_b[0]
    rows, s_dim = states.shape
    n_hidden = w0.shape[1]
    h = np.empty((rows, n_hidden), dtype=np.float32)
    for r in range(rows):
        acc = b0 + w0[s_dim + actions[r]]
        for i in range(s_dim):
            si = states[r, i]
            for j in range(n_hidden):
                acc[j] += si * w0[i, j]
        for j in range(n_hidden):
            if acc[j] < 0:
                acc[j] = np.expm1(acc[j])
        h[r] = acc
    last = len(w.dynamics_w) - 1
    for layer in range(1, len(w.dynamics_w)):
        h = _dense(h, w.dynamics_w[layer], w.dynamics_b[layer], layer < last)
    rewards = support_to_scalar(mlp_forward(h, w.reward_w, w.reward_b), w.reward_support_size,
                                w.value_space, w.reward_bin_values)
    next_states = h  # scaled in place: the reward head read the unscaled state
    _scale_states(next_states)
    priors, values = _predict(w, next_states)
    return next_states, rewards, priors, values
