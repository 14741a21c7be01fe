"""One typed config for a run: loaded from a YAML preset or file, overridden by `key=value`.

Every key is a field of `MuZeroConfig`; an unknown key or a value of the wrong type fails with a
`ConfigError` naming the key, so a typo never silently falls back to a default.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import typing
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from muzero_core.value_scaling import transform

# the support's two ways (muzero_core/support.py; that module imports torch, this one must not)
SUPPORT_SPACES = ("transformed", "value")

PRESETS = ("cartpole", "lunarlander", "paper-lunarlander")
# env_variant: the environment it changes (muzero_core/reference_lunarlander.py builds it)
ENV_VARIANTS = {"reference-deterministic": "LunarLander-v3"}
DEVICE_PATTERN = re.compile(r"auto|cpu|cuda(:\d+)?")


class ConfigError(ValueError):
    """A config key is unknown, or its value has the wrong type or range."""


# Every key belongs to one section. A config file may give its keys flat or under their
# section's name (`agent: {discount: 0.99}`); a run's config.yaml is written flat.
SECTIONS = {
    "environment": "what is played",
    "agent": "the algorithm: networks, search, losses, replay, reanalysis",
    "run": "one run's length, evaluation, checkpoints, seed and machine",
    "experimental": "tried and kept for study: no preset uses them (screened without a gain)",
}


def key(default: Any, section: str, help_text: str) -> Any:
    """A config field with its section and a one-line help (`muzero config` lists them)."""
    assert section in SECTIONS, section
    return dataclasses.field(default=default, metadata={"section": section, "help": help_text})


@dataclass(frozen=True)
class MuZeroConfig:
    # Environment
    env_id: str = key(
        "CartPole-v1", "environment",
        "the gymnasium environment (vector observations, discrete actions)")
    max_episode_steps: int = key(0, "environment", "time limit in frames; 0: the environment's own")
    # "": env_id as gymnasium registers it. "reference-deterministic": the paper's reference
    # LunarLander (fixed terrain, no engine noise, random initial push, rewards x 1/3, 700 moves;
    # rewards in eval.csv are on that 1/3 scale); needs env_id LunarLander-v3
    env_variant: str = key(
        "", "environment",
        "'' or reference-deterministic: the reference code's LunarLander")
    # frames each decision's action is played for, rewards summed (1: every frame; the time
    # limit still counts frames; env steps, games and the discount count decisions)
    action_repeat: int = key(1, "environment", "frames each decision is played for, rewards summed")
    # decisions each observation shows, each with the one-hot of the action that led to it,
    # newest last (1: the current observation only, the paper's)
    observation_history: int = key(
        1, "experimental",
        "decisions each observation shows, with their actions (1: the paper's)")
    # Networks (MLPs for vector observations)
    state_dim: int = key(8, "agent", "size of the hidden state s")
    hidden: tuple[int, ...] = key((16,), "agent", "hidden layer sizes of every MLP (h, g, f, h^-1)")
    reward_support_size: int = key(5, "agent", "bins per side of the categorical reward (transformed space)")
    value_support_size: int = key(20, "agent", "bins per side of the categorical value (transformed space)")
    max_abs_return: float = key(334.0, "agent", "largest |value| the value support must represent")
    # how the reward and value heads are written and read (muzero_core/support.py): MuZero's
    # h^-1 of the mean bin pulls a spread belief towards 0, e.g. a 20 % crash risk of -100 reads
    # -7 (docs/results/lunarlander-fair/endings.md); "value" reads the distribution's mean
    support_space: str = key(
        "transformed", "agent",
        "transformed (MuZero: two-hot in h-space, h^-1 of the mean bin) or value (two-hot "
        "between the bins' values, their mean)")
    # Search
    num_simulations: int = key(50, "agent", "MCTS simulations per move (acting and reanalysis)")
    discount: float = key(0.997, "agent", "discount per decision")
    pb_c_init: float = key(1.25, "agent", "pUCT c1")
    pb_c_base: float = key(19652.0, "agent", "pUCT c2")
    dirichlet_alpha: float = key(0.25, "agent", "root noise Dirichlet alpha")
    exploration_fraction: float = key(0.25, "agent", "share of root noise in the root prior")
    # visit-count temperature: [[from_training_step, temperature], ...]
    visit_softmax_temperatures: tuple[tuple[int, float], ...] = key(
        ((0, 1.0), (5000, 0.5), (7500, 0.25)), "agent",
        "[[from_training_step, temperature], ...] for acting")
    # Training
    training_steps: int = key(10000, "run", "training steps of the full loss (after pretraining)")
    batch_size: int = key(128, "agent", "windows per training step")
    unroll_steps: int = key(10, "agent", "K: dynamics steps unrolled in training")
    td_steps: int = key(50, "agent", "n of the n-step value targets")
    lr_init: float = key(0.02, "agent", "initial learning rate (Adam)")
    lr_decay_rate: float = key(0.9, "agent", "lr = lr_init * lr_decay_rate ** (step / lr_decay_steps)")
    lr_decay_steps: int = key(1000, "agent", "steps over which the learning rate decays by lr_decay_rate")
    weight_decay: float = key(1e-4, "agent", "L2 weight decay")
    value_loss_weight: float = key(1.0, "agent", "weight of the value loss")
    # where the value targets' bootstrap v_{t+n} comes from: 0, the values stored with each game
    # (its search's root values, as old as the weights that played or last reanalysed it); N > 0,
    # a target network's value of o_{t+n}, computed when the batch is drawn, the target network
    # being the learner's weights copied every N steps (MuZero Reanalyze, EfficientZero)
    target_network_interval: int = key(
        0, "agent",
        "value bootstraps from a target network copied every N steps; 0: stored values")
    # clip the gradient's global L2 norm to this before each step (EfficientZero and LightZero
    # clip; the paper's code did not); 0: no clipping
    max_grad_norm: float = key(
        0.0, "experimental",
        "clip the gradient's global L2 norm to this; 0: no clipping")
    # the actors, reanalysis and the evaluator play with an exponential moving average of the
    # learner's weights, this decay per optimiser step (warmed up as min(decay, (1 + t) / (10 + t)));
    # 0: with the learner's own weights, as the paper
    weights_average_decay: float = key(
        0.0, "experimental",
        "act with an EMA of the weights at this decay; 0: the learner's own")
    # where the learner's network, optimiser and batches live: auto (cuda when available), cpu,
    # cuda, cuda:N. The search always runs on the CPU (compiled), with weights copied there.
    device: str = key("auto", "run", "the learner's torch device: auto, cpu, cuda, cuda:N")
    # The paper's variants
    reconstruction_weight: float = key(0.0, "agent", "w_g, the weight of the reconstruction loss l^g")
    consistency_weight: float = key(0.0, "agent", "w_c, the weight of the consistency loss l^c")
    pretrain_steps: int = key(0, "agent", "steps of w_g l^g + w_c l^c alone before the full loss")
    # Replay
    replay_buffer_size: int = key(500, "agent", "games replay keeps (first in, first out)")
    # a cap on the positions (steps) replay keeps: the oldest games go while the stored ones hold
    # more, so memory is bounded whatever the games' length; 0: no cap beyond the game window
    replay_max_positions: int = key(0, "agent", "positions replay keeps at most; 0: no cap beyond the games")
    priority_alpha: float = key(0.5, "agent", "prioritised replay: priority = |v - z| ** alpha")
    priority_beta: float = key(1.0, "agent", "prioritised replay: importance weights (N P(i)) ** -beta")
    min_replay_positions: int = key(1000, "agent", "no training below this many stored positions")
    # Self-play and reanalysis
    num_envs: int = key(32, "run", "environments each actor steps together (one batched search)")
    train_steps_per_env_step: float = key(
        0.0, "agent",
        "rate limit: training steps per environment step; 0: none")
    rate_limit_slack: float = key(100.0, "agent", "training steps either side may run ahead of that ratio")
    reanalyze: bool = key(True, "agent", "refresh stored games' targets with newer weights")
    reanalyze_fraction: float = key(0.25, "agent", "share of searched positions spent on reanalysis")
    # what a refresh recomputes: "search", a fresh search's policy and value (MuZero Reanalyze);
    # "network-value", the reference code's: only the values, the network's value of each stored
    # observation (no search), the stored policies kept
    reanalyze_targets: str = key(
        "search", "agent",
        "search (policy and value) or network-value (values only)")
    # Evaluation and bookkeeping
    eval_interval: int = key(250, "run", "training steps between greedy evaluations")
    eval_episodes: int = key(4, "run", "greedy episodes per evaluation")
    # simulations per move of the greedy evaluations (the evaluator's search budget; acting and
    # reanalysis keep num_simulations); 0: num_simulations
    eval_simulations: int = key(
        0, "experimental",
        "simulations per move of the greedy evaluations; 0: num_simulations")
    # The reference code's test protocol beside the greedy one: one episode every this many
    # training steps, most-visited action with root noise on (its test worker), into
    # eval_reference.csv; 0: off.
    reference_eval_interval: int = key(0, "run", "the reference code's test episode every N steps; 0: off")
    checkpoint_interval: int = key(1000, "run", "training steps between checkpoints")
    # services with replay shards: an actor keeps its shard through a restart this long, then
    # sends its games to the live shards (a shorter wait moves games sooner after a real loss,
    # a longer one rides out slower restarts)
    shard_gone_after_s: float = key(
        60.0, "run", "seconds an actor's replay shard may be away before its games go to another")
    seed: int = key(0, "run", "random seed")
    # `muzero train` only: acting, reanalysis and learning take turns in one thread in a fixed
    # order, torch's deterministic kernels, checkpoints carry the games in progress: the same
    # seed on the same machine gives the same eval.csv and metrics.csv, resumed or not (slower:
    # the actor no longer plays beside the learner)
    deterministic: bool = key(False, "run", "muzero train: one thread, fixed order: runs repeat exactly")

    def __post_init__(self) -> None:
        _validate(self)

    def replace(self, **changes: Any) -> MuZeroConfig:
        return from_dict({**self.to_dict(), **changes})

    def to_dict(self) -> dict[str, Any]:
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, tuple):
                value = [list(v) if isinstance(v, tuple) else v for v in value]
            out[f.name] = value
        return out

    def temperature(self, training_step: int) -> float:
        current = self.visit_softmax_temperatures[0][1]
        for start, temperature in self.visit_softmax_temperatures:
            if training_step >= start:
                current = temperature
        return current

    def learning_rate(self, step: int) -> float:
        """The rate at optimiser step `step` (pretraining included): the decay runs over training
        steps of the full loss, so pretraining neither spends it nor delays it; pretraining steps
        use the schedule from its own start."""
        phase_step = step if step < self.pretrain_steps else step - self.pretrain_steps
        return self.lr_init * self.lr_decay_rate ** (phase_step / self.lr_decay_steps)


FIELDS = {f.name: f for f in dataclasses.fields(MuZeroConfig)}
_HINTS = typing.get_type_hints(MuZeroConfig)


def _coerce(name: str, value: Any, hint: Any) -> Any:
    origin = typing.get_origin(hint)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"config key '{name}': expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(name, v, args[0]) for v in value)
        if len(value) != len(args):
            raise ConfigError(f"config key '{name}': expected {len(args)} items, got {value!r}")
        return tuple(_coerce(name, v, a) for v, a in zip(value, args))
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"config key '{name}': expected true or false, got {value!r}")
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise ConfigError(f"config key '{name}': expected an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, str):  # YAML 1.1 reads 1e-3 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"config key '{name}': expected a number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"config key '{name}': expected a string, got {value!r}")
        return value
    raise ConfigError(f"config key '{name}': unsupported type {hint}")


# training_step,reward of the reference protocol (reference_eval_interval); here, not beside the
# evaluation code, so that reading results (`muzero experiment`, every CLI start) needs no torch
REFERENCE_EVAL_CSV = "eval_reference.csv"
REANALYZE_TARGETS = ("search", "network-value")


def _check(ok: bool, name: str, message: str) -> None:
    if not ok:
        raise ConfigError(f"config key '{name}': {message}")


def _validate(c: MuZeroConfig) -> None:
    for name in ("state_dim", "num_simulations", "training_steps", "batch_size", "unroll_steps",
                 "td_steps", "lr_decay_steps", "replay_buffer_size", "num_envs", "eval_interval",
                 "eval_episodes", "checkpoint_interval", "reward_support_size", "value_support_size",
                 "action_repeat", "observation_history"):
        _check(getattr(c, name) >= 1, name, f"must be at least 1, got {getattr(c, name)}")
    for name in ("max_episode_steps", "pretrain_steps", "min_replay_positions",
                 "reference_eval_interval", "replay_max_positions", "eval_simulations"):
        _check(getattr(c, name) >= 0, name, f"must be 0 or more, got {getattr(c, name)}")
    _check(len(c.hidden) >= 1 and all(h >= 1 for h in c.hidden), "hidden",
           f"must be a non-empty list of positive sizes, got {list(c.hidden)}")
    _check(0.0 < c.discount <= 1.0, "discount", f"must be in (0, 1], got {c.discount}")
    for name in ("exploration_fraction", "reanalyze_fraction", "priority_beta"):
        _check(0.0 <= getattr(c, name) <= 1.0, name, f"must be in [0, 1], got {getattr(c, name)}")
    for name in ("lr_init", "dirichlet_alpha", "pb_c_init", "pb_c_base", "lr_decay_rate",
                 "max_abs_return", "shard_gone_after_s"):
        _check(math.isfinite(getattr(c, name)) and getattr(c, name) > 0, name,
               f"must be positive and finite, got {getattr(c, name)}")
    for name in ("weight_decay", "value_loss_weight", "max_grad_norm", "reconstruction_weight",
                 "consistency_weight", "priority_alpha", "train_steps_per_env_step",
                 "rate_limit_slack"):
        _check(getattr(c, name) >= 0, name, f"must be 0 or more, got {getattr(c, name)}")
    _check(c.target_network_interval >= 0, "target_network_interval",
           f"must be 0 (off) or a number of steps, got {c.target_network_interval}")
    _check(0.0 <= c.weights_average_decay < 1.0, "weights_average_decay",
           f"must be in [0, 1), got {c.weights_average_decay}")
    # below the minimum, sampling would wait for ever for positions the cap keeps evicting
    _check(c.replay_max_positions == 0 or c.replay_max_positions >= c.min_replay_positions,
           "replay_max_positions", f"{c.replay_max_positions} is below min_replay_positions="
           f"{c.min_replay_positions}: training would never start (0: no cap)")
    known = ", ".join(repr(v) for v in ("", *ENV_VARIANTS))
    _check(c.env_variant == "" or c.env_variant in ENV_VARIANTS, "env_variant",
           f"unknown variant {c.env_variant!r} (known: {known})")
    _check(c.env_variant == "" or c.env_id == ENV_VARIANTS.get(c.env_variant), "env_variant",
           f"{c.env_variant!r} is a variant of {ENV_VARIANTS.get(c.env_variant)}, not of {c.env_id!r}"
           f" (set env_id: {ENV_VARIANTS.get(c.env_variant)})")
    _check(c.support_space in SUPPORT_SPACES, "support_space",
           f"unknown {c.support_space!r} (known: {', '.join(map(repr, SUPPORT_SPACES))})")
    _check(c.reanalyze_targets in REANALYZE_TARGETS, "reanalyze_targets",
           f"unknown {c.reanalyze_targets!r} (known: {', '.join(map(repr, REANALYZE_TARGETS))})")
    temps = c.visit_softmax_temperatures
    _check(len(temps) >= 1 and temps[0][0] == 0, "visit_softmax_temperatures",
           "must be a list of [from_step, temperature] starting at step 0")
    _check(all(t >= 0 for _, t in temps), "visit_softmax_temperatures", "temperatures must be >= 0")
    _check(list(temps) == sorted(temps), "visit_softmax_temperatures", "steps must increase")
    _check(c.pretrain_steps == 0 or c.reconstruction_weight > 0 or c.consistency_weight > 0,
           "pretrain_steps", "pretraining needs reconstruction_weight or consistency_weight > 0")
    _check(DEVICE_PATTERN.fullmatch(c.device) is not None, "device",
           f"must be auto, cpu, cuda or cuda:N, got {c.device!r}")
    needed = transform(c.max_abs_return)
    _check(needed <= c.value_support_size, "value_support_size",
           f"{c.value_support_size} bins per side cannot represent returns up to "
           f"max_abs_return={c.max_abs_return} (needs {math.ceil(needed)})")


def section_of(name: str) -> str:
    return FIELDS[name].metadata["section"]


def flatten_sections(values: dict[str, Any]) -> dict[str, Any]:
    """Keys given under their section's name, lifted to the top level; a key under another
    section's name is an error naming both."""
    flat: dict[str, Any] = {}
    for name, value in values.items():
        if name not in SECTIONS:
            flat[name] = value
            continue
        if not isinstance(value, dict):
            raise ConfigError(f"config section '{name}': expected a mapping of key: value, got {value!r}")
        for inner, inner_value in value.items():
            if inner in FIELDS and section_of(inner) != name:
                raise ConfigError(f"config key '{inner}' belongs to section '{section_of(inner)}', "
                                  f"not '{name}'")
            if inner in flat or inner in values:
                raise ConfigError(f"config key '{inner}' is given twice")
            flat[inner] = inner_value
    return flat


def from_dict(values: dict[str, Any]) -> MuZeroConfig:
    kwargs = {}
    for name, value in flatten_sections(values).items():
        if name not in FIELDS:
            close = difflib.get_close_matches(name, FIELDS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"unknown config key '{name}'{hint}")
        kwargs[name] = _coerce(name, value, _HINTS[name])
    return MuZeroConfig(**kwargs)


def parse_override(text: str) -> tuple[str, Any]:
    """`key=value` with the value read as YAML, so `hidden=[32,32]` and `reanalyze=false` work."""
    if "=" not in text:
        raise ConfigError(f"override '{text}' is not of the form key=value")
    key, raw = text.split("=", 1)
    key = key.strip()
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError as exc:
        raise ConfigError(f"config key '{key}': cannot parse value {raw!r}: {exc}") from exc
    return key, value


def read_yaml(path: Path) -> dict[str, Any]:
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a config file must be a mapping of key: value")
    return data


def _preset_values(name: str) -> dict[str, Any]:
    """A preset's keys; a preset with `base: OTHER` lists only where it differs from OTHER."""
    text = resources.files("muzero_core.presets").joinpath(f"{name}.yaml").read_text()
    values = yaml.safe_load(text)
    base = values.pop("base", None)
    values = flatten_sections(values)
    return {**_preset_values(base), **values} if base else values


def load_config(source: str, overrides: list[str] | tuple[str, ...] = ()) -> MuZeroConfig:
    """`source` is a preset name (`cartpole`, `lunarlander`, `paper-lunarlander`) or a path to a
    YAML file."""
    if source in PRESETS:
        values = _preset_values(source)
    else:
        path = Path(source)
        if not path.is_file():
            raise ConfigError(f"'{source}' is neither a preset ({', '.join(PRESETS)}) nor a file")
        values = flatten_sections(read_yaml(path))
    for text in overrides:
        key, value = parse_override(text)
        values[key] = value
    return from_dict(values)


def save_config(config: MuZeroConfig, path: Path, extra: dict[str, Any] | None = None) -> None:
    data = config.to_dict()
    if extra:
        data = {**data, **extra}
    path.write_text(yaml.safe_dump(data, sort_keys=False))


__all__ = ["MuZeroConfig", "ConfigError", "load_config", "from_dict", "save_config",
           "parse_override", "PRESETS", "SECTIONS", "section_of"]
