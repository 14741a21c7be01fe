"""Issue 35, finding 7: reanalysis results only from the reanalyser a game was handed to, and
training steps no learner can have reached refused (they froze a game's targets for good), on
real gRPC and real Redis."""

from __future__ import annotations

import grpc
import numpy as np
import pytest
from service_helpers import add_request, make_game, replay_server

from services.replay.replay_service import MAX_TRAINING_STEP, STEP_SLACK
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.codec import encode_array

OVERRIDES = ["min_replay_positions=1", "reanalyze_fraction=0.5"]


def _claim(stub, fingerprint, step: int) -> pb.ReanalysisGame:
    return stub.GetGameForReanalysis(pb.ReanalysisRequest(fingerprint=fingerprint, training_step=step),
                                     timeout=10)


def _targets(stub, fingerprint, game_id: int, step: int, length: int = 6, value: float = 1.0):
    return stub.UpdateTargets(pb.UpdateTargetsRequest(
        fingerprint=fingerprint, game_id=game_id,
        policies=encode_array(np.full((length, 2), 0.5, np.float32)),
        root_values=encode_array(np.full(length, value, np.float32)), bootstrap_value=0.0,
        training_step=step), timeout=10)


def _add(r, key: str, step: int, rng: np.random.Generator, length: int = 6) -> pb.AddGamesResponse:
    request = add_request(r.fingerprint, [(key, make_game(length, 0.0, rng))])
    request.games[0].training_step = step
    return r.stub.AddGames(request, timeout=10)


def _refused(call, code: grpc.StatusCode) -> str:
    with pytest.raises(grpc.RpcError) as err:
        call()
    assert err.value.code() == code, err.value.details()
    return err.value.details()


def test_targets_are_taken_only_from_the_reanalyser_that_claimed_the_game(redis_server) -> None:
    rng = np.random.default_rng(0)
    with replay_server(redis_server.url, OVERRIDES) as r:
        _add(r, "g", 0, rng)
        game_id = r.store.game_ids()[0]
        # nobody claimed it: refused, however new the step says it is, and nothing is written
        details = _refused(lambda: _targets(r.stub, r.fingerprint, game_id, 5000), grpc.StatusCode.ABORTED)
        assert f"game {game_id} is not claimed by this caller" in details
        assert dict(r.store.load())[game_id].training_step == 0
        # claimed by one reanalyser: another (its own connection) is refused, the claimer is not
        other = grpc.insecure_channel(f"127.0.0.1:{r.runtime.port}",
                                      options=[("grpc.use_local_subchannel_pool", 1)])
        try:
            assert _claim(r.stub, r.fingerprint, 100).game_id == game_id
            _refused(lambda: _targets(pb_grpc.ReplayStub(other), r.fingerprint, game_id, 100),
                     grpc.StatusCode.ABORTED)
            # nor can another's malformed result take the game out of reanalysis
            _refused(lambda: _targets(pb_grpc.ReplayStub(other), r.fingerprint, game_id, 100, length=5),
                     grpc.StatusCode.INVALID_ARGUMENT)
            assert game_id not in r.servicer.unreanalysable
        finally:
            other.close()
        done = _targets(r.stub, r.fingerprint, game_id, 100, value=7.0)
        assert done.updated and not done.stale
        stored = dict(r.store.load())[game_id]
        assert stored.training_step == 100 and (stored.root_values == 7.0).all()
        # the claim is spent: a second result (from a caller that held it once) is refused too
        _refused(lambda: _targets(r.stub, r.fingerprint, game_id, 200), grpc.StatusCode.ABORTED)
        assert r.servicer.metrics.unclaimed_targets._value.get() == 3


def test_unclaimed_results_cannot_spend_beyond_the_reanalysis_budget(redis_server) -> None:
    """Every result counts against the budget, since each needs a claim, and claims are counted."""
    rng = np.random.default_rng(1)
    with replay_server(redis_server.url, ["min_replay_positions=1", "reanalyze_fraction=0.2"]) as r:
        for i in range(4):
            _add(r, f"g{i}", 0, rng, length=20)
        updated = 0
        for game_id in r.store.game_ids():
            try:
                updated += _targets(r.stub, r.fingerprint, game_id, 10, length=20).updated
            except grpc.RpcError as exc:
                assert exc.code() == grpc.StatusCode.ABORTED
        assert updated == 0 and r.servicer.schedule.reanalysis.reanalysed == 0


def test_a_step_no_learner_reached_is_refused_naming_the_field(redis_server) -> None:
    rng = np.random.default_rng(2)
    with replay_server(redis_server.url, OVERRIDES) as r:
        for step in (-1, -(1 << 63), (1 << 63) - 1, MAX_TRAINING_STEP + 1):
            details = _refused(lambda s=step: _add(r, "bad", s, rng), grpc.StatusCode.INVALID_ARGUMENT)
            assert "games[0].training_step" in details and str(step) in details
        # an empty replay knows no step (a learner resumed from a checkpoint onto a new Redis)
        assert _add(r, "resumed", 50_000, rng).stored == 1
        limit = 50_000 + max(STEP_SLACK, 50_000)
        assert r.servicer.step_limit() == limit
        details = _refused(lambda: _add(r, "ahead", limit + 1, rng), grpc.StatusCode.INVALID_ARGUMENT)
        assert "games[0].training_step" in details and f"at most {limit}" in details
        assert _add(r, "newest", limit, rng).stored == 1
        limit = 2 * limit
        # the reanalysers' step moves it on; beyond it is refused, before any game is handed out
        details = _refused(lambda: _claim(r.stub, r.fingerprint, 1 << 62), grpc.StatusCode.INVALID_ARGUMENT)
        assert "training_step" in details and str(1 << 62) in details
        picked = _claim(r.stub, r.fingerprint, limit)
        assert picked.found
        # a result claiming 2^62 (it would freeze the game's targets for good) is refused, and
        # the game stays the claimer's, with its targets as they were
        details = _refused(lambda: _targets(r.stub, r.fingerprint, picked.game_id, 1 << 62),
                           grpc.StatusCode.INVALID_ARGUMENT)
        assert f"game {picked.game_id}: training_step {1 << 62}" in details
        assert r.servicer.buffer.games[picked.game_id].training_step < limit
        assert _targets(r.stub, r.fingerprint, picked.game_id, limit).updated
        # batches served move it on: the learner trains a step on each
        before = r.servicer.step_limit()
        for _ in range(3):
            r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=8), timeout=10)
        assert r.servicer.step_limit() == before + 2 * 3
