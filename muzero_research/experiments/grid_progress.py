"""What a grid says as it goes, the same locally and on a Swarm: one line per change of a run's
state, each ending with the grid's summary, under one progress bar of training steps.

    running hybrid/CartPole-v1/lr1.0 seed 0 on node-2 (attempt 1)  [1 done, 2 running, 1 queued, 0 failed]
"""

from __future__ import annotations

import sys
from collections import Counter

from tqdm import tqdm

QUEUED, RUNNING, DONE, FAILED = "queued", "running", "done", "failed"


class GridProgress:
    def __init__(self, keys: list[str], total_steps: int, quiet: bool = False) -> None:
        self.states = dict.fromkeys(keys, QUEUED)
        self.steps: dict[str, int] = dict.fromkeys(keys, 0)
        self.bar = tqdm(total=total_steps, unit="step", dynamic_ncols=True, disable=quiet,
                        desc=f"{len(keys)} runs")

    def summary(self) -> str:
        counts = Counter(self.states.values())
        return ", ".join(f"{counts[s]} {s}" for s in (DONE, RUNNING, QUEUED, FAILED))

    def change(self, key: str, state: str, line: str) -> None:
        """The run's new state, and a line saying it (with the summary after the change)."""
        self.states[key] = state
        self.say(f"{line}  [{self.summary()}]")

    def say(self, message: str) -> None:
        """A line to stderr that does not break the progress bar."""
        tqdm.write(message, file=sys.stderr)

    def advance(self, key: str, steps: int) -> None:
        self.steps[key] = steps
        self.bar.set_postfix_str(self.summary(), refresh=False)
        self.bar.update(sum(self.steps.values()) - self.bar.n)

    def close(self) -> None:
        self.bar.close()
