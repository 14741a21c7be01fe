"""The wire contract: committed stubs are fresh; arrays, games and weights survive the codec and
malformed ones are refused with the field named; no path unpickles."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from muzero_core.game import GameRecord
from muzero_core.networks import MuZeroNetwork, NetworkShape
from services.wire import muzero_pb2 as pb
from services.wire.codec import (
    WireError,
    decode_array,
    decode_game,
    decode_weights,
    encode_array,
    encode_game,
    encode_state_dict,
)
from services.wire.generate import generate

WIRE = Path(__file__).resolve().parents[1] / "services" / "wire"


def test_committed_stubs_are_fresh(tmp_path: Path) -> None:
    generate(tmp_path)
    for name in ("muzero_pb2.py", "muzero_pb2.pyi", "muzero_pb2_grpc.py"):
        fresh = (tmp_path / "services" / "wire" / name).read_text()
        assert fresh == (WIRE / name).read_text(), \
            f"services/wire/{name} is stale: run python -m services.wire.generate"


def game(t: int = 5) -> GameRecord:
    rng = np.random.default_rng(0)
    return GameRecord(rng.standard_normal((t + 1, 4)).astype(np.float32), rng.integers(0, 2, t),
                      np.ones(t, np.float32), np.full((t, 2), 0.5, np.float32),
                      rng.standard_normal(t).astype(np.float32), terminated=False, bootstrap_value=2.5,
                      training_step=7)


def test_game_round_trip() -> None:
    g = game()
    back = decode_game(pb.Game.FromString(encode_game(g, "k1").SerializeToString()), 4, 2)
    for field in ("observations", "actions", "rewards", "policies", "root_values"):
        np.testing.assert_array_equal(getattr(back, field), getattr(g, field))
    assert (back.terminated, back.bootstrap_value, back.training_step) == (False, 2.5, 7)


def test_malformed_arrays_are_named() -> None:
    message = encode_game(game(), "k")
    message.rewards.dtype = "float64"
    with pytest.raises(WireError, match="rewards: dtype must be float32"):
        decode_game(message, 4, 2)
    message = encode_game(game(), "k")
    message.observations.data = message.observations.data[:-3]
    with pytest.raises(WireError, match="observations: .* bytes do not hold shape"):
        decode_game(message, 4, 2)
    message = encode_game(game(), "k")
    with pytest.raises(WireError, match=r"observations: shape must be \[\*, 8\]"):
        decode_game(message, 8, 2)
    bad = game()
    bad.rewards[2] = np.nan
    with pytest.raises(WireError, match="rewards: contains NaN"):
        decode_game(encode_game(bad, "k"), 4, 2)
    with pytest.raises(WireError, match="game_key"):
        decode_game(encode_game(game(), ""), 4, 2)
    with pytest.raises(WireError, match="dtype 'object'"):
        decode_array(pb.Tensor(dtype="object", shape=[1], data=b"x"), "x")


def test_pickle_payloads_are_refused() -> None:
    payload = pickle.dumps(np.ones(3))
    for dtype in ("O", "object", "pickle"):
        with pytest.raises(WireError):
            decode_array(pb.Tensor(dtype=dtype, shape=[3], data=payload), "x")
    # as float32 bytes the length does not fit, and if it did it would be read as numbers only
    with pytest.raises(WireError, match="bytes do not hold"):
        decode_array(pb.Tensor(dtype="float32", shape=[3], data=payload), "x")


def test_weights_round_trip_and_checks() -> None:
    shape = NetworkShape(4, 2, 8, (16,), 5, 20)
    net = MuZeroNetwork(shape)
    # the torch-free layout names exactly the network's parameters, with their shapes
    assert shape.parameter_layout() == {k: tuple(v.shape) for k, v in net.state_dict().items()}
    state = decode_weights(encode_state_dict(net.state_dict()), shape.parameter_layout())
    for name, value in net.state_dict().items():
        assert state[name].dtype == np.float32
        np.testing.assert_array_equal(state[name], value.numpy())
    other = NetworkShape(4, 2, 8, (32,), 5, 20).parameter_layout()
    with pytest.raises(WireError, match="shape must be"):
        decode_weights(encode_state_dict(net.state_dict()), other)
    tensors = encode_state_dict(net.state_dict())[:-1]
    with pytest.raises(WireError, match="missing"):
        decode_weights(tensors, shape.parameter_layout())
    doubled = encode_state_dict({k: v.double() for k, v in net.state_dict().items()})
    with pytest.raises(WireError, match="float32"):
        decode_weights(doubled, shape.parameter_layout())


def test_array_round_trip_dtypes() -> None:
    for a in (np.arange(6, dtype=np.int64).reshape(2, 3), np.ones((0, 4), np.float32), np.array(3.5)):
        np.testing.assert_array_equal(decode_array(encode_array(a), "a"), a)
