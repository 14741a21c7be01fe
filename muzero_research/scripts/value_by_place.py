"""Does a LunarLander run's value network see where and how its games will end? For the games
in the newest checkpoint's replay window that terminated (landed or crashed), each position's
predicted value v = f(h(o_t)) against the discounted return that followed it in the game
(G_t = sum_i discount^i r_{t+i}, exact for a terminated game), grouped by the lander's height
(observation 1; 0 is the pad's height) and by where and how the game ended: the first leg
contact over the pad (|x| < 0.2, observation 0) or off it, landed or crashed.

The greedy lander's score follows where it touches down (diagnosis.md: off the pad it crashes
~31 % of the time, over it ~5 %). Whether to fly back to the pad is decided well above the
ground; if, at those heights, the values of games that will touch down off the pad are not
below those of games that will touch down over it (as their returns are), the search has no
reason to steer to the pad, and the fault is the value, not the search.

    .venv/bin/python muzero_research/scripts/value_by_place.py RUN_DIR [--newest 0.25]

Prints one JSON object: a row per (height band, touchdown place, outcome) with positions, games,
mean return, mean value, mean |value - return| and mean value - return; and per height band the
gaps (over the pad minus off it, landed minus crashed) in return and in value.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import torch

from muzero_core.checkpoint import load_latest
from muzero_core.learner import load_acting_network
from muzero_core.networks import MuZeroNetwork, NetworkShape
from muzero_core.reference_lunarlander import reward_scale
from muzero_core.support import support_to_scalar
from muzero_research.scripts.lunarlander_outcomes import CRASHED, LANDED
from muzero_research.scripts.replay_outcomes import game_outcomes

PAD_HALF_WIDTH = 0.2  # the pad spans the middle fifth of observation 0's [-1, 1]
# height bands of observation 1 (the start is at ~1.4): the pad decision is made high up
BANDS = ((1.0, np.inf, "above 1.0"), (0.5, 1.0, "0.5-1.0"), (0.2, 0.5, "0.2-0.5"),
         (-np.inf, 0.2, "below 0.2"))
AFTER_CONTACT = "after contact"


def discounted_returns(rewards: np.ndarray, discount: float) -> np.ndarray:
    """G_t = r_t + discount G_{t+1}, G past the end 0 (a terminated game)."""
    out = np.zeros(len(rewards), np.float64)
    following = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        following = float(rewards[t]) + discount * following
        out[t] = following
    return out


def first_contact(observations: np.ndarray) -> int | None:
    """The first row with a leg on the ground (observation 6 or 7), None if none."""
    touching = np.nonzero((observations[:, 6] > 0.5) | (observations[:, 7] > 0.5))[0]
    return int(touching[0]) if len(touching) else None


def band_of(height: float) -> str:
    return next(name for low, high, name in BANDS if low <= height < high)


@torch.no_grad()
def predicted_values(network: MuZeroNetwork, observations: np.ndarray) -> np.ndarray:
    _, logits = network.predict(network.represent(torch.as_tensor(observations, dtype=torch.float32)))
    return support_to_scalar(logits, network.shape.value_support_size,
                             network.shape.support_space).numpy().astype(np.float64)


def position_rows(arrays: dict[str, np.ndarray], network: MuZeroNetwork, discount: float,
                  scale: float, newest: float) -> list[dict[str, Any]]:
    """One dict per position of the newest `newest` share of the window's terminated games that
    landed or crashed: game, band, place, outcome, value, return."""
    head = int(arrays["ids"][0])
    outcomes = game_outcomes(arrays, scale)
    meta = arrays["meta"]
    keep_from = len(meta) - max(1, round(newest * len(meta)))
    rows: list[dict[str, Any]] = []
    for index in range(keep_from, len(meta)):
        outcome = outcomes[index][0]
        if outcome not in (LANDED, CRASHED):
            continue  # a timed-out game's return is cut off: no exact G to compare with
        _, first, length, _, _ = (int(x) for x in meta[index])
        start = first - head
        game_rows = arrays["obs"][start:start + length + 1]  # o_0 .. o_T
        observations = game_rows[:length]  # the positions, o_T has no action
        returns = discounted_returns(arrays["reward"][start:start + length], discount)
        values = predicted_values(network, observations)
        contact = first_contact(game_rows)
        if contact is None:
            place = "no contact"
        else:
            on_pad = abs(float(game_rows[contact, 0])) < PAD_HALF_WIDTH
            place = "over the pad" if on_pad else "off the pad"
        for t in range(length):
            band = AFTER_CONTACT if contact is not None and t >= contact \
                else band_of(float(observations[t, 1]))
            rows.append({"game": index, "band": band, "place": place, "outcome": outcome,
                         "value": float(values[t]), "return": float(returns[t])})
    return rows


def _mean(rows: list[dict[str, Any]], key: str) -> float:
    return float(np.mean([r[key] for r in rows]))


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["band"], row["place"], row["outcome"]), []).append(row)
    table = []
    for (band, place, outcome), chosen in sorted(groups.items()):
        errors = [r["value"] - r["return"] for r in chosen]
        table.append({"band": band, "place": place, "outcome": outcome, "positions": len(chosen),
                      "games": len({r["game"] for r in chosen}),
                      "mean_return": round(_mean(chosen, "return"), 1),
                      "mean_value": round(_mean(chosen, "value"), 1),
                      "mean_abs_error": round(float(np.mean(np.abs(errors))), 1),
                      "mean_error": round(float(np.mean(errors)), 1)})
    gaps = []
    for band in [name for *_, name in BANDS] + [AFTER_CONTACT]:
        in_band = [r for r in rows if r["band"] == band]
        gap: dict[str, Any] = {"band": band}
        for label, key, first, second in (("pad", "place", "over the pad", "off the pad"),
                                          ("landed", "outcome", LANDED, CRASHED)):
            a = [r for r in in_band if r[key] == first]
            b = [r for r in in_band if r[key] == second]
            if a and b:
                gap[f"{label}_return_gap"] = round(_mean(a, "return") - _mean(b, "return"), 1)
                gap[f"{label}_value_gap"] = round(_mean(a, "value") - _mean(b, "value"), 1)
        gaps.append(gap)
    return {"positions": len(rows), "games": len({r["game"] for r in rows}), "rows": table,
            "gaps": gaps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path, help="a run directory of `muzero train`")
    parser.add_argument("--newest", type=float, default=0.25,
                        help="the share of the window's games, newest first, to read (default "
                             "0.25: the games of the policies nearest the checkpoint)")
    args = parser.parse_args()
    if not 0 < args.newest <= 1:
        parser.error(f"--newest must be in (0, 1], got {args.newest}")
    from muzero_cli.embedded_trainer import load_run_config

    config = load_run_config(args.run_dir)
    found = load_latest(args.run_dir / "checkpoints")
    if found is None or found[1] is None:
        raise SystemExit(f"{args.run_dir}: no checkpoint with a stored replay window in checkpoints/")
    state, arrays = found
    if arrays["obs"].shape[1] != 8:
        raise SystemExit(f"{args.run_dir}: observations of {arrays['obs'].shape[1]} numbers, not "
                         "LunarLander's 8 (observation_history > 1 is not read here)")
    shape = NetworkShape.from_config(config, arrays["obs"].shape[1], arrays["policy"].shape[1])
    network = load_acting_network(state["learner"], shape)
    rows = position_rows(arrays, network, config.discount, reward_scale(config), args.newest)
    print(json.dumps({"run_dir": str(args.run_dir), "step": int(state["learner"]["step"]),
                      "discount": config.discount, "newest": args.newest, **summarise(rows)}))


if __name__ == "__main__":
    main()
