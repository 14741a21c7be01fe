"""Malformed requests with a real gRPC client: each is refused with INVALID_ARGUMENT or
FAILED_PRECONDITION and a message naming what was wrong; the service stays up and nothing bad
reaches Redis, the index, or the learner's weights."""

from __future__ import annotations

import pickle
import threading

import grpc
import numpy as np
import pytest
from service_helpers import add_request, make_game, replay_server

from muzero_core.config import load_config
from services.learner import ParametersServicer
from services.runtime.grpc_runtime import Security, ServiceRuntime, connect
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import WireError, decode_array, encode_array, encode_game
from services.wire.fingerprint import differences, make_fingerprint


def refused(call, code: grpc.StatusCode, message: str) -> None:
    with pytest.raises(grpc.RpcError) as err:
        call()
    assert err.value.code() == code, err.value.details()
    assert message in err.value.details(), err.value.details()


def game_message(rng, key: str = "k", length: int = 6) -> pb.Game:
    return encode_game(make_game(length, 0.0, rng), key)


@pytest.fixture
def replay(redis_server):
    with replay_server(redis_server.url, ["min_replay_positions=1"], max_message_bytes=1 << 20) as r:
        yield r


def nothing_stored(r) -> None:
    assert r.store.game_ids() == []
    assert r.servicer.buffer.num_games == 0
    assert r.stub.GetStats(pb.StatsRequest(), timeout=5).games == 0  # and it still answers


def add(r, *games: pb.Game, fingerprint=None):
    request = pb.AddGamesRequest(fingerprint=fingerprint or r.fingerprint, games=list(games))
    return lambda: r.stub.AddGames(request, timeout=10)


def test_wrong_dtype_shape_and_truncated_arrays(replay) -> None:
    rng = np.random.default_rng(0)
    wrong_dtype = game_message(rng)
    wrong_dtype.observations.CopyFrom(encode_array(np.zeros((7, 4), np.float64)))
    refused(add(replay, wrong_dtype), grpc.StatusCode.INVALID_ARGUMENT,
            "games[0]: observations: dtype must be float32, got float64")
    wrong_shape = game_message(rng)
    wrong_shape.policies.CopyFrom(encode_array(np.zeros((6, 3), np.float32)))
    refused(add(replay, wrong_shape), grpc.StatusCode.INVALID_ARGUMENT,
            "policies: shape must be [6, 2], got [6, 3]")
    truncated = game_message(rng)
    truncated.rewards.data = truncated.rewards.data[:-2]
    refused(add(replay, truncated), grpc.StatusCode.INVALID_ARGUMENT,
            "rewards: 22 bytes do not hold shape [6]")
    # one bad game spoils the request: the good one beside it is not stored either
    refused(add(replay, game_message(rng, "good"), wrong_shape), grpc.StatusCode.INVALID_ARGUMENT, "games[1]")
    bad_action = game_message(rng)
    bad_action.actions.CopyFrom(encode_array(np.full(6, 5, np.int64)))
    refused(add(replay, bad_action), grpc.StatusCode.INVALID_ARGUMENT, "actions")
    nothing_stored(replay)


def test_nan_in_rewards_and_priorities(replay) -> None:
    rng = np.random.default_rng(1)
    game = make_game(6, 0.0, rng)
    game.rewards[3] = np.nan
    refused(add(replay, encode_game(game, "nan")), grpc.StatusCode.INVALID_ARGUMENT,
            "rewards: contains NaN or infinity")
    nothing_stored(replay)
    replay.stub.AddGames(add_request(replay.fingerprint, [("ok", make_game(6, 1.0, rng))]), timeout=10)
    before = replay.servicer.buffer.priority.copy()
    request = pb.UpdatePrioritiesRequest(fingerprint=replay.fingerprint,
                                         position_ids=encode_array(np.arange(2, dtype=np.int64)),
                                         priorities=encode_array(np.array([1.0, np.nan], np.float32)))
    refused(lambda: replay.stub.UpdatePriorities(request, timeout=5), grpc.StatusCode.INVALID_ARGUMENT,
            "priorities: contains NaN")
    np.testing.assert_array_equal(replay.servicer.buffer.priority, before)


def test_a_different_config_fingerprint_is_refused(replay) -> None:
    rng = np.random.default_rng(2)
    other = make_fingerprint(load_config("cartpole", ["state_dim=16"]), 4, 3)
    refused(add(replay, game_message(rng), fingerprint=other), grpc.StatusCode.FAILED_PRECONDITION,
            "action_count: here 2, peer 3; state_dim: here 8, peer 16")
    refused(lambda: replay.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=other, batch_size=4),
                                            timeout=5), grpc.StatusCode.FAILED_PRECONDITION, "action_count")
    refused(add(replay, game_message(rng), fingerprint=pb.ConfigFingerprint()),
            grpc.StatusCode.FAILED_PRECONDITION, "no config fingerprint")
    nothing_stored(replay)


def test_huge_messages(replay) -> None:
    rng = np.random.default_rng(3)
    big = encode_game(make_game(40_000, 0.0, rng), "big")  # about 1.4 MB, the limit is 1 MB
    refused(add(replay, big), grpc.StatusCode.INVALID_ARGUMENT, "over the limit of 1048576")
    huge = encode_game(make_game(100_000, 0.0, rng), "huge")  # beyond what the transport takes
    with pytest.raises(grpc.RpcError) as err:
        add(replay, huge)()
    assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
    nothing_stored(replay)


def test_pickled_payloads_never_reach_redis(replay) -> None:
    rng = np.random.default_rng(4)
    message = game_message(rng)
    payload = pickle.dumps({"evil": np.ones(3)})
    message.observations.CopyFrom(pb.Tensor(dtype="object", shape=[7, 4], data=payload))
    refused(add(replay, message), grpc.StatusCode.INVALID_ARGUMENT, "observations: dtype 'object'")
    nothing_stored(replay)


def test_bad_batch_requests_and_targets(replay) -> None:
    rng = np.random.default_rng(5)
    refused(lambda: replay.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=replay.fingerprint,
                                                                  batch_size=0), timeout=5),
            grpc.StatusCode.INVALID_ARGUMENT, "batch_size must be in [1, 4096]")
    replay.stub.AddGames(add_request(replay.fingerprint, [("g", make_game(6, 0.0, rng))]), timeout=10)
    game_id = replay.store.game_ids()[0]
    request = pb.UpdateTargetsRequest(fingerprint=replay.fingerprint, game_id=game_id,
                                      policies=encode_array(np.full((5, 2), 0.5, np.float32)),
                                      root_values=encode_array(np.zeros(6, np.float32)))
    refused(lambda: replay.stub.UpdateTargets(request, timeout=5), grpc.StatusCode.INVALID_ARGUMENT,
            "policies: shape must be [6, 2], got [5, 2]")
    stored = dict(replay.store.load())[game_id]
    assert stored.policies.shape == (6, 2) and (stored.policies != 0.5).any()


def test_weights_requests_from_a_different_run_are_refused() -> None:
    config = load_config("cartpole")
    fingerprint = make_fingerprint(config, 4, 2)
    runtime = ServiceRuntime("learner", "127.0.0.1", 0, None, Security(), 1 << 20)
    params = ParametersServicer(fingerprint)
    pb_grpc.add_ParametersServicer_to_server(params, runtime.server)
    runtime.start(["muzero.v1.Parameters"])
    channel = connect(f"127.0.0.1:{runtime.port}", Security(), 1 << 20)
    try:
        stub = pb_grpc.ParametersStub(channel)
        other = make_fingerprint(load_config("cartpole", ["hidden=[32]"]), 4, 2)
        refused(lambda: stub.GetWeights(pb.GetWeightsRequest(fingerprint=other), timeout=5),
                grpc.StatusCode.FAILED_PRECONDITION, "hidden: here [16], peer [32]")
        # a long poll is answered as soon as a version is published
        result = []
        waiter = threading.Thread(target=lambda: result.append(stub.GetWeights(
            pb.GetWeightsRequest(fingerprint=fingerprint, since_version=0, max_wait_s=10), timeout=20)))
        waiter.start()
        from muzero_core.networks import MuZeroNetwork, NetworkShape
        params.publish(1, 0, 0, MuZeroNetwork(NetworkShape.from_config(config, 4, 2)).state_dict())
        waiter.join(5)
        assert result and result[0].updated and result[0].version == 1
        with pytest.raises(ValueError, match="must grow"):
            params.publish(1, 0, 0, {})
    finally:
        channel.close()
        runtime.stop(0.5)


def test_a_shape_whose_product_wraps_int64_is_refused(replay) -> None:
    rng = np.random.default_rng(6)
    # int64 products 0, 0, -2: they used to pass the byte count check and fail in numpy (UNKNOWN)
    for shape in ([2 ** 62, 4], [2 ** 32, 2 ** 32], [2 ** 63 - 1, 2, 2]):
        with pytest.raises(WireError, match=f"x: {np.prod(shape, dtype=object)} elements is more than"):
            decode_array(pb.Tensor(dtype="float32", shape=shape, data=b""), "x", "float32",
                         (None,) * len(shape))
    message = game_message(rng)
    message.observations.CopyFrom(pb.Tensor(dtype="float32", shape=[2 ** 62, 4], data=b""))
    refused(add(replay, message), grpc.StatusCode.INVALID_ARGUMENT, "games[0]: observations: ")
    message = game_message(rng)
    message.policies.CopyFrom(pb.Tensor(dtype="float32", shape=[1] * 9, data=b"\0" * 4))
    refused(add(replay, message), grpc.StatusCode.INVALID_ARGUMENT, "policies: 9 dimensions")
    nothing_stored(replay)


def test_an_environment_variant_is_another_environment_to_the_peers() -> None:
    plain = make_fingerprint(load_config("paper-lunarlander"), 8, 4)
    variant = make_fingerprint(load_config("paper-lunarlander", ["env_variant=reference-deterministic"]),
                               8, 4)
    assert differences(plain, variant) == [
        "env_id: here 'LunarLander-v3', peer 'LunarLander-v3/reference-deterministic'"]


def test_a_decision_every_n_frames_is_another_environment_to_the_peers() -> None:
    every_frame = make_fingerprint(load_config("paper-lunarlander"), 8, 4)
    repeated = make_fingerprint(load_config("paper-lunarlander", ["action_repeat=4"]), 8, 4)
    both = make_fingerprint(load_config("lunarlander", ["env_variant=reference-deterministic"]), 8, 4)
    assert differences(every_frame, repeated) == [
        "env_id: here 'LunarLander-v3', peer 'LunarLander-v3/action_repeat=4'"]
    assert both.env_id == "LunarLander-v3/reference-deterministic/action_repeat=4"


def test_peers_reading_their_heads_differently_refuse_each_other() -> None:
    """A network's reward and value outputs mean other numbers under the other support_space:
    an actor must not search with a learner's weights read the wrong way. A peer older than the
    field sends none, which reads as MuZero's "transformed"."""
    muzero = make_fingerprint(load_config("cartpole"), 4, 2)
    value = make_fingerprint(load_config("cartpole", ["support_space=value"]), 4, 2)
    assert differences(muzero, value) == ["support_space: here 'transformed', peer 'value'"]
    older = make_fingerprint(load_config("cartpole"), 4, 2)
    older.ClearField("support_space")
    assert differences(muzero, older) == []
    assert differences(value, older) == ["support_space: here 'value', peer 'transformed'"]
