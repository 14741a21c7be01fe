"""`muzero config [PRESET|FILE] [--set key=value]...`: every config key by section, with its value
(the default, or the given config's) and one line on what it does."""

from __future__ import annotations

import argparse
import dataclasses

from muzero_core.config import PRESETS, SECTIONS, MuZeroConfig, from_dict, load_config, parse_override

DESCRIPTION = """Lists every config key, section by section, with one line on what it does and its
value: the default, or with a preset or file (and --set overrides) that config's, marked * where
it differs from the default. Config files may give keys flat or under their section's name:
  agent:
    discount: 0.99
"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", nargs="?", help=f"a preset ({', '.join(PRESETS)}) or a YAML file")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config key; repeatable, values read as YAML")


def _text(value: object) -> str:
    """As YAML would read it back: lists in brackets, quoted strings, true/false."""
    if isinstance(value, tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)


def describe(config: MuZeroConfig | None = None) -> str:
    default = MuZeroConfig()
    shown = config or default
    fields = dataclasses.fields(MuZeroConfig)
    width = max(len(f.name) for f in fields)
    lines = []
    for section, about in SECTIONS.items():
        lines += [f"{section}: {about}"]
        for f in fields:
            if f.metadata["section"] != section:
                continue
            value = getattr(shown, f.name)
            mark = "*" if config is not None and value != getattr(default, f.name) else " "
            lines.append(f"  {f.name:<{width}} {mark}{_text(value):<18} {f.metadata['help']}")
        lines.append("")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if args.config:
        config: MuZeroConfig | None = load_config(args.config, args.set)
    else:
        config = from_dict(dict(parse_override(t) for t in args.set)) if args.set else None
    print(describe(config), end="")
    return 0
