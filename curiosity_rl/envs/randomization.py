"""Domain randomisation of Table 3: every property is drawn from U(mean - range/2, mean + range/2)."""

from __future__ import annotations

import numpy as np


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
