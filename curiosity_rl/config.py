"""YAML experiments: loading with `extends`, strict overlays and dotted `key=value` overrides.

A task file names the file it extends; every file that overlays another may only set keys that already
exist in it, so a misspelt key is an error that names the key and the file instead of a silent no-op. The
one exception is the `extends` chain: there a file may add keys to the sections of TASK_EXTENSIBLE_SECTIONS,
where a task declares its own settings (its `task` section, randomisation, reward weights and terminations).
"""

from __future__ import annotations

import copy
import functools
import math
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


# Sections in which a file of an `extends` chain may add keys: where a task file (door.yaml, package.yaml, ...)
# declares the settings of its task beside the robot's of common.yaml. Overlays (--overlay, experiments/
# ablations, rewards, profiles) and dotted overrides stay strict everywhere; the env checks what a task adds
# to `randomization` and `rewards.weights` against the task's own keys.
TASK_EXTENSIBLE_SECTIONS = (
    "env.task",               # the task's own section, e.g. env.task.door
    "env.randomization",      # the task's Table 3 entries
    "env.rewards",            # parameters of the task's reward terms, e.g. dense_hinge_clip
    "env.rewards.weights",    # the task's reward terms
    "env.terminations",       # switches of the task's terminations, e.g. package_unsupported
    "env.noise",              # noise keys of the task's observation terms
)


# The open sections that only a task's `extends` file can widen and that no env check covers otherwise
# (randomisation and reward weights are checked against the env's randomization_keys and reward_terms).
_TASK_KEYED_SECTIONS = ("task", "rewards", "terminations", "noise")


@functools.lru_cache(maxsize=1)
def _robot_env_defaults() -> dict:
    return load_file(EXPERIMENTS_DIR / "common.yaml")["env"]


def check_task_sections(env_cfg: dict, task_keys: dict[str, tuple[str, ...]], task_name: str) -> None:
    """Hold env.task, env.rewards, env.terminations and env.noise to common.yaml's keys plus the ones the task
    declares (its env class's `task_config_keys`), so that a key misspelt in a task file is an error too.

    Raises:
        ConfigError: naming the section, the unknown or missing keys and the accepted ones.
    """
    robot = _robot_env_defaults()
    for section in _TASK_KEYED_SECTIONS:
        accepted = set(robot[section]) | set(task_keys.get(section, ()))
        given = set(env_cfg[section])
        unknown, missing = sorted(given - accepted), sorted(accepted - given)
        if unknown or missing:
            what = "; ".join(part for part in (unknown and f"unknown keys {unknown}",
                                               missing and f"missing keys {missing}") if part)
            raise ConfigError(f"env.{section} of the {task_name} task: {what}; keys accepted: {sorted(accepted)}")


def strict_merge(base: dict, overlay: dict, source: str, prefix: str = "",
                 open_sections: tuple[str, ...] = ()) -> dict:
    """Return a deep copy of `base` with `overlay` written over it.

    Args:
        open_sections: dotted sections in which `overlay` may add keys that `base` lacks (the `extends`
            chain passes TASK_EXTENSIBLE_SECTIONS); everywhere else an unknown key is an error.

    Raises:
        ConfigError: if `overlay` names a key that `base` lacks, or replaces a section by a scalar.
    """
    merged = copy.deepcopy(base)
    for key, value in overlay.items():
        dotted = f"{prefix}{key}"
        if key not in merged:
            if prefix[:-1] in open_sections:
                merged[key] = copy.deepcopy(value)
                continue
            known = ", ".join(sorted(map(str, merged))) or "(none)"
            raise ConfigError(f"{source}: unknown key '{dotted}'; keys accepted here: {known}")
        if isinstance(merged[key], dict):
            if not isinstance(value, dict):
                raise ConfigError(f"{source}: '{dotted}' is a section, got {value!r}")
            merged[key] = strict_merge(merged[key], value, source, dotted + ".", open_sections)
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


# Keys that take one [start, end] window of iterations or a list of such windows, so an overlay may replace a
# list of numbers by a list of lists (their values are checked where they are used).
WINDOW_LIST_KEYS = {"env.spawn.joint_deviation_curriculum"}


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
        value = None
        if isinstance(new, (int, float)):
            value = float(new)
        elif isinstance(new, str):
            try:
                value = float(new)
            except ValueError:
                pass
        if value is not None:
            if not math.isfinite(value):  # a NaN weight would only surface later as rsl_rl's NaN-reward abort
                raise ConfigError(f"{source}: '{key}' expects a finite number (default {old!r}), got {new!r}; "
                                  f"accepted: finite numbers (not NaN or infinity)")
            return value
    elif isinstance(old, list) and isinstance(new, list):
        if key in WINDOW_LIST_KEYS:  # one [start, end] or a list of them: the env checks which and names both
            return copy.deepcopy(new)
        if old and all(_kind(v) == _kind(old[0]) or _number(v) and _number(old[0]) for v in old):
            for i, item in enumerate(new):
                if _number(item) and not math.isfinite(item):
                    raise ConfigError(f"{source}: '{key}[{i}]' expects a finite number, got {item!r}; "
                                      f"accepted: finite numbers (not NaN or infinity)")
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
    """Load one experiment file, resolving its `extends` chain (relative to the file): each file may set the
    keys of the file it extends, and add keys in TASK_EXTENSIBLE_SECTIONS."""
    path = Path(path)
    data = _read_yaml(path)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    return strict_merge(load_file(path.parent / parent), data, str(path), open_sections=TASK_EXTENSIBLE_SECTIONS)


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
    ("env", "task", "door", "handle_standoff"): 0.035,  # the pull-door work moved the lever to 0.06 m
}


def _parent(cfg: dict, path: tuple[str, ...]) -> dict | None:
    """The section that holds `path`'s last key, or None when a section on the way is missing."""
    section = cfg
    for key in path[:-1]:
        section = section.get(key)
        if not isinstance(section, dict):
            return None
    return section


def fill_legacy_values(saved: dict) -> list[str]:
    """Insert LEGACY_VALUES into a saved run config that predates them; returns the dotted keys filled."""
    filled = []
    for path, value in LEGACY_VALUES.items():
        section = _parent(saved, path)
        if section is not None and path[-1] not in section:
            section[path[-1]] = copy.deepcopy(value)
            filled.append(".".join(path))
    return filled


# Settings that common.yaml held for every task until the task registry moved them into the task that reads them
# (door.yaml, package.yaml), with their common.yaml default then. A run saved before carries the other
# task's too (a door run: env.task.package, randomization.package_mass, weights.package_delivered: 0.0).
MOVED_TO_TASK_FILES: dict[tuple[str, ...], Any] = {
    ("env", "task", "door"): {"opens": "push", "hooks": False, "success_range": [1.5, 2.1],
                              "unlock_threshold": 0.45, "handle_standoff": 0.06},
    ("env", "task", "package"): {"bin_height": 1.0, "near_bin_margin": 0.3},
    ("env", "randomization", "package_mass"): [1.375, 1.0],
    ("env", "randomization", "door_tau_const"): [[10.0, 0.0], [10.0, 0.0]],
    ("env", "randomization", "door_stiffness"): [[0.0, 5.0], [0.0, 5.0]],
    ("env", "randomization", "door_damping"): [[25.0, 1.0], [25.0, 1.0]],
    ("env", "randomization", "handle_height"): [1.0, 0.0],
    ("env", "randomization", "package_xy"): [0.0, 0.0],
    ("env", "randomization", "bin_xy"): [0.0, 0.0],
    ("env", "terminations", "package_unsupported"): True,
    ("env", "rewards", "dense_hinge_clip"): 1.8,
    **{("env", "rewards", "weights", term): 0.0 for term in (
        "door_opened", "package_delivered", "table_contact_force", "package_velocity", "dense_wheel_handle",
        "dense_handle_angle", "dense_hinge_angle", "dense_right_wheel_package", "dense_left_wheel_package",
        "dense_package_bin")},
}


def _holds_default(value: Any, default: Any) -> bool:
    """Whether a saved value is the old default; a saved section may lack keys added after it was saved."""
    if isinstance(value, dict) and isinstance(default, dict):
        return all(key in default and _holds_default(item, default[key]) for key, item in value.items())
    return value == default


def drop_moved_keys(saved: dict, defaults: dict, source: str) -> list[str]:
    """Remove from a saved run config the MOVED_TO_TASK_FILES keys that its task's current `defaults` lack
    (another task's settings); returns the dotted keys dropped.

    Raises:
        ConfigError: naming the key, when its saved value is not the old default: the run used a setting
            that its task no longer has, so it cannot be rebuilt as it ran.
    """
    dropped = []
    for path, old_default in MOVED_TO_TASK_FILES.items():
        section, current = _parent(saved, path), _parent(defaults, path)
        if section is None or path[-1] not in section or (current is not None and path[-1] in current):
            continue
        dotted = ".".join(path)
        if not _holds_default(section[path[-1]], old_default):
            raise ConfigError(f"{source}: '{dotted}' = {section[path[-1]]!r} is not a setting of this run's task "
                              f"(it moved to another task's file; this run could only drop it at its old "
                              f"default {old_default!r})")
        del section[path[-1]]
        dropped.append(dotted)
    return dropped
