"""When a run evaluates and checkpoints: one set of rules for `muzero train` and the services.

The embedded trainer sees every training step; the evaluator service sees only the weights
snapshots the learner publishes (every `publish_interval` steps, or whichever it catches). Both
ask the same question of the same function: is protocol P due at training step s, given the
step it last evaluated at? The answer is "the first step seen in each new window of the
protocol's interval", so a trainer that sees every step evaluates exactly at the multiples of
the interval, and a service that sees some steps evaluates at the first one past each multiple,
never drifting from the grid (0, 1000, 2000, ... not 0, 1007, 2014, ...). Both also evaluate the
final step. The other two decisions of a run's schedule are shared the same way: the sampling
and insert window (`rate_limiter.RateLimiter`) and the reanalysis share
(`reanalysis_budget.ReanalysisBudget`), held by the trainer in process and by the replay
service across gRPC."""

from __future__ import annotations

from muzero_core.config import MuZeroConfig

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
