"""Recorded stand-ups as spawn states: a reverse curriculum from upright back to the paper's four-wheel spawn.

A demo file (`benchmarks/standup_probe.py --record`) holds scripted stand-ups of the robot, each from a four-wheel
spawn (the paper's, A.1 / Table 3) to the first policy step on which the robot stood (the training metric's
condition). With `env.spawn.standup_demos` set, training resets (train.py turns this on; evaluation and play never
use it) start from a state of a randomly drawn demo, taken from a time window that moves back over learning
iterations `env.spawn.standup_curriculum` = [start, end]:
    iteration <= start   the demo's last state (just stood up, still moving);
    start .. end         a state drawn uniformly from the last p of the demo, p rising linearly from 0 to 1
                         (late, nearly upright states first, then ever earlier ones), or with probability
                         `env.spawn.standup_frontier` the earliest state of that window;
    iteration >= end     the env's own spawn (`spawn.biped_fraction`; 0 is the paper's): not a mixture.
Only the robot's state comes from the demo (base pose and velocity, joint positions and velocities); the scene
(door, package) and the model's randomisation (friction, masses) are drawn as for any reset.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[2]
FORMAT_VERSION = 1


@dataclass
class StandUpDemos:
    """Per demo i, states 0..length[i] (inclusive) of a scripted stand-up; the robot stood on the last."""

    qpos: np.ndarray    # (M, T, 7 + nact): base free joint, then the actuated joints, in
                        # constants.ACTUATED_JOINTS order
    qvel: np.ndarray    # (M, T, 6 + nact)
    length: np.ndarray  # (M,) index of each demo's last (stood-up) state
    step_dt: float      # s between states: the policy step of the env that recorded them

    def __post_init__(self):
        m, t = self.length.shape[0], self.qpos.shape[1]
        if self.qpos.shape[:2] != (m, t) or self.qvel.shape[:2] != (m, t):
            raise ValueError(f"stand-up demos: qpos {self.qpos.shape}, qvel {self.qvel.shape} and length "
                             f"{self.length.shape} disagree on the number of demos or states")
        if m == 0:
            raise ValueError("stand-up demos: the file holds no demo")
        if (self.length < 0).any() or (self.length >= t).any():
            raise ValueError(f"stand-up demos: lengths must lie in [0, {t - 1}]")

    def save(self, path: str | Path) -> None:
        np.savez_compressed(path, version=FORMAT_VERSION, qpos=self.qpos.astype(np.float32),
                            qvel=self.qvel.astype(np.float32), length=self.length.astype(np.int32),
                            step_dt=float(self.step_dt))

    @classmethod
    def load(cls, path: str | Path) -> "StandUpDemos":
        """Read a demo file; a relative path not found from the working directory is taken from the repository."""
        path = resolve_path(path)
        with np.load(path) as data:
            version = int(data["version"]) if "version" in data else None
            if version != FORMAT_VERSION:
                raise ValueError(f"{path}: stand-up demo format {version}, expected {FORMAT_VERSION}")
            return cls(qpos=data["qpos"].astype(np.float64), qvel=data["qvel"].astype(np.float64),
                       length=data["length"].astype(int), step_dt=float(data["step_dt"]))

    def check_env(self, num_qpos: int, num_qvel: int, step_dt: float, source: str) -> None:
        """Raise unless the demos fit a robot of these sizes stepped at this policy rate."""
        if self.qpos.shape[2] != num_qpos or self.qvel.shape[2] != num_qvel:
            raise ValueError(f"{source}: the demos hold {self.qpos.shape[2]} positions and {self.qvel.shape[2]} "
                             f"velocities per state, the robot has {num_qpos} and {num_qvel}")
        if abs(self.step_dt - step_dt) > 1e-9:
            raise ValueError(f"{source}: the demos were recorded at a policy step of {self.step_dt} s, the env "
                             f"steps {step_dt} s (env.sim.timestep x env.sim.decimation)")

    def sample(self, rng: np.random.Generator, n: int, progress: float, exact: bool = False,
               frontier: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(n, 7 + nact) positions and (n, 6 + nact) velocities: random demos, each at a time drawn uniformly from
        its last `progress` fraction (0: the stood-up state only, 1: the whole demo), or with probability
        `frontier` at the start of that fraction; with `exact`, always at its start (1: the spawn, 0: the
        stood-up state)."""
        demo = rng.integers(0, self.length.shape[0], n)
        length = self.length[demo]
        earliest = np.round((1.0 - float(np.clip(progress, 0.0, 1.0))) * length).astype(int)
        uniform = earliest + np.floor(rng.random(n) * (length - earliest + 1)).astype(int)
        at_frontier = np.full(n, True) if exact else rng.random(n) < frontier
        step = np.minimum(np.where(at_frontier, earliest, uniform), length)
        qpos = self.qpos[demo, step].copy()
        qpos[:, 3:7] /= np.linalg.norm(qpos[:, 3:7], axis=1, keepdims=True)  # stored in float32
        return qpos, self.qvel[demo, step].copy()


def curriculum_progress(iteration: int, start: int, end: int) -> float:
    """Fraction of the way from `start` to `end` (clipped to [0, 1]); 1 from `end` on."""
    if iteration >= end:
        return 1.0
    if iteration <= start:
        return 0.0
    return (iteration - start) / (end - start)


def ramps_progress(iteration: int, windows: tuple[tuple[int, int], ...]) -> float:
    """A schedule of ramps, each from 0 to 1 over its (start, end) window: the progress of the last window
    that has started (the first before any has), so the factor drops to 0 at each later window's start."""
    started = [w for w in windows if w[0] <= iteration]
    return curriculum_progress(iteration, *(started[-1] if started else windows[0]))


def resolve_path(path: str | Path) -> Path:
    path = Path(path)
    if not path.is_absolute() and not path.exists() and (REPO_ROOT / path).exists():
        path = REPO_ROOT / path
    if not path.exists():
        raise FileNotFoundError(f"env.spawn.standup_demos: no file {path} (record one with "
                                "benchmarks/standup_probe.py --record)")
    return path
