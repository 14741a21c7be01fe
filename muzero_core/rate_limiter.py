"""When sampling and inserting may go ahead: a minimum replay size, and an optional window on the
ratio of training steps (batches sampled) to environment steps (positions inserted).

Reverb's SampleToInsertRatio, in these units: with `ratio` r and `slack` s, a batch may be
sampled while samples + 1 <= r * inserts + s, and games may be inserted while
r * inserts <= samples + s. Whichever side runs ahead waits for the other. r = 0 turns the window
off (only the minimum size holds). Pure bookkeeping: callers do the waiting.

The positions stored during the warm-up count as inserts (Reverb's rule, and what every
committed run used): once the minimum size is reached the learner may take r * min_positions
+ s batches while the actors wait whenever r * inserts > samples + s, so the first
r * min_positions - s training steps see no new game (CartPole at r = 1.5 and 1,000 positions:
about 1,400 steps; the `lunarlander` preset at r = 0.1 and 2,000 positions: 100). The counts are
saved in checkpoints: a resumed run goes on from them."""

from __future__ import annotations

from dataclasses import dataclass

from muzero_core.config import MuZeroConfig


@dataclass
class RateLimiter:
    min_positions: int
    ratio: float = 0.0  # training steps per environment step; 0: no window
    slack: float = 100.0  # how many training steps either side may run ahead
    inserted: int = 0  # positions inserted
    sampled: float = 0  # batches sampled (a shard counts its share of a batch)

    @classmethod
    def from_config(cls, config: MuZeroConfig, inserted: int = 0, sampled: float = 0.0) -> RateLimiter:
        """The limiter of a run: the embedded trainer's and the replay service's are this one."""
        return cls(config.min_replay_positions, config.train_steps_per_env_step,
                   config.rate_limit_slack, inserted=inserted, sampled=sampled)

    def count_insert(self, positions: int) -> None:
        """A game of `positions` positions was stored."""
        self.inserted += positions

    def count_sample(self, share: float = 1.0) -> None:
        """A batch was sampled (`share`: the part of a config-sized batch that one shard served)."""
        self.sampled += share

    def sample_block_reason(self, stored_positions: int) -> str | None:
        """Why a batch may not be sampled now, or None."""
        if stored_positions < max(self.min_positions, 1):
            return f"replay holds {stored_positions} positions, below the minimum {self.min_positions}"
        if self.ratio > 0 and self.sampled + 1 > self.ratio * self.inserted + self.slack:
            return (f"learner ahead: {self.sampled:g} batches for {self.inserted} positions "
                    f"(ratio {self.ratio})")
        return None

    def insert_block_reason(self, stored_positions: int) -> str | None:
        """Why games may not be inserted now, or None. Never below the minimum size, where
        sampling cannot start (Reverb's rule, which keeps the two from waiting on each other)."""
        if stored_positions < self.min_positions:
            return None
        if self.ratio > 0 and self.ratio * self.inserted > self.sampled + self.slack:
            return (f"actors ahead: {self.inserted} positions for {self.sampled:g} batches "
                    f"(ratio {self.ratio})")
        return None

    def samples_per_insert(self) -> float:
        return self.sampled / self.inserted if self.inserted else 0.0
