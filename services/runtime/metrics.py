"""Prometheus metrics of each service, named muzero_<what>_<unit>; counters end in _total.
Each process serves one label set (its own /metrics); Prometheus adds the instance."""

from __future__ import annotations

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram

LOSS_TERMS = ("total", "reward", "value", "policy", "reconstruction", "consistency")


class ReplayMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.games = Gauge("muzero_replay_games", "Games stored in replay", registry=registry)
        self.positions = Gauge("muzero_replay_positions", "Positions stored in replay",
                               registry=registry)
        self.games_added = Counter("muzero_replay_games_added_total", "Games written to Redis",
                                   registry=registry)
        self.positions_added = Counter("muzero_replay_positions_added_total",
                                       "Positions written to Redis", registry=registry)
        self.duplicates = Counter("muzero_replay_duplicate_games_total",
                                  "Games pushed again under a key already stored", registry=registry)
        self.evicted = Counter("muzero_replay_games_evicted_total", "Games evicted from the window",
                               registry=registry)
        self.batches = Counter("muzero_replay_batches_sampled_total", "Batches served",
                               registry=registry)
        self.samples_per_insert = Gauge("muzero_replay_samples_per_insert_ratio",
                                        "Batches sampled per position inserted", registry=registry)
        self.rate_limited = Counter("muzero_replay_rate_limited_total",
                                    "Calls held back by the rate limiter", ["side"], registry=registry)
        self.rejected = Counter("muzero_replay_rejected_games_total",
                                "Games refused as malformed", registry=registry)
        self.batch_build = Histogram("muzero_replay_batch_build_seconds", "Time to build a batch",
                                     buckets=(0.0005, 0.001, 0.002, 0.005, 0.01, 0.05, 0.2),
                                     registry=registry)
        self.reanalysed = Counter("muzero_replay_targets_updated_total",
                                  "Games whose targets reanalysis refreshed", registry=registry)
        self.stale_targets = Counter("muzero_replay_stale_targets_total",
                                     "Reanalysis results refused: the stored targets were newer",
                                     registry=registry)
        self.positions_reanalysed = Counter("muzero_replay_positions_reanalysed_total",
                                            "Positions handed out for reanalysis", registry=registry)
        self.reanalysis_share = Gauge("muzero_replay_reanalysis_share_ratio",
                                      "Share of searched positions that were reanalysis, since start",
                                      registry=registry)
        self.redis_up = Gauge("muzero_replay_redis_up", "1 when the last Redis call succeeded",
                              registry=registry)
        self.redis_full = Gauge("muzero_replay_redis_full",
                                "1 while Redis refuses writes for lack of memory (maxmemory)",
                                registry=registry)
        self.skipped_stored = Counter("muzero_replay_skipped_stored_games_total",
                                      "Games in Redis left out of the index: values the learner "
                                      "cannot train on", registry=registry)
        self.bad_order_entries = Counter("muzero_replay_bad_order_entries_total",
                                         "Entries of the Redis order list that are no game id, left out",
                                         registry=registry)
        self.index_drift = Counter("muzero_replay_index_reloads_total",
                                   "Index reloads because it disagreed with Redis", registry=registry)
        self.redis_wiped = Counter("muzero_replay_redis_wiped_total",
                                   "Times Redis was found without this run's fingerprint (wiped)",
                                   registry=registry)
        self.stale_priorities = Counter("muzero_replay_stale_priorities_total",
                                        "Priorities dropped: for positions of an index since reloaded",
                                        registry=registry)
        self.unclaimed_targets = Counter("muzero_replay_unclaimed_targets_total",
                                         "Reanalysis results refused: the game was not the caller's claim",
                                         registry=registry)
        self.refused_targets = Counter("muzero_replay_refused_reanalysis_total",
                                       "Games no longer handed to reanalysis: their results were unusable",
                                       registry=registry)


class LearnerMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.loss = Gauge("muzero_learner_loss", "Loss terms of the newest step", ["term"],
                          registry=registry)
        self.steps = Counter("muzero_learner_steps_total", "Optimiser steps", registry=registry)
        self.training_step = Gauge("muzero_learner_training_step", "Steps of the full loss",
                                   registry=registry)
        self.steps_per_s = Gauge("muzero_learner_steps_per_second", "Optimiser steps per second",
                                 registry=registry)
        self.version = Gauge("muzero_learner_weights_version", "Newest published weights version",
                             registry=registry)
        self.learning_rate = Gauge("muzero_learner_learning_rate", "Current learning rate",
                                   registry=registry)
        self.checkpoints = Counter("muzero_learner_checkpoints_total", "Checkpoints written",
                                   registry=registry)
        self.checkpoint_failures = Counter("muzero_learner_checkpoint_failures_total",
                                           "Checkpoints or version reservations that could not be "
                                           "written (a full disk...)", registry=registry)
        self.target_age = Gauge("muzero_learner_target_age_steps",
                                "Mean age of the newest batch's targets, in training steps",
                                registry=registry)
        self.waiting = Counter("muzero_learner_batch_waits_total",
                               "Times no batch was ready (rate limiter or replay away)", registry=registry)
        self.priorities_dropped = Counter("muzero_learner_priority_updates_dropped_total",
                                          "Priority updates dropped: replay did not take them",
                                          registry=registry)
        self.skipped_batches = Counter("muzero_learner_skipped_batches_total",
                                       "Batches not trained on: malformed, or a non-finite loss",
                                       ["reason"], registry=registry)


class ActorMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.env_steps = Counter("muzero_actor_env_steps_total", "Environment steps played",
                                 registry=registry)
        self.env_steps_per_s = Gauge("muzero_actor_env_steps_per_second", "Environment steps per second",
                                     registry=registry)
        self.simulations_per_s = Gauge("muzero_actor_mcts_simulations_per_second",
                                       "Search simulations per second", registry=registry)
        self.episodes = Counter("muzero_actor_episodes_total", "Games finished", registry=registry)
        self.episode_reward = Gauge("muzero_actor_episode_reward", "Total reward of the newest game",
                                    registry=registry)
        self.version = Gauge("muzero_actor_weights_version", "Weights version the actor plays with",
                             registry=registry)
        self.version_lag = Gauge("muzero_actor_weights_version_lag",
                                 "Versions between the learner's newest and the one in use",
                                 registry=registry)
        self.pending_games = Gauge("muzero_actor_pending_games", "Finished games not yet acknowledged",
                                   registry=registry)
        self.pushed = Counter("muzero_actor_games_pushed_total", "Games acknowledged by replay",
                              registry=registry)
        self.dropped = Counter("muzero_actor_games_dropped_total",
                               "Games in progress dropped at shutdown", registry=registry)


class ReanalyzeMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.games = Counter("muzero_reanalyze_games_total", "Games reanalysed", registry=registry)
        self.positions = Counter("muzero_reanalyze_positions_total", "Positions reanalysed",
                                 registry=registry)
        self.simulations_per_s = Gauge("muzero_reanalyze_mcts_simulations_per_second",
                                       "Search simulations per second", registry=registry)
        self.idle = Counter("muzero_reanalyze_idle_total",
                            "Times replay had no game to hand out (budget spent, or reanalysis off)",
                            registry=registry)
        self.stale = Counter("muzero_reanalyze_stale_results_total",
                             "Results replay refused: newer targets were stored meanwhile", registry=registry)
        self.version = Gauge("muzero_reanalyze_weights_version", "Weights version in use",
                             registry=registry)


class EvaluatorMetrics:
    def __init__(self, registry: CollectorRegistry) -> None:
        self.reward = Gauge("muzero_evaluator_episode_reward",
                            "Mean total reward of the newest greedy evaluation", registry=registry)
        self.training_step = Gauge("muzero_evaluator_training_step",
                                   "Training step of the newest evaluation", registry=registry)
        self.version = Gauge("muzero_evaluator_weights_version",
                             "Weights version of the newest evaluation", registry=registry)
        self.evaluations = Counter("muzero_evaluator_evaluations_total", "Evaluations run",
                                   registry=registry)
