"""eval_simulations: the greedy evaluations search with their own budget, while the reference
protocol and everything else keep num_simulations; and a budget below 0 is refused by name."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import torch

from muzero_core import self_play
from muzero_core.config import ConfigError, MuZeroConfig, load_config
from muzero_core.inference import export_weights
from muzero_core.networks import MuZeroNetwork, NetworkShape


def budgets_searched(config: MuZeroConfig, protocol: str, monkeypatch: pytest.MonkeyPatch) -> set[int]:
    """The simulations of every search one evaluation makes, read from the visits they return."""
    torch.manual_seed(0)
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))
    seen: set[int] = set()
    original = self_play.search

    def recording(*args: Any, **kwargs: Any) -> Any:
        result = original(*args, **kwargs)
        seen.update(int(n) for n in np.asarray(result.visit_counts).sum(1))
        return result

    monkeypatch.setattr(self_play, "search", recording)
    assert self_play.evaluate_protocol(config, weights, 0, protocol) is not None
    return seen


@pytest.mark.parametrize("eval_simulations, greedy", [(0, 6), (17, 17)])
def test_greedy_evaluations_search_with_their_own_budget(eval_simulations: int, greedy: int,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    config = load_config("cartpole", ["num_simulations=6", f"eval_simulations={eval_simulations}",
                                      "eval_episodes=2", "max_episode_steps=20"])
    assert self_play.greedy_simulations(config) == greedy
    assert budgets_searched(config, "greedy", monkeypatch) == {greedy}
    assert budgets_searched(config, "reference", monkeypatch) == {6}  # the acting budget


def test_a_negative_budget_is_refused_by_name() -> None:
    with pytest.raises(ConfigError, match="'eval_simulations': must be 0 or more, got -1"):
        load_config("cartpole", ["eval_simulations=-1"])
