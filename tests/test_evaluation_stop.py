"""An evaluation stops between moves once its stop event is set (a service asked to stop must
not play on), and without one it plays every episode to its end."""

from __future__ import annotations

import threading

import pytest
import torch

from muzero_core.config import load_config
from muzero_core.inference import export_weights
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.self_play import evaluate, evaluate_protocol


class StopAfter(threading.Event):
    """An event that reads as set from its `n`-th check on, counting the checks."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n, self.checks = n, 0

    def is_set(self) -> bool:
        self.checks += 1
        return self.checks >= self.n


@pytest.fixture(scope="module")
def setup():
    config = load_config("cartpole", ["num_simulations=4", "eval_episodes=3", "max_episode_steps=50"])
    torch.manual_seed(0)
    net = MuZeroNetwork(NetworkShape.from_config(config, 4, 2))
    return config, export_weights(net)


def test_an_unset_stop_changes_nothing(setup) -> None:
    config, weights = setup
    plain = evaluate(config, weights, 3, seed=5)
    never = StopAfter(10**9)
    assert evaluate(config, weights, 3, seed=5, stop=never) == plain
    assert plain is not None and len(plain) == 3 and all(r >= 1 for r in plain)
    assert never.checks >= max(plain)  # checked before every move of the longest episode


@pytest.mark.parametrize("n", [1, 3])
def test_a_set_stop_ends_the_evaluation_at_the_next_move(setup, n: int) -> None:
    config, weights = setup
    assert min(evaluate(config, weights, 3, seed=5)) > n  # the episodes outlast the stop
    stop = StopAfter(n)
    assert evaluate(config, weights, 3, seed=5, stop=stop) is None
    assert stop.checks == n  # not one move played after it read as set
    assert evaluate_protocol(config, weights, 0, "reference", StopAfter(1)) is None
