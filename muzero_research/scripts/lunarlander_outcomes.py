"""How a LunarLander run's greedy policy ends its episodes: landed (the final reward is +100, the
lander at rest), crashed (-100: body contact or out of bounds) or timed out (the 1,000-step
limit), from a checkpoint of `muzero train`. On the reference's variant (`env_variant:
reference-deterministic`) the final rewards are +-100 / 3 and the limit 700 frames; returns are
printed in the scale the run saw (x 3 for the original one).

The episodes are played by `muzero_core.self_play.evaluate` itself (the same greedy search as the
run's eval.csv; seeds 10,000 + i as there at step 0): each environment it makes is wrapped to
record how its episode ended, nothing else changes.

    .venv/bin/python muzero_research/scripts/lunarlander_outcomes.py RUN_DIR [--checkpoint PATH [PATH ...]]
        [--episodes 20] [--simulations N] [--temperature T]

Several `--checkpoint`s are averaged parameter by parameter: what evaluating a weights average
over those steps would see.

`--simulations` searches with N simulations instead of the run's; `--temperature` draws each
action from the visit counts at that temperature (self-play's choice, without its root noise)
instead of taking the most-visited one: whether the greedy policy, not the network, is what fails.

Prints one JSON object: counts and shares per outcome; per outcome the mean return and length,
how many ended with a leg on the ground and the mean final height (observation[1], 0 at the
pad): a timed-out lander on the ground is sliding or rocking, one above it hovers; the share of
moves that fired the main engine, and the mean move at which a leg first touched (a lander that
lands late either descends slowly or sits on the pad firing: these two tell which); how it
arrived at that first touch (`at_contact`: mean |angle| and |angular velocity|, the vertical
speed, how many touched over the pad: a lander that crashes after its legs touched arrived tilted,
turning or fast, or off the pad on a slope). And how close
the greedy choices were (`decisions`): per move, the most-visited action's share of the root's
visits minus the runner-up's; a policy whose moves are won by a visit or two swings with small
changes of the network.
"""

from __future__ import annotations

import argparse
import contextlib
import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from muzero_core import self_play
from muzero_core.checkpoint import load_latest
from muzero_core.config import MuZeroConfig
from muzero_core.inference import InferenceWeights, export_weights
from muzero_core.learner import acting_state, load_acting_network
from muzero_core.networks import NetworkShape
from muzero_core.reference_lunarlander import reward_scale

LANDED, CRASHED, TIMED_OUT, OTHER = "landed", "crashed", "timed_out", "other"


@dataclass
class Episode:
    outcome: str
    length: int
    total: float
    final_reward: float
    on_ground: bool  # a leg touching at the end (LunarLander's observation[6:8])
    height: float  # observation[1] at the end: 0 is the pad's height
    first_contact: int | None  # the move at which a leg first touched, None if none did
    main_engine: int  # moves that fired the main engine (action 2)
    # at the first touch: |angle| (rad), |angular velocity| and the vertical speed (observation
    # 4, 5, 3: a lander that arrives tilted or turning tips onto its body), and whether it was
    # over the pad (|x| < 0.2, observation 0: the pad spans the middle fifth)
    contact_angle: float | None = None
    contact_spin: float | None = None
    contact_fall: float | None = None
    contact_on_pad: bool | None = None


def classify(final_reward: float, terminated: bool, truncated: bool, scale: float = 1.0) -> str:
    """LunarLander sets the last reward to exactly +100 (at rest) or -100 (crash, out of bounds)
    when it terminates, times `scale` where the environment scales its rewards; a truncation is
    the time limit."""
    if terminated and np.isclose(final_reward, 100.0 * scale, rtol=0, atol=1e-9):
        return LANDED
    if terminated and np.isclose(final_reward, -100.0 * scale, rtol=0, atol=1e-9):
        return CRASHED
    if truncated:
        return TIMED_OUT
    return OTHER


class OutcomeRecorder(gym.Wrapper):
    """Records each finished episode of the wrapped environment into `episodes`."""

    def __init__(self, env: gym.Env, episodes: list[Episode], scale: float = 1.0) -> None:
        super().__init__(env)
        self.episodes, self.scale = episodes, scale
        self._start_episode()

    def _start_episode(self) -> None:
        self.length, self.total, self.main_engine = 0, 0.0, 0
        self.first_contact: int | None = None
        self.contact_obs: np.ndarray | None = None

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self._start_episode()
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.length += 1
        self.total += float(reward)
        self.main_engine += int(action) == 2
        touching = bool(obs[6] > 0.5 or obs[7] > 0.5)
        if touching and self.first_contact is None:
            self.first_contact = self.length
            self.contact_obs = np.array(obs, np.float64)
        if terminated or truncated:
            outcome = classify(float(reward), bool(terminated), bool(truncated), self.scale)
            at = self.contact_obs
            contact = (None,) * 4 if at is None else (
                abs(float(at[4])), abs(float(at[5])), float(at[3]), bool(abs(at[0]) < 0.2))
            self.episodes.append(Episode(outcome, self.length, self.total, float(reward), touching,
                                         float(obs[1]), self.first_contact, self.main_engine,
                                         *contact))
        return obs, reward, terminated, truncated, info


@contextlib.contextmanager
def recorded_envs(episodes: list[Episode]) -> Iterator[None]:
    """`self_play.make_frame_env` wrapped with an OutcomeRecorder while the block runs: inside
    any action repeat, so lengths count frames and the final reward is the last frame's."""
    original = self_play.make_frame_env
    self_play.make_frame_env = lambda config: OutcomeRecorder(original(config), episodes,
                                                              reward_scale(config))
    try:
        yield
    finally:
        self_play.make_frame_env = original


@contextlib.contextmanager
def recorded_searches(visit_counts: list[np.ndarray]) -> Iterator[None]:
    """`self_play.search` recording each root's visit counts [B, A] while the block runs."""
    original = self_play.search

    def recording(*args: Any, **kwargs: Any) -> Any:
        result = original(*args, **kwargs)
        visit_counts.append(np.array(result.visit_counts, np.float64))
        return result

    self_play.search = recording
    try:
        yield
    finally:
        self_play.search = original


def decision_margins(visit_counts: list[np.ndarray]) -> dict[str, Any]:
    """The most-visited action's visit share minus the runner-up's, over every move searched."""
    counts = np.concatenate(visit_counts)
    shares = np.sort(counts / counts.sum(1, keepdims=True), axis=1)
    margin = shares[:, -1] - shares[:, -2]
    return {"moves": len(margin), "median_margin": round(float(np.median(margin)), 3),
            "mean_top_share": round(float(shares[:, -1].mean()), 3),
            "share_within_0.05": round(float((margin <= 0.05).mean()), 3),
            "share_within_0.1": round(float((margin <= 0.1).mean()), 3)}


def load_weights(run_dir: Path, checkpoints: list[Path] | None
                 ) -> tuple[MuZeroConfig, InferenceWeights, int]:
    """The run's config and the acting weights of `checkpoints` (default: its newest); several
    checkpoints are averaged parameter by parameter (as a weights average over them would act)."""
    from muzero_cli.embedded_trainer import load_run_config

    config = load_run_config(run_dir)
    if checkpoints:
        import torch

        states = [torch.load(path, weights_only=True, map_location="cpu")["learner"]
                  for path in checkpoints]
    else:
        found = load_latest(run_dir / "checkpoints")
        if found is None:
            raise SystemExit(f"{run_dir}: no checkpoint in checkpoints/")
        states = [found[0]["learner"]]
    models = [acting_state(state) for state in states]
    averaged = {name: sum(m[name] for m in models) / len(models) if value.is_floating_point() else value
                for name, value in models[0].items()}
    obs_dim, actions = self_play.env_spaces(config)
    network = load_acting_network({"model": averaged},
                                  NetworkShape.from_config(config, obs_dim, actions))
    return config, export_weights(network), max(int(state["step"]) for state in states)


def summarise(episodes: list[Episode]) -> dict[str, Any]:
    out: dict[str, Any] = {"episodes": len(episodes),
                           "mean_return": round(float(np.mean([e.total for e in episodes])), 1)}
    for outcome in (LANDED, CRASHED, TIMED_OUT, OTHER):
        chosen = [e for e in episodes if e.outcome == outcome]
        out[outcome] = {"count": len(chosen), "share": round(len(chosen) / len(episodes), 3)}
        if chosen:
            out[outcome]["mean_return"] = round(float(np.mean([e.total for e in chosen])), 1)
            out[outcome]["mean_length"] = round(float(np.mean([e.length for e in chosen])), 1)
            out[outcome]["on_ground"] = sum(e.on_ground for e in chosen)
            out[outcome]["mean_final_height"] = round(float(np.mean([e.height for e in chosen])), 3)
            out[outcome]["main_engine_share"] = round(
                sum(e.main_engine for e in chosen) / sum(e.length for e in chosen), 3)
            touched = [e for e in chosen if e.first_contact is not None]
            if touched:  # moves in the air before a leg first touched, and how it arrived
                out[outcome]["mean_first_contact"] = round(float(np.mean(
                    [e.first_contact for e in touched])), 1)
                out[outcome]["at_contact"] = {
                    "mean_abs_angle": round(float(np.mean([e.contact_angle for e in touched])), 3),
                    "mean_abs_spin": round(float(np.mean([e.contact_spin for e in touched])), 3),
                    "mean_fall_speed": round(float(np.mean([e.contact_fall for e in touched])), 3),
                    "on_pad": sum(bool(e.contact_on_pad) for e in touched)}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path, help="a run directory of `muzero train`")
    parser.add_argument("--checkpoint", type=Path, nargs="+",
                        help="a step_N.pt (default: the run's newest); several: their weights "
                             "averaged, parameter by parameter")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=10_000, help="episode i plays seed SEED + i")
    parser.add_argument("--simulations", type=int,
                        help="simulations per move (default: the run's evaluations', "
                             "eval_simulations or else num_simulations)")
    parser.add_argument("--temperature", type=float, default=0.0,
                        help="draw actions from the visits at this temperature (default 0: greedy)")
    args = parser.parse_args()
    config, weights, step = load_weights(args.run_dir, args.checkpoint)
    simulations = self_play.greedy_simulations(config) if args.simulations is None else args.simulations
    if simulations < 1:
        parser.error(f"--simulations must be at least 1, got {simulations}")
    episodes: list[Episode] = []
    visit_counts: list[np.ndarray] = []
    with recorded_envs(episodes), recorded_searches(visit_counts):
        returns = self_play.evaluate(config, weights, args.episodes, args.seed,
                                     temperature=args.temperature, simulations=simulations)
    assert returns is not None and len(episodes) == len(returns)
    print(json.dumps({"run_dir": str(args.run_dir), "step": step,
                      "checkpoints": [p.name for p in args.checkpoint or []],
                      "simulations": simulations, "temperature": args.temperature,
                      **summarise(episodes),
                      "decisions": decision_margins(visit_counts)}))


if __name__ == "__main__":
    main()
