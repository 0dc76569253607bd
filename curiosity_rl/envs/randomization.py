"""Domain randomisation of Table 3: every property is drawn from U(mean - range/2, mean + range/2).

The robot's entries of `env.randomization` are ROBOT_RANDOMIZATION; a task adds its own (its env class's
`randomization_keys`), and `check_randomization` holds the section to exactly those.
"""

from __future__ import annotations

import numpy as np

# The robot's Table 3 entries, shared by every task: name -> vector length (None: a scalar [mean, range]).
ROBOT_RANDOMIZATION: dict[str, int | None] = {
    "friction": None, "base_xy": None, "base_yaw": None, "joint_deviation": None, "added_base_mass": None,
}


def uniform_mean_range(rng: np.random.Generator, mean_range, size) -> np.ndarray:
    """Draw from U(mean - range/2, mean + range/2).

    Args:
        rng: the env's generator.
        mean_range: [mean, range] with scalars, or with equal-length lists for a vector property.
        size: the leading shape, e.g. (n,) for n envs.

    Returns:
        An array of shape size (scalar property) or size + (len(mean),) (vector property).
    """
    mean, width = (np.asarray(v, dtype=float) for v in mean_range)
    if mean.shape != width.shape:
        raise ValueError(f"mean and range must have the same shape, got {mean_range!r}")
    if np.any(width < 0):
        raise ValueError(f"range must be >= 0, got {mean_range!r}")
    size = tuple(np.atleast_1d(size)) + mean.shape
    return rng.uniform(mean - width / 2, mean + width / 2, size=size)


def check_mean_range(name: str, value, vector_len: int | None = None) -> None:
    """Fail early with the property's name when a YAML randomisation entry is malformed."""
    try:
        mean, width = (np.asarray(v, dtype=float) for v in value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"randomization.{name} must be [mean, range], got {value!r}") from err
    expected = () if vector_len is None else (vector_len,)
    if mean.shape != expected or width.shape != expected:
        raise ValueError(f"randomization.{name}: mean and range must have shape {expected}, got {value!r}")
    if np.any(width < 0):
        raise ValueError(f"randomization.{name}: range must be >= 0, got {value!r}")


def check_randomization(rand: dict, keys: dict[str, int | None], task: str) -> None:
    """Check a task's `env.randomization` section: exactly `keys` (name -> vector length or None), each a
    well-formed [mean, range]."""
    unknown, missing = sorted(set(rand) - set(keys)), sorted(set(keys) - set(rand))
    if unknown or missing:
        raise ValueError(f"randomization of the {task} task: unknown entries {unknown}, missing entries "
                         f"{missing}; its entries are {sorted(keys)}")
    for name, vector_len in keys.items():
        check_mean_range(name, rand[name], vector_len=vector_len)
