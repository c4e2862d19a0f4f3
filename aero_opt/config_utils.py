"""Reading YAML settings into frozen dataclasses with clear errors (unknown keys, wrong types)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import yaml

from aero_opt.errors import ConfigError


def is_number(v) -> bool:
    """True for a YAML number (int or float), false for booleans (which Python counts as ints) and the rest."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


class YamlConfig:
    """Mixin for config dataclasses: ``from_yaml(path)`` reads the file and hands it to ``from_dict``."""

    @classmethod
    def from_yaml(cls, path: str | Path):
        return cls.from_dict(read_yaml_mapping(path), source=str(path))


def read_yaml_mapping(path: str | Path) -> dict:
    """The top-level mapping of a YAML file; a missing file, bad YAML or a non-mapping is a ConfigError."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder, expected a YAML file") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from None
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: expected a mapping of settings (got {type(raw).__name__})")
    return raw


def dataclass_from_mapping(cls, raw: dict, source: str, allow_zero: tuple[str, ...] = (),
                           positive: tuple[str, ...] = ()):  # fmt: skip
    """Build dataclass ``cls`` from ``raw``, typed by the fields' defaults.

    Unknown keys are rejected; ints must be positive (non-negative for ``allow_zero``),
    floats non-negative (positive for ``positive``), bools true/false, strings strings; other
    defaults (dicts, tuples) are checked by the class itself.
    """
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(raw) - set(fields))
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {unknown}; expected some of {sorted(fields)}")
    values = {}
    for key, val in raw.items():
        f = fields[key]
        default = f.default if f.default is not dataclasses.MISSING else None
        if isinstance(default, bool):
            if not isinstance(val, bool):
                raise ConfigError(f"{source}: expected true/false for {key} (got {val!r})")
        elif isinstance(default, int):
            low = 0 if key in allow_zero else 1
            if not isinstance(val, int) or isinstance(val, bool) or val < low:
                what = "non-negative" if low == 0 else "positive"
                raise ConfigError(f"{source}: expected a {what} integer for {key} (got {val!r})")
        elif isinstance(default, float):
            if not is_number(val) or val < 0 or (key in positive and val == 0):
                what = "positive" if key in positive else "non-negative"
                raise ConfigError(f"{source}: expected a {what} number for {key} (got {val!r})")
            val = float(val)
        elif isinstance(default, str) and not isinstance(val, str):
            raise ConfigError(f"{source}: expected a string for {key} (got {val!r})")
        values[key] = val
    return cls(**values)
