"""The whole system as separate processes on loopback (the `muzero up` stack): real Redis,
replay, learner, evaluator, reanalyze and 2 actors talking gRPC."""

from __future__ import annotations

import statistics
import time
import uuid

import pytest
from cli_helpers import rows
from service_helpers import SERVING, TINY, free_port, health_status, metric, scrape, wait_for

from services.launcher import LocalStack

# long multi-process: every service in its own process
pytestmark = pytest.mark.slow

REANALYZE_FRACTION = 0.1
E2E = [*TINY[:-1], "training_steps=600", "reconstruction_weight=1", "consistency_weight=1",
       f"reanalyze_fraction={REANALYZE_FRACTION}", "reference_eval_interval=20"]

EXPECTED_METRICS = {
    "replay": ["muzero_replay_games", "muzero_replay_positions", "muzero_replay_samples_per_insert_ratio",
               "muzero_replay_games_added_total", "muzero_replay_batches_sampled_total",
               "muzero_grpc_errors_total"],
    "learner": ["muzero_learner_loss", "muzero_learner_steps_total", "muzero_learner_steps_per_second",
                "muzero_learner_weights_version", "muzero_grpc_errors_total"],
    "actor": ["muzero_actor_env_steps_per_second", "muzero_actor_env_steps_total",
              "muzero_actor_mcts_simulations_per_second", "muzero_actor_episode_reward",
              "muzero_actor_weights_version", "muzero_actor_weights_version_lag", "muzero_grpc_errors_total"],
    "reanalyze": ["muzero_reanalyze_games_total", "muzero_reanalyze_mcts_simulations_per_second"],
    "evaluator": ["muzero_evaluator_episode_reward", "muzero_evaluator_training_step"],
}


def test_every_service_in_its_own_process(redis_server, tmp_path) -> None:
    prefix = f"e2e-{uuid.uuid4().hex[:8]}"
    stack = LocalStack("cartpole", actors=2, out=tmp_path, redis_url=redis_server.url, redis_prefix=prefix,
                       overrides=E2E)
    stack.start()
    try:
        for launched in stack.launched:
            # six processes start at once on 2 cores: 180 s, as the other stacks' tests allow
            # (a CI run on a slow sitting passed 90 s with an actor not yet serving; it says why)
            wait_for(lambda x=launched: health_status(x.grpc_port) == SERVING, 180,
                     f"{launched.name} SERVING",
                     problem=lambda x=launched: x.log_path.read_text(errors="replace")[-3000:])
        learner = stack.find("learner")
        first_version = wait_for(
            lambda: metric(scrape(learner.metrics_port), "muzero_learner_weights_version"), 60,
            "a first weights version")
        wait_for(lambda: len(rows(tmp_path / "eval.csv")) >= 4, 240, "four evaluation rows")
        assert metric(scrape(learner.metrics_port), "muzero_learner_weights_version") > first_version

        # games are in Redis, whole
        client = redis_server.client()
        game_ids = client.lrange(f"{prefix}:order", 0, -1)
        assert len(game_ids) > 10
        fields = client.hgetall(f"{prefix}:game:{int(game_ids[-1])}")
        assert {b"observations", b"actions", b"rewards", b"policies", b"root_values"} <= set(fields)

        # the evaluator writes the paper's layout, with growing training steps
        evaluations = rows(tmp_path / "eval.csv")
        steps = [int(r["training_step"]) for r in evaluations]
        assert steps == sorted(steps) and len(set(steps)) == len(steps)
        # at most one per window of eval_interval (muzero_core/schedule.py), the final one apart
        assert len({s // 40 for s in steps[:-1]}) == len(steps[:-1])
        # and the reference protocol's single test episodes beside them, more often
        reference = [int(r["training_step"]) for r in rows(tmp_path / "eval_reference.csv")]
        assert len(reference) >= len(steps) and reference == sorted(set(reference))
        assert len({s // 20 for s in reference[:-1]}) == len(reference[:-1])

        # the loss falls: the self-supervised terms fast; reward, value and policy start near
        # the entropy of their two-hot and visit-count targets and move little in a short run
        # (a row every 10 steps, one batch's loss each: single rows jump, so medians of 3 and
        # 10 rows are compared; l^c starts falling only after ~200 steps)
        wait_for(lambda: len(rows(tmp_path / "learner_metrics.csv")) >= 40, 240, "400 learner steps")
        metrics = rows(tmp_path / "learner_metrics.csv")
        for term in ("reconstruction", "consistency"):
            values = [float(r[term]) for r in metrics]
            assert statistics.median(values[-10:]) < 0.7 * statistics.median(values[:3]), (term, values)

        # actors may join and leave while the run goes on
        stack.find("actor-1").process.terminate()
        links = ["--replay-address", f"127.0.0.1:{stack.ports['replay']}",
                 "--learner-address", f"127.0.0.1:{stack.ports['learner']}", "--actor-id", "late"]
        late = stack._launch("actor-late", "actor", free_port(), links)

        def late_games() -> bool:
            ids = client.lrange(f"{prefix}:order", -20, -1)
            return any(client.hget(f"{prefix}:game:{int(i)}", "actor_id") == b"late" for i in ids)
        wait_for(late_games, 90, "games from an actor that joined late")
        assert stack.find("actor-1").process.wait(30) == 0 and late.process.poll() is None

        # every service's /metrics has its metrics
        for launched in stack.launched:
            if launched.process.poll() is not None:
                continue
            samples = scrape(launched.metrics_port)
            for name in EXPECTED_METRICS[launched.kind]:
                assert name in samples, f"{launched.name} lacks {name}"
        samples = scrape(learner.metrics_port)
        for term in ("total", "reward", "value", "policy", "reconstruction", "consistency"):
            metric(samples, "muzero_learner_loss", term=term)
        actor = scrape(stack.find("actor-0").metrics_port)
        assert metric(actor, "muzero_actor_env_steps_total") > 0
        assert metric(actor, "muzero_actor_weights_version") >= 1
        reanalyze = scrape(stack.find("reanalyze").metrics_port)
        replay = scrape(stack.find("replay").metrics_port)
        # reanalysis takes the config's share of the search, as in `muzero train`, not whatever
        # its process's core allows (one game of at most 100 steps of slack)
        reanalysed = metric(reanalyze, "muzero_reanalyze_positions_total")
        played = metric(replay, "muzero_replay_positions_added_total")
        assert metric(reanalyze, "muzero_reanalyze_games_total") > 0
        allowed = REANALYZE_FRACTION / (1 - REANALYZE_FRACTION) * played
        assert reanalysed <= allowed + 100, (reanalysed, played)
        assert metric(replay, "muzero_replay_games") > 0 and metric(replay, "muzero_replay_positions") > 0
    finally:
        started = time.monotonic()
        stack.stop()
        stopped_in = time.monotonic() - started
        logs = {x.name: x.log_path.read_text() for x in stack.launched}
        redis_server.client().delete(*redis_server.client().keys(f"{prefix}:*") or [b"none"])
    codes = {x.name: x.process.returncode for x in stack.launched}
    assert all(code == 0 for code in codes.values()), (codes, {k: v[-2000:] for k, v in logs.items()})
    assert stopped_in < 60
    assert "checkpoint" in logs["learner"]  # SIGTERM: the learner wrote one on its way out
