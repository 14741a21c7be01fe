"""An experiment grid read from YAML: variants x seeds, each one `muzero train` run.

Every run's config is resolved (and validated) when the grid is read, so a typo in any variant
stops the grid before anything starts. Precedence, lowest first: the base preset or file, the
grid's `set`, the command line's `--set`, the variant's own `set`, then `--steps` and the seed."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from muzero_core.config import PRESETS, ConfigError, MuZeroConfig, from_dict, load_config, parse_override

GRID_KEYS = {"name", "base", "seeds", "set", "variants", "sweep"}
VARIANT_KEYS = {"name", "label", "group", "weight", "set"}


@dataclass(frozen=True)
class Variant:
    name: str  # short id, e.g. "lg-lc"
    label: str  # for legends and tables, e.g. "l^g + l^c"
    group: str  # results/<group>/<env>/...
    tag: str  # .../lr<tag>.csv (the paper's loss weight, e.g. "1.0")
    overrides: dict[str, Any]


@dataclass(frozen=True)
class RunSpec:
    variant: Variant
    seed: int
    config: MuZeroConfig
    run_dir: Path

    @property
    def env(self) -> str:
        return self.config.env_id

    @property
    def total_steps(self) -> int:
        return self.config.pretrain_steps + self.config.training_steps

    @property
    def key(self) -> str:
        return f"{self.variant.group}/{self.env}/lr{self.variant.tag} seed {self.seed}"


@dataclass(frozen=True)
class Grid:
    name: str
    base: str
    seeds: tuple[int, ...]
    common: dict[str, Any]
    variants: tuple[Variant, ...]


def experiment_presets() -> list[str]:
    folder = resources.files("muzero_research.experiments")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def format_tag(value: Any) -> str:
    """The paper's file names: lr0.0, lr0.5, lr1.0 (floats as Python writes them)."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return repr(float(value))
    return str(value)


def paper_label(config: MuZeroConfig) -> str:
    """The paper's notation for a config's variant: MuZero, 1/2 l^g, l^g + l^c pre, ..."""
    parts = []
    for weight, term in ((config.reconstruction_weight, "l^g"), (config.consistency_weight, "l^c")):
        if weight > 0:
            prefix = "" if weight == 1 else "1/2 " if weight == 0.5 else f"{weight:g} "
            parts.append(prefix + term)
    if not parts:
        return "MuZero"
    return " + ".join(parts) + (" pre" if config.pretrain_steps else "")


def plot_label(label: str) -> str:
    """The paper's notation in matplotlib's mathtext: l^g -> $l^g$, 1/2 -> a half."""
    return label.replace("l^g", "$l^g$").replace("l^c", "$l^c$").replace("1/2 ", "\u00bd ")


def markdown_label(label: str) -> str:
    return label.replace("l^g", "l<sup>g</sup>").replace("l^c", "l<sup>c</sup>").replace("1/2 ", "\u00bd ")


def _mapping(value: Any, where: str) -> dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{where}: expected a mapping of config key: value, got {value!r}")
    return dict(value)


def _safe_name(text: str, where: str) -> str:
    if not text or "/" in text or "\\" in text or text in (".", "..") or text.strip() != text:
        raise ConfigError(f"{where}: {text!r} cannot be a folder or file name")
    return text


def _variants(data: dict[str, Any], where: str) -> list[Variant]:
    if ("variants" in data) == ("sweep" in data):
        raise ConfigError(f"{where}: give either 'variants' (a list) or 'sweep' (key: [values])")
    if "sweep" in data:
        sweep = _mapping(data["sweep"], f"{where}: sweep")
        if not sweep or not all(isinstance(v, list) and v for v in sweep.values()):
            raise ConfigError(f"{where}: sweep must map config keys to non-empty lists of values")
        keys = list(sweep)
        group = "+".join(keys)
        out = []
        for values in itertools.product(*(sweep[k] for k in keys)):
            tag = "_".join(format_tag(v) for v in values)
            label = ", ".join(f"{k}={v}" for k, v in zip(keys, values))
            out.append(Variant(f"{group}={tag}", label, group, tag, dict(zip(keys, values))))
        return out
    raw = data["variants"]
    if not isinstance(raw, list) or not raw:
        raise ConfigError(f"{where}: variants must be a non-empty list")
    out = []
    for i, item in enumerate(raw):
        at = f"{where}: variant {i + 1}"
        if not isinstance(item, dict):
            raise ConfigError(f"{at}: expected a mapping with name, group, weight, set")
        unknown = set(item) - VARIANT_KEYS
        if unknown:
            raise ConfigError(f"{at}: unknown field(s) {sorted(unknown)} (known: {sorted(VARIANT_KEYS)})")
        if "name" not in item:
            raise ConfigError(f"{at}: needs a name")
        name = str(item["name"])
        group = _safe_name(str(item.get("group", name)), f"{at}: group")
        tag = _safe_name(format_tag(item.get("weight", 0.0)), f"{at}: weight")
        out.append(Variant(name, str(item.get("label", name)), group, tag,
                           _mapping(item.get("set"), f"{at}: set")))
    return out


def _check_unique(variants: list[Variant], where: str) -> None:
    names = [v.name for v in variants]
    places = [(v.group, v.tag) for v in variants]
    for values, what in ((names, "name"), (places, "group and weight")):
        dupes = sorted({str(x) for x in values if values.count(x) > 1})
        if dupes:
            raise ConfigError(f"{where}: two variants share the {what} {', '.join(dupes)}")


def _seeds(value: Any, where: str) -> tuple[int, ...]:
    if isinstance(value, int) and not isinstance(value, bool) and value >= 1:
        return tuple(range(value))
    if isinstance(value, list) and value and all(isinstance(s, int) and s >= 0 for s in value):
        return tuple(value)
    raise ConfigError(f"{where}: seeds must be a count (>= 1) or a list of seeds, got {value!r}")


def read_grid(source: str) -> tuple[Grid, Path]:
    """A preset name (`paper-cartpole`) or a YAML file; returns the grid and its folder."""
    if source in experiment_presets():
        text = resources.files("muzero_research.experiments").joinpath(f"{source}.yaml").read_text()
        folder = Path.cwd()
    else:
        path = Path(source)
        if not path.is_file():
            presets = ", ".join(experiment_presets())
            raise ConfigError(f"'{source}' is neither an experiment preset ({presets}) nor a file")
        text, folder = path.read_text(), path.parent
    try:
        data = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a grid file must be a mapping")
    unknown = set(data) - GRID_KEYS
    if unknown:
        raise ConfigError(f"{source}: unknown grid field(s) {sorted(unknown)} (known: {sorted(GRID_KEYS)})")
    if "base" not in data:
        raise ConfigError(f"{source}: needs 'base' (a preset: {', '.join(PRESETS)}, or a config file)")
    base = str(data["base"])
    if base not in PRESETS and not Path(base).is_absolute():
        base = str(folder / base)
    variants = _variants(data, source)
    _check_unique(variants, source)
    name = _safe_name(str(data.get("name", Path(source).stem)), f"{source}: name")
    grid = Grid(name, base, _seeds(data.get("seeds", 1), source),
                _mapping(data.get("set"), f"{source}: set"), tuple(variants))
    return grid, folder


def resolve_runs(grid: Grid, runs_dir: Path, cli_overrides: list[str], steps: int | None = None,
                 seeds: int | None = None) -> list[RunSpec]:
    """Every run of the grid, seed-major (seed 0 of every variant first), configs validated."""
    base = load_config(grid.base).to_dict()
    cli = dict(parse_override(text) for text in cli_overrides)
    seed_list = tuple(range(seeds)) if seeds else grid.seeds
    specs = []
    for seed in seed_list:
        for variant in grid.variants:
            values = {**base, **grid.common, **cli, **variant.overrides, "seed": seed}
            if steps is not None:
                values["training_steps"] = steps
            try:
                config = from_dict(values)
            except ConfigError as exc:
                raise ConfigError(f"variant '{variant.name}': {exc}") from exc
            run_dir = runs_dir / variant.group / config.env_id / f"lr{variant.tag}" / f"seed{seed}"
            specs.append(RunSpec(variant, seed, config, run_dir))
    return specs
