"""`target_network_interval`: value targets that bootstrap from a target network's value of
o_{t+n}, computed when the batch is drawn, instead of the values stored with each game; in the
buffer, the learner, over the replay service's wire and in `muzero train`."""

from __future__ import annotations

from pathlib import Path

import grpc
import numpy as np
import pytest
import torch
from cli_helpers import muzero, rows
from service_helpers import add_request, make_game, replay_server
from test_train_cli import TINY

from muzero_core.config import ConfigError, load_config
from muzero_core.game import GameRecord
from muzero_core.inference import bootstrap_values, export_weights
from muzero_core.learner import Learner
from muzero_core.networks import NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from services.wire import muzero_pb2 as pb
from services.wire.codec import decode_batch
from services.wire.fingerprint import make_fingerprint

UNROLL, TD, DISCOUNT = 5, 4, 0.9


def games(rng: np.random.Generator) -> list[GameRecord]:
    """Terminated and truncated games, some shorter than the unroll plus n; random rewards."""
    out = []
    for i, (length, terminated) in enumerate(((3, True), (12, False), (7, True), (2, False), (20, True))):
        game = make_game(length, float(i), rng)
        game.rewards = rng.normal(0, 3, length).astype(np.float32)
        game.terminated = terminated
        game.bootstrap_value = 0.0 if terminated else float(rng.normal(0, 10))
        out.append(game)
    return out


def buffers(fresh: bool) -> ReplayBuffer:
    return ReplayBuffer(4, 2, max_games=10, unroll_steps=UNROLL, td_steps=TD, discount=DISCOUNT,
                        alpha=1.0, beta=1.0, fresh_bootstrap=fresh)


def test_the_bootstrap_left_to_the_learner_rebuilds_the_stored_targets() -> None:
    """With the stored values put back as the 'target network', the fresh-bootstrap batch gives
    exactly the stored-value batch's targets: the rewards, the horizon cut at a game's end, the
    discount power and the zero past a termination all agree."""
    rng = np.random.default_rng(0)
    stored, fresh = buffers(False), buffers(True)
    recorded = games(rng)
    for game in recorded:
        stored.add_game(game)
        fresh.add_game(game)
    ids = np.concatenate([stored.game_position_ids(g) for g in stored.games])
    a, b = stored.batch_at(ids), fresh.batch_at(ids)
    assert a.bootstrap_observations.shape == (len(ids), 0, 4) and a.bootstrap_discounts.shape == (len(ids), 0)
    assert b.bootstrap_observations.shape == (len(ids), UNROLL + 1, 4)
    # the observations carry (game tag, t): look the stored value of o_{t+h} up by them
    tags = b.bootstrap_observations[..., 0].astype(int)
    steps = b.bootstrap_observations[..., 1].astype(int)
    values = np.array([[np.append(recorded[g].root_values, recorded[g].bootstrap_value)[t]
                        for g, t in zip(row_g, row_t)] for row_g, row_t in zip(tags, steps)])
    np.testing.assert_allclose(b.target_values + b.bootstrap_discounts * values, a.target_values,
                               rtol=1e-5, atol=1e-4)
    # the horizon: t + k + h, h = min(n, T - t - k), and nothing follows a termination
    t0 = a.observations[:, 0, 1].astype(int)[:, None] + np.arange(UNROLL + 1)
    lengths = np.array([recorded[g].length for g in tags[:, 0]])[:, None]
    np.testing.assert_array_equal(steps, np.minimum(np.minimum(t0, lengths) + TD, lengths))
    terminated_end = np.array([recorded[g].terminated for g in tags[:, 0]])[:, None] & (steps == lengths)
    assert (b.bootstrap_discounts[terminated_end] == 0).all()
    inside = (steps < lengths) & (t0 <= lengths)
    np.testing.assert_allclose(b.bootstrap_discounts[inside], DISCOUNT ** TD, rtol=1e-6)
    # everything else is the same batch
    for name in ("observations", "actions", "target_rewards", "target_policies", "mask",
                 "target_mask", "policy_mask"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def learner_and_batch(interval: int) -> tuple[Learner, ReplayBuffer]:
    config = load_config("cartpole", [f"target_network_interval={interval}", f"unroll_steps={UNROLL}",
                                      f"td_steps={TD}", "state_dim=4", "hidden=[16]", "batch_size=16"])
    rb = ReplayBuffer.from_config(config, 4, 2)
    for game in games(np.random.default_rng(1)):
        rb.add_game(game)
    return Learner(config, NetworkShape.from_config(config, 4, 2), seed=0), rb


def test_the_learner_bootstraps_from_weights_copied_every_interval_steps() -> None:
    learner, rb = learner_and_batch(interval=3)
    rng = np.random.default_rng(2)
    snapshots = []
    for step in range(7):
        batch = rb.sample_batch(16, rng)
        if step % 3 == 0:  # the copy the next three steps bootstrap from
            snapshots.append(export_weights(learner.network))
        target = bootstrap_values(snapshots[-1], batch.bootstrap_observations.reshape(-1, 4))
        expected = batch.target_values + batch.bootstrap_discounts * target.reshape(16, UNROLL + 1)
        np.testing.assert_allclose(learner.with_bootstrap(batch).target_values, expected, rtol=1e-4,
                                   atol=1e-4)
        if step % 3 == 1:  # not the network being trained: it moved since the copy
            now = bootstrap_values(export_weights(learner.network),
                                   batch.bootstrap_observations.reshape(-1, 4))
            assert not np.allclose(now, target)
        terms, priorities = learner.train_step(batch)
        assert np.isfinite(terms["value"]) and priorities is not None


def test_a_batch_without_bootstraps_is_refused_naming_the_key() -> None:
    learner, _ = learner_and_batch(interval=5)
    rb = buffers(False)
    for game in games(np.random.default_rng(3)):
        rb.add_game(game)
    with pytest.raises(ValueError, match=r"target_network_interval=5 needs the batch's bootstrap "
                                         r"observations \[8, 6, O\].*got \[8, 0, 4\]"):
        learner.train_step(rb.sample_batch(8, np.random.default_rng(0)))
    with pytest.raises(ConfigError, match="target_network_interval"):
        load_config("cartpole", ["target_network_interval=-1"])


def test_replay_leaves_the_bootstrap_to_the_learner_and_refuses_a_peer_that_disagrees(redis_server) -> None:
    rng = np.random.default_rng(4)
    with replay_server(redis_server.url, ["min_replay_positions=1", "target_network_interval=100"]) as r:
        game = make_game(30, 1.0, rng)
        game.terminated = False  # truncated: every target bootstraps (td_steps 50 reach o_T)
        r.stub.AddGames(add_request(r.fingerprint, [("g", game)]), timeout=10)
        reply = r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=8),
                                   timeout=10)
        batch = decode_batch(reply.batch)
        k1 = r.config.unroll_steps + 1
        assert batch.bootstrap_observations.shape == (8, k1, 4) and batch.bootstrap_discounts.shape == (8, k1)
        assert (batch.bootstrap_discounts[batch.mask > 0] > 0).all()
        stale = make_fingerprint(load_config("cartpole"), 4, 2)  # a learner without a target network
        with pytest.raises(grpc.RpcError) as refused:
            r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=stale, batch_size=8), timeout=10)
        assert "bootstrap_from_target_network: here True, peer False" in refused.value.details()


@pytest.mark.slow  # processes for tens of seconds: the full suite, not the everyday tier
def test_muzero_train_with_a_target_network(tmp_path: Path) -> None:
    out = tmp_path / "run"
    torch.manual_seed(0)
    done = muzero("train", "cartpole", "--steps", "30", "--seed", "1", "--out", str(out), "--quiet",
                  "--set", "target_network_interval=10", *TINY)
    assert done.returncode == 0, done.stderr
    assert int(rows(out / "metrics.csv")[-1]["step"]) == 30
    # the target network is the learner's weights as they were at step 20, the last multiple of
    # the interval the learner passed before its last update (checkpoints every 10 steps: TINY)
    at_20, at_30 = (torch.load(out / "checkpoints" / f"step_{n}.pt", weights_only=True)["learner"]
                    for n in (20, 30))
    assert at_30["target_step"] == 20
    assert at_30["target"].keys() == at_20["model"].keys()
    for name, weights in at_30["target"].items():
        torch.testing.assert_close(weights, at_20["model"][name], rtol=0, atol=0)
    assert any(not torch.equal(at_30["target"][n], at_30["model"][n]) for n in at_30["model"])
