"""YAML experiments: loading with `extends`, strict overlays and dotted `key=value` overrides.

A task file names the file it extends; every file that overlays another may only set keys that already
exist in it, so a misspelt key is an error that names the key and the file instead of a silent no-op.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

EXPERIMENTS_DIR = Path(__file__).resolve().parents[1] / "experiments"


class ConfigError(ValueError):
    """A configuration file or override is malformed or names an unknown key."""


def _read_yaml(path: Path) -> dict:
    if not path.is_file():
        raise ConfigError(f"config file not found: {path}")
    with path.open() as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return data


def strict_merge(base: dict, overlay: dict, source: str, prefix: str = "") -> dict:
    """Return a deep copy of `base` with `overlay` written over it.

    Raises:
        ConfigError: if `overlay` names a key that `base` lacks, or replaces a section by a scalar.
    """
    merged = copy.deepcopy(base)
    for key, value in overlay.items():
        dotted = f"{prefix}{key}"
        if key not in merged:
            known = ", ".join(sorted(map(str, merged))) or "(none)"
            raise ConfigError(f"{source}: unknown key '{dotted}'; keys accepted here: {known}")
        if isinstance(merged[key], dict):
            if not isinstance(value, dict):
                raise ConfigError(f"{source}: '{dotted}' is a section, got {value!r}")
            merged[key] = strict_merge(merged[key], value, source, dotted + ".")
        else:
            merged[key] = checked_value(merged[key], value, source, dotted)
    return merged


def _kind(value: Any) -> str:
    """The type class a config value belongs to: numbers of either type are one class in lists."""
    if isinstance(value, bool):
        return "a boolean (true/false)"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a section"
    return type(value).__name__


def checked_value(old: Any, new: Any, source: str, key: str) -> Any:
    """`new` in place of `old`, if it has old's type: a float key takes an integer (and a YAML 1.1 string such
    as '1e-3', which PyYAML does not read as a number); a key whose default is null takes anything.

    Raises:
        ConfigError: naming the key, the value, and the type expected.
    """
    if old is None:
        return copy.deepcopy(new)
    expected, got = _kind(old), _kind(new)
    if isinstance(old, float) and not isinstance(new, bool):
        if isinstance(new, (int, float)):
            return float(new)
        if isinstance(new, str):
            try:
                return float(new)
            except ValueError:
                pass
    elif isinstance(old, list) and isinstance(new, list):
        if old and all(_kind(v) == _kind(old[0]) or _number(v) and _number(old[0]) for v in old):
            for i, item in enumerate(new):
                if not (_kind(item) == _kind(old[0]) or _number(item) and _number(old[0])):
                    raise ConfigError(f"{source}: '{key}[{i}]' expects {_kind(old[0])} like the default {old!r}, "
                                      f"got {item!r} ({_kind(item)})")
        return copy.deepcopy(new)
    elif expected == got:
        return copy.deepcopy(new)
    raise ConfigError(f"{source}: '{key}' expects {expected} (default {old!r}), got {new!r} ({got})")


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def load_file(path: str | Path) -> dict:
    """Load one experiment file, resolving its `extends` chain (relative to the file)."""
    path = Path(path)
    data = _read_yaml(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    return strict_merge(load_file(path.parent / parent), data, str(path))


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split 'a.b.c=value' into (['a', 'b', 'c'], value) with the value parsed as YAML."""
    if "=" not in text:
        raise ConfigError(f"override {text!r} must look like key.subkey=value")
    key, raw = text.split("=", 1)
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"override {text!r} has an empty key part")
    return key.split("."), yaml.safe_load(raw)


def apply_overrides(cfg: dict, overrides: list[str]) -> dict:
    """Apply dotted overrides strictly; returns a new dict."""
    for text in overrides:
        keys, value = parse_override(text)
        nested: Any = value
        for key in reversed(keys):
            nested = {key: nested}
        cfg = strict_merge(cfg, nested, f"override {text!r}")
    return cfg


def task_file(task: str) -> Path:
    return EXPERIMENTS_DIR / f"{task}.yaml"


def load_task_config(task: str, overlays: list[str | Path] = (), overrides: list[str] = ()) -> dict:
    """The resolved config of a task: its YAML, then overlay files, then dotted overrides."""
    cfg = load_file(task_file(task))
    for overlay in overlays:
        overlay = Path(overlay)
        if not overlay.is_absolute() and not overlay.exists():
            overlay = EXPERIMENTS_DIR / overlay
        cfg = strict_merge(cfg, _read_yaml(overlay), str(overlay))
    return apply_overrides(cfg, list(overrides))


# Keys added after runs were saved whose default today differs from the behaviour of those runs: a saved
# config without the key gets the old value here, so that resuming, playing or evaluating an old run keeps
# its world (other new keys' defaults already keep the earlier behaviour).
LEGACY_VALUES: dict[tuple[str, ...], Any] = {
    ("env", "task", "door", "handle_standoff"): 0.035,  # issue 11 moved the lever to 0.06 m
}


def fill_legacy_values(saved: dict) -> list[str]:
    """Insert LEGACY_VALUES into a saved run config that predates them; returns the dotted keys filled."""
    filled = []
    for path, value in LEGACY_VALUES.items():
        section = saved
        for key in path[:-1]:
            if not isinstance(section.get(key), dict):
                break
            section = section[key]
        else:
            if path[-1] not in section:
                section[path[-1]] = copy.deepcopy(value)
                filled.append(".".join(path))
    return filled
