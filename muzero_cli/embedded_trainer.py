"""`muzero train`: the whole loop in one process with an in-memory replay.

Three threads share the two things that move: the replay buffer (under a lock) and the newest
weights (swapped as one reference). The learner runs in the calling thread (torch, one
intra-op thread); the actor thread plays and reanalyses (compiled search, GIL released); the
evaluator thread plays greedy episodes with each weights snapshot it is handed.

With `deterministic` the actor has no thread of its own: acting and learning take turns in the
calling thread in an order fixed by the rate limiter's counts alone, and checkpoints carry the
games in progress and every generator, so that a run repeats exactly, resumed or not."""

from __future__ import annotations

import logging
import queue
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from muzero_cli.interrupts import STOP_SIGNALS
from muzero_cli.reward_plot import plot_rewards
from muzero_cli.run_info import RUN_INFO_KEY, write_run_config
from muzero_core import csv_rows
from muzero_core.checkpoint import load_latest, remove_temporaries, save_checkpoint
from muzero_core.config import REFERENCE_EVAL_CSV, MuZeroConfig, from_dict, read_yaml
from muzero_core.inference import InferenceWeights
from muzero_core.learner import Learner
from muzero_core.loss import TERMS
from muzero_core.network_shape import NetworkShape
from muzero_core.replay_buffer import ReplayBuffer
from muzero_core.schedule import RunSchedule
from muzero_core.search import params_from_config
from muzero_core.self_play import (
    SelfPlay,
    env_spaces,
    evaluate_protocol,
    reanalyse,
)

log = logging.getLogger("muzero.train")

METRICS_HEADER = ["step", "training_step", "wall_s", "lr", "total", *TERMS, "env_steps", "games",
                  "replay_positions", "reanalysed_games", "reanalysis_share", "target_age",
                  "steps_per_s"]
LOG_INTERVAL = 10


@dataclass
class _Shared:
    weights: InferenceWeights
    training_step: int
    stop: bool = False
    env_steps: int = 0
    reanalysed_games: int = 0
    reanalysis_share: float = 0.0
    error: BaseException | None = None


def load_run_config(run_dir: Path) -> MuZeroConfig:
    values = read_yaml(run_dir / "config.yaml")
    values.pop(RUN_INFO_KEY, None)
    return from_dict(values)


class EmbeddedTrainer:
    def __init__(self, config: MuZeroConfig, out_dir: Path, resume: bool = False,
                 show_progress: bool = True) -> None:
        self.config = config
        self.out = out_dir
        self.show_progress = show_progress
        # the environment and the device first: a mistake in either names its key (ConfigError)
        # before anything is written
        obs_dim, actions = env_spaces(config)
        self.shape = NetworkShape.from_config(config, obs_dim, actions)
        torch.set_num_threads(1)  # the other core runs the actor
        self.learner = Learner(config, self.shape, config.seed)
        self.out.mkdir(parents=True, exist_ok=True)
        self.checkpoints = self.out / "checkpoints"
        for leftover in remove_temporaries(self.checkpoints):  # of a run killed mid-checkpoint
            log.info("removed %s, left by an interrupted checkpoint", leftover.name)
        self.replay = ReplayBuffer.from_config(config, obs_dim, actions)
        self.lock = threading.Lock()
        self.start_env_steps = 0
        self.wall_offset = 0.0
        # every decision of when to act, train, reanalyse, evaluate and checkpoint (the replay,
        # learner and evaluator services hold the same rules)
        self.schedule = RunSchedule(config)
        self.start_reanalysed_games = 0
        self.saved_sample_rng: dict | None = None
        self.saved_actor: dict | None = None  # a deterministic run's games in progress
        write_run_config(config, self.out, resumed=resume)
        if resume:
            self._resume()
        else:
            csv_rows.write_rows(self.out / "eval.csv", ["training_step", "reward"])
            csv_rows.write_rows(self.out / "eval_details.csv",
                          ["training_step", "wall_s", "mean", "min", "max", "episodes"])
            csv_rows.write_rows(self.out / "metrics.csv", METRICS_HEADER)
        if config.reference_eval_interval and not (self.out / REFERENCE_EVAL_CSV).is_file():
            csv_rows.write_rows(self.out / REFERENCE_EVAL_CSV, ["training_step", "reward"])
        self.shared = _Shared(self.learner.export(), self.learner.training_step,
                              env_steps=self.start_env_steps)
        self.shared.reanalysed_games = self.start_reanalysed_games
        self.shared.reanalysis_share = self.schedule.reanalysis.share()
        self.sample_rng = np.random.default_rng(config.seed * 7919 + self.learner.step)
        if self.saved_sample_rng is not None:
            self.sample_rng.bit_generator.state = self.saved_sample_rng
        self.search_params = params_from_config(config)
        # the deterministic schedule's self-play and reanalysis generator (checkpointed with it)
        self.actor_in_order: tuple[SelfPlay, np.random.Generator] | None = None
        # (protocol, training step, weights): "greedy" or "reference" (see reference_eval_interval)
        self.eval_requests: queue.Queue[tuple[str, int, InferenceWeights] | None] = queue.Queue()
        # the evaluator service's rule: a resumed run evaluated (or queued) its step already
        if resume and self.learner.step >= config.pretrain_steps and self.learner.step > 0:
            for protocol in self.schedule.evaluations.intervals:
                self.schedule.evaluations.done(protocol, self.learner.step - config.pretrain_steps)
        self.last_eval: float | None = None
        self.best_eval: float | None = None

    def _resume(self) -> None:
        found = load_latest(self.checkpoints)
        if found is None:
            log.warning("no checkpoint in %s: starting from step 0", self.checkpoints)
            return
        state, arrays = found
        self.learner.load_state_dict(state["learner"])
        self.start_env_steps = int(state["env_steps"])
        self.wall_offset = float(state["wall_s"])
        if arrays is not None:
            self.replay.load_state_arrays(arrays)
        if "rate_limiter" in state:
            self.schedule.load_counts(state)
        else:  # a checkpoint written before the counts were saved: count from what it has
            self.schedule.load_counts({
                "rate_limiter": {"inserted": self.start_env_steps, "sampled": self.learner.step},
                "reanalysis_budget": {"played": self.start_env_steps, "reanalysed": 0}})
            log.warning("checkpoint without rate-limiter counts (written by an older version): "
                        "counting %d positions inserted (env steps) and %d batches sampled "
                        "(training steps)", self.start_env_steps, self.learner.step)
        self.start_reanalysed_games = int(state.get("reanalysed_games", 0))
        self.saved_sample_rng = state.get("sample_rng")
        if self.config.deterministic:
            self.saved_actor = state.get("actor")
            if self.saved_actor is None:
                log.warning("the checkpoint holds no games in progress (written without "
                            "deterministic): self-play starts new games from here")
        log.info("resumed at step %d (%d games in replay; rate limiter: %g positions inserted, "
                 "%g batches sampled)", self.learner.step, self.replay.num_games,
                 self.schedule.limiter.inserted, self.schedule.limiter.sampled)

    # acting: one move in every environment, then reanalysis within its budget ---------------
    def _make_actor(self) -> tuple[SelfPlay, np.random.Generator]:
        """Self-play and the reanalysis generator; a deterministic run resumes them as saved."""
        c = self.config
        seed = c.seed * 1000 + self.learner.step + 1
        play = SelfPlay(c, c.num_envs, seed)
        rng = np.random.default_rng(seed + 7)
        if self.saved_actor is not None:
            play.load_state_dict(self.saved_actor["self_play"])
            rng.bit_generator.state = self.saved_actor["reanalyse_rng"]
        return play, rng

    def _act(self, play: SelfPlay, rng: np.random.Generator) -> None:
        c = self.config
        weights, step = self.shared.weights, self.shared.training_step
        games = play.step(weights, step)
        self.shared.env_steps += c.num_envs
        if games:
            with self.lock:
                for game in games:
                    self.replay.add_game(game)
                    self.schedule.stored(game.length)
            # the share moves with every stored game too: the column says the counts' share at
            # its row (a resumed run, which starts from the counts, writes the same rows)
            self.shared.reanalysis_share = self.schedule.reanalysis.share()
        if self.schedule.reanalysis_block_reason() is not None:
            return
        with self.lock:
            picked = self.replay.pick_for_reanalysis(step)
            kept = (self.replay.stored_policies(picked[0]) if picked is not None
                    and c.reanalyze_targets == "network-value" else None)
        if picked is None:
            return
        game_id, observations = picked
        policies, values, boot = reanalyse(weights, observations, self.search_params, rng, kept)
        with self.lock:
            self.replay.update_targets(game_id, policies, values, boot, step)
            self.schedule.reanalysed(len(observations) - 1)
        self.shared.reanalysed_games += 1
        self.shared.reanalysis_share = self.schedule.reanalysis.share()

    def _may_act(self) -> bool:
        with self.lock:
            return self.schedule.insert_block_reason(self.replay.num_positions) is None

    def _actor(self) -> None:
        try:
            play, rng = self._make_actor()
            while not self.shared.stop:
                if self._may_act():
                    self._act(play, rng)
                else:
                    time.sleep(0.001)  # the actor is ahead of the learner: wait for it
            play.close()
        except BaseException as exc:  # surfaced by the learner loop
            self.shared.error = exc

    def _evaluator(self) -> None:
        """Evaluations never feed back into training: each is a function of its weights and
        seed alone, so this thread keeps a deterministic run deterministic."""
        try:
            while (request := self.eval_requests.get()) is not None:
                protocol, training_step, weights = request
                rewards = evaluate_protocol(self.config, weights, training_step, protocol)
                assert rewards is not None  # no stop event given: every episode ends
                if protocol == "reference":
                    csv_rows.append_row(self.out / REFERENCE_EVAL_CSV, [training_step, rewards[0]])
                    continue
                mean = float(np.mean(rewards))
                wall = self._wall()
                csv_rows.append_row(self.out / "eval.csv", [training_step, mean])
                csv_rows.append_row(self.out / "eval_details.csv", [training_step, round(wall, 2), mean,
                                                         min(rewards), max(rewards), len(rewards)])
                self.last_eval = mean
                self.best_eval = mean if self.best_eval is None else max(self.best_eval, mean)
                log.info("evaluation at training step %d: reward %.1f (wall %.1f s)",
                         training_step, mean, wall)
        except BaseException as exc:
            self.shared.error = exc

    # learning: one training step when the rate limiter allows it ------------------------------
    def _wall(self) -> float:
        return self.wall_offset + time.perf_counter() - self._t0

    def _checkpoint(self) -> None:
        with self.lock:
            arrays = self.replay.state_arrays()
            # what a resumed run needs to keep the actor and the learner in step as before
            counts = {**self.schedule.counts(),
                      "reanalysed_games": self.shared.reanalysed_games,
                      "sample_rng": self.sample_rng.bit_generator.state}
        if self.actor_in_order is not None:  # between two moves: the games in progress go too
            play, rng = self.actor_in_order
            counts["actor"] = {"self_play": play.state_dict(),
                               "reanalyse_rng": rng.bit_generator.state}
        state = {"learner": self.learner.state_dict(), "env_steps": self.shared.env_steps,
                 "wall_s": self._wall(), **counts}
        try:
            save_checkpoint(self.checkpoints, self.learner.step, state, arrays)
        except OSError as exc:  # a full disk: training goes on, the previous checkpoint stays
            log.error("could not write the checkpoint of step %d (%s): training goes on, --resume "
                      "would start from the previous one", self.learner.step, exc)

    def _train(self, bar: tqdm) -> bool:
        """One training step, with its metrics, evaluations and checkpoint when due; False when
        the rate limiter (or the minimum size) holds the learner back."""
        c = self.config
        with self.lock:
            held = self.schedule.sample_block_reason(self.replay.num_positions)
            batch = self.replay.sample_batch(c.batch_size, self.sample_rng) if held is None else None
            if batch is not None:
                self.schedule.sampled()
        if batch is None:
            return False
        target_age = self.learner.target_age(batch)
        terms, priorities = self.learner.train_step(batch)
        if priorities is not None:
            with self.lock:
                self.replay.update_priorities(batch.position_ids, priorities)
        self.shared.weights = self.learner.export()
        self.shared.training_step = self.learner.training_step
        step, total = self.learner.step, c.pretrain_steps + c.training_steps
        self._window_steps += 1
        if step % LOG_INTERVAL == 0 or step == total:
            now = time.perf_counter()
            rate = self._window_steps / max(now - self._window_start, 1e-9)
            self._window_start, self._window_steps = now, 0
            self._log_metrics(terms, rate, target_age)
            bar.update(step - bar.n)
            bar.set_postfix(reward=self.last_eval, loss=round(terms["total"], 3),
                            steps_s=round(rate, 1), refresh=False)
        if step >= c.pretrain_steps:
            for protocol in self.schedule.evaluations_due(step - c.pretrain_steps):
                self.eval_requests.put((protocol, step - c.pretrain_steps, self.shared.weights))
        if self.schedule.checkpoint_due(step):
            self._checkpoint()
        return True

    # the two schedules ------------------------------------------------------------------------
    def _train_beside_actor(self, total: int, bar: tqdm) -> None:
        """The default: the actor thread plays while this one trains; the rate limiter alone
        decides who waits, so the interleaving depends on the machine's timing."""
        actor = threading.Thread(target=self._actor, name="actor", daemon=True)
        actor.start()
        try:
            while self.learner.step < total:
                self._raise_thread_error()
                if not self._train(bar):
                    time.sleep(0.005)
        finally:
            self.shared.stop = True
            actor.join(timeout=60)

    def _train_in_order(self, total: int, bar: tqdm) -> None:
        """deterministic: one thread, each turn one move (if the rate limiter lets the actor
        play) then one training step (if it lets the learner train). Without a rate limit that
        is one move of the num_envs environments per training step. A stop signal takes effect
        between two turns, so the checkpoint it writes is one the run passes through."""
        torch.use_deterministic_algorithms(True)
        self.actor_in_order = play, rng = self._make_actor()
        stop_requested: list[int] = []
        previous = {sig: signal.signal(sig, lambda signum, _: stop_requested.append(signum))
                    for sig in STOP_SIGNALS}
        try:
            while self.learner.step < total:
                if stop_requested:
                    raise KeyboardInterrupt
                self._raise_thread_error()
                acted = self._may_act()
                if acted:
                    self._act(play, rng)
                if not self._train(bar) and not acted:
                    raise RuntimeError("the rate limiter holds back both the actor and the "
                                       "learner (it cannot, unless its counts are corrupt)")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            play.close()

    def run(self) -> dict[str, float | None]:
        c = self.config
        total = c.pretrain_steps + c.training_steps
        self._t0 = time.perf_counter()
        evaluator = threading.Thread(target=self._evaluator, name="evaluator", daemon=True)
        evaluator.start()
        log.info("training %s for %d steps (%d pretraining) into %s%s", c.env_id, total,
                 c.pretrain_steps, self.out, " (deterministic)" if c.deterministic else "")
        bar = tqdm(total=total, initial=self.learner.step, disable=not self.show_progress,
                   unit="step", dynamic_ncols=True)
        if not self.learner.pretraining and self.learner.step == c.pretrain_steps:
            for protocol in self.schedule.evaluations_due(0):
                self.eval_requests.put((protocol, 0, self.shared.weights))
        self._window_start, self._window_steps = time.perf_counter(), 0
        try:
            if c.deterministic:
                self._train_in_order(total, bar)
            else:
                self._train_beside_actor(total, bar)
        except KeyboardInterrupt:
            log.warning("interrupted at step %d: writing a checkpoint; --resume %s continues",
                        self.learner.step, self.out)
            self._checkpoint()
            raise
        finally:
            self.shared.stop = True
            self.eval_requests.put(None)
            bar.close()
            evaluator.join()
        self._raise_thread_error()
        plot_rewards(self.out / "eval.csv", self.out / "reward.png", title=f"{c.env_id}")
        return {"steps": self.learner.step, "last_reward": self.last_eval,
                "best_reward": self.best_eval, "wall_s": self._wall()}

    def _raise_thread_error(self) -> None:
        if self.shared.error is not None:
            raise RuntimeError(f"a worker thread failed: {self.shared.error!r}") from self.shared.error

    def _log_metrics(self, terms: dict[str, float], rate: float, target_age: float) -> None:
        with self.lock:
            games, positions = self.replay.num_games, self.replay.num_positions
        row = [self.learner.step, self.learner.training_step, round(self._wall(), 3),
               self.config.learning_rate(self.learner.step - 1), terms["total"],
               *[terms.get(t, "") for t in TERMS], self.shared.env_steps, games, positions,
               self.shared.reanalysed_games, round(self.shared.reanalysis_share, 4),
               round(target_age, 1), round(rate, 2)]
        csv_rows.append_row(self.out / "metrics.csv", row)


