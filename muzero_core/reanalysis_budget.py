"""How much search goes to reanalysis: the same share in `muzero train` and in the services.

With `reanalyze_fraction` f, reanalysed positions may reach f / (1 - f) of the positions played
(inserted into replay), so that f of all positions searched are reanalysis. Counted in positions,
not games or wall time, so the share does not depend on how fast a machine is or on how many
reanalysers run: whoever hands out games to reanalyse (the trainer's actor thread, the replay
service) asks `allows()` first."""

from __future__ import annotations

from dataclasses import dataclass

from muzero_core.config import MuZeroConfig


@dataclass
class ReanalysisBudget:
    enabled: bool
    fraction: float  # share of searched positions that are reanalysis
    played: int = 0  # positions inserted by self-play
    reanalysed: int = 0  # positions reanalysed

    @classmethod
    def from_config(cls, config: MuZeroConfig) -> ReanalysisBudget:
        return cls(config.reanalyze and config.reanalyze_fraction > 0, config.reanalyze_fraction)

    @property
    def ratio(self) -> float:
        """Reanalysed positions allowed per played position."""
        return self.fraction / max(1.0 - self.fraction, 1e-9)

    def allows(self) -> bool:
        return self.enabled and self.reanalysed < self.ratio * self.played

    def block_reason(self) -> str | None:
        if not self.enabled:
            return "reanalysis is off in the config (reanalyze=false or reanalyze_fraction=0)"
        if not self.allows():
            return (f"reanalysis budget spent: {self.reanalysed} positions reanalysed for "
                    f"{self.played} played (reanalyze_fraction {self.fraction})")
        return None

    def share(self) -> float:
        """The share of searched positions that were reanalysis so far."""
        total = self.played + self.reanalysed
        return self.reanalysed / total if total else 0.0
