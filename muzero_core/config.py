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

PRESETS = ("cartpole", "lunarlander", "paper-lunarlander")
# env_variant: the environment it changes (muzero_core/reference_lunarlander.py builds it)
ENV_VARIANTS = {"reference-deterministic": "LunarLander-v3"}
DEVICE_PATTERN = re.compile(r"auto|cpu|cuda(:\d+)?")


class ConfigError(ValueError):
    """A config key is unknown, or its value has the wrong type or range."""


@dataclass(frozen=True)
class MuZeroConfig:
    # Environment
    env_id: str = "CartPole-v1"
    max_episode_steps: int = 0  # 0: the environment's own time limit
    # "": env_id as gymnasium registers it. "reference-deterministic": the paper's reference
    # LunarLander (fixed terrain, no engine noise, random initial push, rewards x 1/3, 700 moves;
    # rewards in eval.csv are on that 1/3 scale); needs env_id LunarLander-v3
    env_variant: str = ""
    # frames each decision's action is played for, rewards summed (1: every frame; the time
    # limit still counts frames; env steps, games and the discount count decisions)
    action_repeat: int = 1
    # decisions each observation shows, each with the one-hot of the action that led to it,
    # newest last (1: the current observation only, the paper's)
    observation_history: int = 1
    # Networks (MLPs for vector observations)
    state_dim: int = 8
    hidden: tuple[int, ...] = (16,)
    reward_support_size: int = 5  # bins -n..n in the transformed space
    value_support_size: int = 20
    max_abs_return: float = 334.0  # the largest |value| the value support must represent
    # Search
    num_simulations: int = 50
    discount: float = 0.997
    pb_c_init: float = 1.25
    pb_c_base: float = 19652.0
    dirichlet_alpha: float = 0.25
    exploration_fraction: float = 0.25
    # visit-count temperature: [[from_training_step, temperature], ...]
    visit_softmax_temperatures: tuple[tuple[int, float], ...] = ((0, 1.0), (5000, 0.5), (7500, 0.25))
    # Training
    training_steps: int = 10000
    batch_size: int = 128
    unroll_steps: int = 10
    td_steps: int = 50
    lr_init: float = 0.02
    lr_decay_rate: float = 0.9  # lr = lr_init * lr_decay_rate ** (step / lr_decay_steps)
    lr_decay_steps: int = 1000
    weight_decay: float = 1e-4
    value_loss_weight: float = 1.0
    # where the value targets' bootstrap v_{t+n} comes from: 0, the values stored with each game
    # (its search's root values, as old as the weights that played or last reanalysed it); N > 0,
    # a target network's value of o_{t+n}, computed when the batch is drawn, the target network
    # being the learner's weights copied every N steps (MuZero Reanalyze, EfficientZero)
    target_network_interval: int = 0
    # clip the gradient's global L2 norm to this before each step (EfficientZero and LightZero
    # clip; the paper's code did not); 0: no clipping
    max_grad_norm: float = 0.0
    # the actors, reanalysis and the evaluator play with an exponential moving average of the
    # learner's weights, this decay per optimiser step (warmed up as min(decay, (1 + t) / (10 + t)));
    # 0: with the learner's own weights, as the paper
    weights_average_decay: float = 0.0
    # where the learner's network, optimiser and batches live: auto (cuda when available), cpu,
    # cuda, cuda:N. The search always runs on the CPU (compiled), with weights copied there.
    device: str = "auto"
    # The paper's variants
    reconstruction_weight: float = 0.0  # w_g
    consistency_weight: float = 0.0  # w_c
    pretrain_steps: int = 0  # steps of w_g l^g + w_c l^c only, before the full loss
    # Replay
    replay_buffer_size: int = 500  # games
    # a cap on the positions (steps) replay keeps: the oldest games go while the stored ones hold
    # more, so memory is bounded whatever the games' length; 0: no cap beyond the game window
    replay_max_positions: int = 0
    priority_alpha: float = 0.5
    priority_beta: float = 1.0
    min_replay_positions: int = 1000  # no training below this many stored positions
    # Self-play and reanalysis
    num_envs: int = 32
    train_steps_per_env_step: float = 0.0  # rate limit: training steps per env step; 0: none
    rate_limit_slack: float = 100.0  # training steps either side may run ahead of that ratio
    reanalyze: bool = True
    reanalyze_fraction: float = 0.25  # share of search batches spent refreshing stored games
    # what a refresh recomputes: "search", a fresh search's policy and value (MuZero Reanalyze);
    # "network-value", the reference code's: only the values, the network's value of each stored
    # observation (no search), the stored policies kept
    reanalyze_targets: str = "search"
    # Evaluation and bookkeeping
    eval_interval: int = 250  # training steps between greedy evaluations
    eval_episodes: int = 4
    # simulations per move of the greedy evaluations (the evaluator's search budget; acting and
    # reanalysis keep num_simulations); 0: num_simulations
    eval_simulations: int = 0
    # The reference code's test protocol beside the greedy one: one episode every this many
    # training steps, most-visited action with root noise on (its test worker), into
    # eval_reference.csv; 0: off.
    reference_eval_interval: int = 0
    checkpoint_interval: int = 1000
    seed: int = 0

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
                 "max_abs_return"):
        _check(getattr(c, name) > 0, name, f"must be positive, got {getattr(c, name)}")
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


def from_dict(values: dict[str, Any]) -> MuZeroConfig:
    kwargs = {}
    for name, value in values.items():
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
        values = read_yaml(path)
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
           "parse_override", "PRESETS"]
