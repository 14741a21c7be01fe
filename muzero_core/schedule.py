"""The schedule of a run: when to act, train, reanalyse, evaluate and checkpoint. One set of
rules, `RunSchedule`, for `muzero train` and the services.

The two modes hold the same object in different places. The embedded trainer holds one
`RunSchedule` and asks it before each move, batch, reanalysis, evaluation and checkpoint (the
in-process side); in the services, the replay holds its acting, sampling and reanalysis part and
answers the actors, the learner and the reanalysers with its decisions over gRPC, the learner
holds the checkpoint rule and the evaluator the evaluations (the gRPC side). Each decision is the
same method in both modes, and its counts travel the same way: in the trainer's checkpoints, and
in the replay's Redis (`counts` / `load_counts`). tests/test_schedule.py plays one script
against both.

Evaluations: the embedded trainer sees every training step; the evaluator service sees only the
weights snapshots the learner publishes (every `publish_interval` steps, or whichever it
catches). Both ask the same question of the same function: is protocol P due at training step
s, given the step it last evaluated at? The answer is "the first step seen in each new window of
the protocol's interval", so a trainer that sees every step evaluates exactly at the multiples of
the interval, and a service that sees some steps evaluates at the first one past each multiple,
never drifting from the grid (0, 1000, 2000, ... not 0, 1007, 2014, ...). Both also evaluate the
final step."""

from __future__ import annotations

from typing import Any

from muzero_core.config import MuZeroConfig
from muzero_core.rate_limiter import RateLimiter
from muzero_core.reanalysis_budget import ReanalysisBudget

GREEDY = "greedy"
REFERENCE = "reference"  # the reference code's one test episode (reference_eval_interval)


def due(last: int | None, step: int, interval: int, final: bool) -> bool:
    """Whether an evaluation every `interval` training steps is due at `step`, having last run at
    `last` (None: never): the first step seen in a window [k * interval, (k + 1) * interval) later
    than last's, or the final step if that was not evaluated yet."""
    if last is None:
        return True
    if step <= last:  # the same snapshot again (or an older one): nothing new to evaluate
        return False
    return step // interval > last // interval or final


class EvaluationSchedule:
    """The evaluation protocols of a config and the step each last ran at."""

    def __init__(self, config: MuZeroConfig, last: dict[str, int | None] | None = None) -> None:
        self.training_steps = config.training_steps
        self.intervals = {GREEDY: config.eval_interval}
        if config.reference_eval_interval:
            self.intervals[REFERENCE] = config.reference_eval_interval
        self.last: dict[str, int | None] = {p: None for p in self.intervals}
        for protocol, step in (last or {}).items():
            if protocol in self.last:
                self.last[protocol] = step

    def due(self, training_step: int) -> list[str]:
        """The protocols due at `training_step` (not yet marked as done)."""
        final = training_step >= self.training_steps
        return [p for p, interval in self.intervals.items()
                if due(self.last[p], training_step, interval, final)]

    def done(self, protocol: str, training_step: int) -> None:
        self.last[protocol] = training_step

    def take(self, training_step: int) -> list[str]:
        """The protocols due at `training_step`, marked as done (a caller that queues them)."""
        protocols = self.due(training_step)
        for protocol in protocols:
            self.done(protocol, training_step)
        return protocols


def checkpoint_due(config: MuZeroConfig, step: int) -> bool:
    """A checkpoint after optimiser step `step` (pretraining included): every
    checkpoint_interval steps and at the last step."""
    return step % config.checkpoint_interval == 0 or step == config.pretrain_steps + config.training_steps


class RunSchedule:
    """Every decision of a run's schedule, and the counts they are taken from.

    Acting and learning (`insert_block_reason` / `sample_block_reason`): the rate limiter's
    window and the minimum size; reanalysis (`reanalysis_block_reason`): its share of the
    searched positions; evaluations (`evaluations_due`) and checkpoints (`checkpoint_due`): their
    intervals. The caller does the waiting and reports what happened (`stored`, `sampled`,
    `reanalysed`)."""

    def __init__(self, config: MuZeroConfig, evaluated: dict[str, int | None] | None = None) -> None:
        """`evaluated`: the step each evaluation protocol last ran at (a restarted evaluator's)."""
        self.config = config
        self.limiter = RateLimiter.from_config(config)
        self.reanalysis = ReanalysisBudget.from_config(config)
        self.evaluations = EvaluationSchedule(config, evaluated)

    # acting: the actors' games, and reanalysis -----------------------------------------------
    def insert_block_reason(self, stored_positions: int) -> str | None:
        return self.limiter.insert_block_reason(stored_positions)

    def stored(self, positions: int) -> None:
        """A game of `positions` positions was stored."""
        self.limiter.count_insert(positions)
        self.reanalysis.played += positions

    def reanalysis_block_reason(self) -> str | None:
        return self.reanalysis.block_reason()

    def reanalysed(self, positions: int) -> None:
        """A game of `positions` searched positions was handed to (or done by) reanalysis."""
        self.reanalysis.reanalysed += positions

    # learning ----------------------------------------------------------------------------------
    def sample_block_reason(self, stored_positions: int) -> str | None:
        return self.limiter.sample_block_reason(stored_positions)

    def sampled(self, share: float = 1.0) -> None:
        """A batch was sampled (`share`: the part of a config-sized batch one shard served)."""
        self.limiter.count_sample(share)

    def evaluations_due(self, training_step: int) -> list[str]:
        """The protocols due at `training_step`, marked as taken."""
        return self.evaluations.take(training_step)

    def checkpoint_due(self, step: int) -> bool:
        return checkpoint_due(self.config, step)

    # the counts a restarted run goes on from -------------------------------------------------
    def counts(self) -> dict[str, dict[str, float]]:
        """What a checkpoint (or the replay's Redis) keeps: the limiter's and the budget's."""
        return {"rate_limiter": {"inserted": self.limiter.inserted, "sampled": self.limiter.sampled},
                "reanalysis_budget": {"played": self.reanalysis.played,
                                      "reanalysed": self.reanalysis.reanalysed}}

    def load_counts(self, counts: dict[str, Any]) -> None:
        limiter, budget = counts["rate_limiter"], counts["reanalysis_budget"]
        self.limiter.inserted, self.limiter.sampled = int(limiter["inserted"]), float(limiter["sampled"])
        self.reanalysis.played, self.reanalysis.reanalysed = int(budget["played"]), int(budget["reanalysed"])
