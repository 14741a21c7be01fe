"""What a refresh recomputes (`reanalyze_targets`): a fresh search (MuZero Reanalyze) or, as the
reference code did, only the values from the network, the stored policies kept; in the buffer,
over the replay service's wire and in `muzero train`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from cli_helpers import muzero, rows
from reference_maths import n_step_targets
from service_helpers import add_request, make_game, replay_server
from test_train_cli import TINY

from muzero_core.config import ConfigError, load_config
from muzero_core.game import GameRecord
from muzero_core.inference import bootstrap_values, export_weights
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.search import params_from_config
from muzero_core.self_play import reanalyse
from services.reanalyze import kept_policies
from services.wire import muzero_pb2 as pb
from services.wire.codec import WireError


def stored_game(config, rng: np.random.Generator) -> tuple[ReplayBuffer, int, GameRecord]:
    game = make_game(12, 1.0, rng)
    game.terminated = False  # truncated: the refreshed bootstrap value counts
    rb = ReplayBuffer(observation_dim=4, action_count=2, max_games=10, unroll_steps=config.unroll_steps,
                      td_steps=config.td_steps, discount=config.discount, alpha=1.0, beta=1.0)
    rb.add_game(game)
    return rb, next(iter(rb.games)), game


def test_a_network_value_refresh_keeps_the_policies_and_takes_the_networks_values() -> None:
    torch.manual_seed(0)
    config = load_config("cartpole", ["num_simulations=8", "reanalyze_targets=network-value"])
    weights = export_weights(MuZeroNetwork(NetworkShape.from_config(config, 4, 2)))
    rng = np.random.default_rng(0)
    rb, game_id, game = stored_game(config, rng)
    picked = rb.pick_for_reanalysis(training_step=5)
    assert picked is not None and picked[0] == game_id
    kept = rb.stored_policies(game_id)
    np.testing.assert_array_equal(kept, game.policies)

    policies, values, boot = reanalyse(weights, picked[1], params_from_config(config), rng, kept)
    np.testing.assert_array_equal(policies, game.policies)  # no search: the stored ones
    network = bootstrap_values(weights, game.observations)
    np.testing.assert_allclose(values, network[:-1], rtol=1e-6)
    assert boot == pytest.approx(float(network[-1]))
    assert not np.allclose(values, game.root_values)

    assert rb.update_targets(game_id, policies, values, boot, training_step=5)
    start = rb.games[game_id].first_id - rb.base_id
    np.testing.assert_array_equal(rb.policy[start:start + 12], game.policies)
    np.testing.assert_allclose(rb.value_target[start:start + 13], n_step_targets(
        game.rewards, values, boot, config.td_steps, config.discount), rtol=1e-6)

    searched, _, _ = reanalyse(weights, picked[1], params_from_config(config), rng)
    np.testing.assert_allclose(searched.sum(1), 1.0, rtol=1e-5)  # visit shares of a new search
    assert not np.allclose(searched, game.policies)
    with pytest.raises(ValueError, match="11 stored policies for a game of 12 moves"):
        reanalyse(weights, picked[1], params_from_config(config), rng, kept[:-1])


def test_an_unknown_refresh_is_refused_naming_the_key() -> None:
    with pytest.raises(ConfigError, match="reanalyze_targets.*'values'.*'search', 'network-value'"):
        load_config("cartpole", ["reanalyze_targets=values"])


def test_replay_sends_the_stored_policies_only_for_a_network_value_refresh(redis_server) -> None:
    rng = np.random.default_rng(3)
    game = make_game(9, 2.0, rng)
    for targets, sent in (("network-value", True), ("search", False)):
        with replay_server(redis_server.url, ["min_replay_positions=1",
                                              f"reanalyze_targets={targets}"]) as r:
            r.stub.AddGames(add_request(r.fingerprint, [("g", game)]), timeout=10)
            reply = r.stub.GetGameForReanalysis(pb.ReanalysisRequest(
                fingerprint=r.fingerprint, training_step=10), timeout=10)
            assert reply.found and reply.HasField("policies") is sent
            if sent:  # what the reanalyse service keeps
                np.testing.assert_array_equal(kept_policies(reply, targets, 9, 2), game.policies)
                with pytest.raises(WireError, match=r"policies: shape must be \[9, 3\], got \[9, 2\]"):
                    kept_policies(reply, targets, 9, 3)
            else:
                assert kept_policies(reply, targets, 9, 2) is None
            other = "search" if sent else "network-value"  # a reanalyser started with another config
            with pytest.raises(WireError, match=f"replay's config has reanalyze_targets: {targets}, "
                                                f"this one's {other}"):
                kept_policies(reply, other, 9, 2)


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_muzero_train_refreshes_values_without_search(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = muzero("train", "cartpole", "--steps", "30", "--seed", "1", "--out", str(out), "--quiet",
                  "--set", "reanalyze_targets=network-value", "--set", "reanalyze_fraction=0.5", *TINY)
    assert done.returncode == 0, done.stderr
    assert int(rows(out / "metrics.csv")[-1]["reanalysed_games"]) > 0
