"""What the exploration snapshots of a task hold and how its maps are drawn (curiosity_rl/exploration.py).

A task's `ExplorationSpec` names each dimension of its curiosity state (the `rnd_state` observation group,
in order) and of its context: quantities of the task's state that are not in the curiosity state but
show what the robot did with the object (the package's displacement towards the bin, its height). Every
dimension has a unit and a plotting range; `pairs` are the default 2-D maps. A task without a spec of its
own gets numbered dimensions (`numbered_spec`), so its snapshots are still logged and drawn.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Dim:
    """One dimension of the snapshots: its name, unit and plotting range [lo, hi]."""

    name: str
    unit: str
    lo: float
    hi: float

    def label(self) -> str:
        return f"{self.name} [{self.unit}]" if self.unit else self.name


@dataclass(frozen=True)
class ExplorationSpec:
    state: tuple[Dim, ...]                 # the curiosity state, in rnd_state's order
    context: tuple[Dim, ...] = ()          # extra task quantities, from the env's exploration_context()
    pairs: tuple[tuple[str, str], ...] = field(default=())  # default maps: (x dim, y dim) by name

    @property
    def dims(self) -> tuple[Dim, ...]:
        """Every dimension a snapshot row holds: the curiosity state, then the context."""
        return self.state + self.context

    def dim(self, name: str) -> Dim:
        for d in self.dims:
            if d.name == name:
                return d
        raise KeyError(f"no dimension {name!r}; known: {[d.name for d in self.dims]}")


def door_spec(hinge_max: float, handle_max: float, distance_clip: float) -> ExplorationSpec:
    """Doors (paper 3.3): [q_hinge, q_handle, q_hinge_dot, q_handle_dot, min(|r_CH|, clip)]."""
    state = (Dim("hinge angle", "rad", 0.0, hinge_max), Dim("handle angle", "rad", 0.0, handle_max),
             Dim("hinge velocity", "rad/s", -3.0, 3.0), Dim("handle velocity", "rad/s", -6.0, 6.0),
             Dim("camera-handle distance", "m", 0.0, distance_clip))
    return ExplorationSpec(state, pairs=(("hinge angle", "handle angle"), ("hinge angle", "hinge velocity"),
                                         ("hinge angle", "camera-handle distance")))


def package_spec(start_to_bin: float, distance_clip: float) -> ExplorationSpec:
    """Package (paper 3.4): [package velocity xyz, min(d_PB, clip), min(d_CP, clip)], plus the package's
    displacement from its start towards the bin (horizontal) and its height as context."""
    state = (Dim("package velocity x", "m/s", -2.0, 2.0), Dim("package velocity y", "m/s", -2.0, 2.0),
             Dim("package velocity z", "m/s", -2.0, 2.0), Dim("package-bin distance", "m", 0.0, distance_clip),
             Dim("camera-package distance", "m", 0.0, distance_clip))
    context = (Dim("package displacement towards the bin", "m", -0.3, start_to_bin + 0.3),
               Dim("package height", "m", 0.0, 1.4))
    return ExplorationSpec(state, context, pairs=(
        ("package displacement towards the bin", "package height"),
        ("package-bin distance", "camera-package distance"),
        ("package-bin distance", "package velocity z")))


def numbered_spec(width: int, lo: float = -2.0, hi: float = 2.0) -> ExplorationSpec:
    """A task without a spec: dimensions named `rnd_state[i]`, the first two as the map."""
    state = tuple(Dim(f"rnd_state[{i}]", "", lo, hi) for i in range(width))
    pairs = ((state[0].name, state[1].name),) if width >= 2 else ()
    return ExplorationSpec(state, pairs=pairs)
