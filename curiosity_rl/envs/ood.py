"""Out-of-distribution sweeps of the paper's Fig. 9 (`python -m curiosity_rl.evaluate --ood <name>`).

A sweep widens part of a task's randomisation level by level, as dotted config overrides. The robot's pose
sweep applies to every task; a task adds its own in its env class's `ood_sweeps` (the doors' handle height,
the package's positions).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Sweep:
    """One sweep: `overrides(cfg, level)` are the dotted overrides of a level, given the run's resolved config."""

    overrides: Callable[[dict, float], list[str]]
    default_levels: tuple[float, ...]
    xlabel: str  # what a level is, for the plot's x axis


def _pose_overrides(cfg: dict, level: float) -> list[str]:
    rand = cfg["env"]["randomization"]
    (xy_mean, xy_range), (yaw_mean, yaw_range) = rand["base_xy"], rand["base_yaw"]
    return [f"env.randomization.base_xy=[{xy_mean}, {xy_range * level}]",
            f"env.randomization.base_yaw=[{yaw_mean}, {yaw_range * level}]"]


# The initial position and yaw ranges of Table 3 multiplied by the level.
POSE_SWEEP = Sweep(_pose_overrides, (1.0, 2.0, 3.0, 4.0), "multiple of the training range of initial position and yaw")
