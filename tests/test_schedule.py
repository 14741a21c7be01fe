"""One schedule for both modes (muzero_core/schedule.py): when to evaluate and to checkpoint.
The rule on its own; `muzero train` (every step seen) evaluating and checkpointing exactly where
it says; and the evaluator service, following a real learner's weights over gRPC, taking the
same decisions for the same sequence of published steps. The rate limit and the reanalysis
budget: the replay service and the trainer's `RunSchedule` hold back the same side on the same
script, and both go on from their counts after a restart (a checkpoint, Redis)."""

from __future__ import annotations

import argparse
import csv
import threading
import uuid
from pathlib import Path

import grpc
import numpy as np
import pytest
import torch
from service_helpers import TINY, add_request, make_game, replay_server, wait_for
from test_health_truth import serve

from muzero_cli.embedded_trainer import EmbeddedTrainer
from muzero_core.config import load_config
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.schedule import GREEDY, REFERENCE, EvaluationSchedule, RunSchedule, checkpoint_due, due
from services.evaluator import EvaluatorService
from services.learner import ParametersServicer
from services.runtime.context import ServiceContext
from services.runtime.grpc_runtime import Security, ServiceRuntime
from services.runtime.settings import add_serve_arguments, settings_from_args
from services.wire import muzero_pb2 as pb
from services.wire import muzero_pb2_grpc as pb_grpc
from services.wire.fingerprint import make_fingerprint


def evaluated_steps(path: Path) -> list[int]:
    with open(path) as f:
        return [int(float(row["training_step"])) for row in csv.DictReader(f)]


def decisions(schedule: EvaluationSchedule, steps: list[int]) -> dict[str, list[int]]:
    taken: dict[str, list[int]] = {p: [] for p in schedule.intervals}
    for step in steps:
        for protocol in schedule.take(step):
            taken[protocol].append(step)
    return taken


def test_every_step_seen_evaluates_at_the_multiples_and_the_end() -> None:
    config = load_config("cartpole", ["eval_interval=10", "reference_eval_interval=25",
                                      "training_steps=57"])
    taken = decisions(EvaluationSchedule(config), list(range(58)))
    assert taken == {GREEDY: [0, 10, 20, 30, 40, 50, 57], REFERENCE: [0, 25, 50, 57]}


def test_sparse_steps_take_the_first_of_each_window_without_drifting() -> None:
    config = load_config("cartpole", ["eval_interval=10", "training_steps=50"])
    # a learner publishing every 7 steps: 0 7 14 21 28 35 42 49, then the final 50
    taken = decisions(EvaluationSchedule(config), [*range(0, 50, 7), 50])
    assert taken[GREEDY] == [0, 14, 21, 35, 42, 50]  # not 0, 14, 28, 42 (last + interval)


def test_a_resumed_schedule_goes_on_from_its_last_step() -> None:
    config = load_config("cartpole", ["eval_interval=10", "training_steps=100"])
    schedule = EvaluationSchedule(config, {GREEDY: 30})
    assert decisions(schedule, [30, 31, 39, 40, 41])[GREEDY] == [40]
    assert not due(40, 40, 10, final=True)  # the same snapshot again is never due twice
    assert due(None, 13, 10, final=False)  # never evaluated: the first step seen


def test_checkpoints_every_interval_and_at_the_last_step() -> None:
    config = load_config("cartpole", ["checkpoint_interval=7", "pretrain_steps=3", "reconstruction_weight=1",
                                      "training_steps=20"])
    assert [s for s in range(24) if checkpoint_due(config, s)] == [0, 7, 14, 21, 23]


def test_muzero_train_evaluates_and_checkpoints_where_the_schedule_says(tmp_path: Path) -> None:
    overrides = [*TINY[:-1], "training_steps=25", "eval_interval=10", "checkpoint_interval=7",
                 "eval_episodes=1", "min_replay_positions=64", "deterministic=true"]
    config = load_config("cartpole", overrides)
    written: list[int] = []

    class Recording(EmbeddedTrainer):  # the folder keeps the last two: record each as written
        def _checkpoint(self) -> None:
            written.append(self.learner.step)
            super()._checkpoint()

    Recording(config, tmp_path, show_progress=False).run()
    evaluated = evaluated_steps(tmp_path / "eval.csv")
    assert evaluated == decisions(EvaluationSchedule(config), list(range(26)))[GREEDY] == [0, 10, 20, 25]
    assert written == [s for s in range(1, 26) if checkpoint_due(config, s)] == [7, 14, 21, 25]


@pytest.mark.parametrize("published", [[0, 7, 14, 21, 28, 35, 42, 49, 50]])
def test_the_evaluator_service_takes_the_same_decisions(tmp_path: Path, published: list[int]) -> None:
    overrides = [*TINY[:-1], "training_steps=50", "eval_interval=10", "eval_episodes=1"]
    config = load_config("cartpole", overrides)
    shape = NetworkShape.from_config(config, 4, 2)
    fingerprint = make_fingerprint(config, 4, 2)
    params = ParametersServicer(fingerprint)
    learner = serve(params, pb_grpc.add_ParametersServicer_to_server)
    parser = argparse.ArgumentParser()
    add_serve_arguments(parser)
    args = parser.parse_args(["evaluator", "--grpc-port", "0", "--metrics-port", "0",
                              "--learner-address", f"127.0.0.1:{learner.port}", "--out", str(tmp_path),
                              *[x for item in overrides for x in ("--set", item)]])
    settings = settings_from_args(args)
    runtime = ServiceRuntime("evaluator", "127.0.0.1", 0, None, Security(), settings.max_message_bytes)
    evaluator = EvaluatorService(ServiceContext(settings, runtime, fingerprint, shape))
    torch.manual_seed(0)
    weights = MuZeroNetwork(shape).state_dict()
    runner = threading.Thread(target=evaluator.run, daemon=True)
    try:
        runner.start()
        for version, step in enumerate(published, start=1):
            params.publish(version, step, step, weights)
            # one decision per published step: the next is published once this one is taken
            wait_for(lambda v=version: evaluator.decided_version == v, 60, f"a decision on version {version}")
        evaluated = evaluated_steps(tmp_path / "eval.csv")
        expected = decisions(EvaluationSchedule(config), published)[GREEDY]
        assert evaluated == expected == [0, 14, 21, 35, 42, 50]
    finally:
        runtime.stop_event.set()
        runner.join(10)
        runtime.stop(0)
        learner.stop(0)


def test_the_replay_service_and_the_trainer_hold_back_the_same_side(tmp_path: Path, redis_server) -> None:
    """The rate limit: one script of inserts and sample attempts, played against the replay
    service over gRPC (real Redis) and against the limiter `muzero train` builds; each step's
    decision (stored or held back, sampled or held back) is the same in both modes."""
    overrides = [*TINY[:-1], "training_steps=100", "min_replay_positions=10",
                 "train_steps_per_env_step=0.1", "rate_limit_slack=5", "batch_size=4"]
    script = [("insert", 100), *[("sample", 0)] * 16, ("insert", 100), ("sample", 0), ("insert", 50),
              ("insert", 50), ("insert", 50), *[("sample", 0)] * 5, ("insert", 50), ("sample", 0)]
    rng = np.random.default_rng(5)

    served: list[tuple[str, bool]] = []
    with replay_server(redis_server.url, overrides, insert_wait_s=0.05) as r:
        for i, (what, length) in enumerate(script):
            if what == "insert":
                try:
                    r.stub.AddGames(add_request(r.fingerprint, [(f"g{i}", make_game(length, 0.0, rng))]),
                                    timeout=30)
                    served.append((what, True))
                except grpc.RpcError as exc:
                    assert exc.code() == grpc.StatusCode.RESOURCE_EXHAUSTED, exc
                    served.append((what, False))
            else:
                reply = r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=4,
                                                                 max_wait_s=0), timeout=30)
                served.append((what, reply.ready))

    schedule = EmbeddedTrainer(load_config("cartpole", overrides), tmp_path, show_progress=False).schedule
    embedded: list[tuple[str, bool]] = []
    stored = 0
    for what, length in script:
        if what == "insert":
            allowed = schedule.insert_block_reason(stored) is None
            if allowed:
                schedule.stored(length)
                stored += length
        else:
            allowed = schedule.sample_block_reason(stored) is None
            if allowed:
                schedule.sampled()
        embedded.append((what, allowed))

    assert served == embedded
    assert ("sample", False) in served and ("insert", False) in served  # both sides were held back


def test_the_replay_service_and_the_trainer_hand_out_the_same_reanalysis(tmp_path: Path,
                                                                          redis_server) -> None:
    """The reanalysis budget: games of different lengths stored, then requests for a game to
    reanalyse, against the replay service over gRPC (real Redis) and the `RunSchedule` of
    `muzero train`: the same requests are granted, the same refused for the budget."""
    overrides = [*TINY[:-1], "min_replay_positions=1", "reanalyze=true", "reanalyze_fraction=0.4"]
    script = [("insert", 30), *[("reanalyse", 0)] * 3, ("insert", 50), ("insert", 20),
              *[("reanalyse", 0)] * 4, ("insert", 100), *[("reanalyse", 0)] * 4]
    rng = np.random.default_rng(6)
    games = {i: make_game(length, float(i), rng) for i, (what, length) in enumerate(script)
             if what == "insert"}

    served: list[tuple[str, bool]] = []
    with replay_server(redis_server.url, overrides) as r:
        for i, (what, _) in enumerate(script):
            if what == "insert":
                r.stub.AddGames(add_request(r.fingerprint, [(f"g{i}", games[i])]), timeout=30)
                served.append((what, True))
                continue
            reply = r.stub.GetGameForReanalysis(pb.ReanalysisRequest(fingerprint=r.fingerprint,
                                                                     training_step=1), timeout=30)
            assert reply.found or "budget" in reply.reason, reply.reason
            served.append((what, reply.found))

    # the trainer's side: its schedule decides, its replay buffer picks the game
    trainer = EmbeddedTrainer(load_config("cartpole", overrides), tmp_path, show_progress=False)
    embedded: list[tuple[str, bool]] = []
    for i, (what, _) in enumerate(script):
        if what == "insert":
            trainer.replay.add_game(games[i])
            trainer.schedule.stored(games[i].length)
            embedded.append((what, True))
            continue
        allowed = trainer.schedule.reanalysis_block_reason() is None
        picked = trainer.replay.pick_for_reanalysis(1) if allowed else None
        if picked is not None:
            trainer.schedule.reanalysed(len(picked[1]) - 1)
        embedded.append((what, picked is not None))

    assert served == embedded
    assert ("reanalyse", False) in served and ("reanalyse", True) in served


def test_a_restarted_replay_goes_on_from_its_counts_as_a_resumed_trainer_does(redis_server) -> None:
    """The replay saves the schedule's counts in Redis (its health loop, every few seconds);
    the next replay on the prefix starts from them, as `muzero train --resume` starts from its
    checkpoint's. Counting from 0 again, the restarted replay would let the learner, already
    at the end of its window, take `rate_limit_slack` more batches without a new game."""
    overrides = [*TINY[:-1], "min_replay_positions=10", "train_steps_per_env_step=0.1",
                 "rate_limit_slack=5", "batch_size=4", "reanalyze=true", "reanalyze_fraction=0.5"]
    prefix = f"test-{uuid.uuid4().hex[:8]}"
    rng = np.random.default_rng(7)

    def sample(r) -> bool:
        return r.stub.SampleBatch(pb.SampleBatchRequest(fingerprint=r.fingerprint, batch_size=4,
                                                        max_wait_s=0), timeout=30).ready

    with replay_server(redis_server.url, overrides, prefix=prefix, as_served=True) as r:
        r.stub.AddGames(add_request(r.fingerprint, [("g0", make_game(100, 0.0, rng))]), timeout=30)
        granted = [sample(r) for _ in range(16)]
        assert granted == [True] * 15 + [False]  # 0.1 x 100 + 5 batches
        assert r.stub.GetGameForReanalysis(pb.ReanalysisRequest(fingerprint=r.fingerprint,
                                                                training_step=1), timeout=30).found
        r.servicer.check_redis()  # the health loop's turn: the counts go to Redis
        before = r.servicer.schedule.counts()
    try:
        with replay_server(redis_server.url, overrides, prefix=prefix, as_served=True) as r:
            assert r.servicer.schedule.counts() == before
            assert not sample(r)  # still at the end of its window
            stats = r.stub.GetStats(pb.StatsRequest(), timeout=30)
            assert (stats.positions_added_total, stats.batches_sampled_total) == (100, 15)
            # the budget too: 100 played, 100 reanalysed at 0.5 (ratio 1) is spent
            reply = r.stub.GetGameForReanalysis(pb.ReanalysisRequest(fingerprint=r.fingerprint,
                                                                     training_step=1), timeout=30)
            assert not reply.found and "budget" in reply.reason
    finally:
        r.store.clear()

    # the same rule in process: a trainer's schedule restored from the counts decides the same
    restored = RunSchedule(load_config("cartpole", overrides))
    restored.load_counts(before)
    assert restored.sample_block_reason(100) is not None
    assert restored.reanalysis_block_reason() is not None
