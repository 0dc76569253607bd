"""Observation terms of Table 2 (a table like the rewards') and the field-of-view simulation of A.1 / Fig. 7."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.math_utils import rotate_inverse
from curiosity_rl.envs.xp import namespace


@dataclass(frozen=True)
class Frames:
    """Base and camera frames of every env at the current state, shared by the observation terms."""
    base_pos: np.ndarray  # (N, 3)
    base_mat: np.ndarray  # (N, 3, 3)
    cam_pos: np.ndarray   # (N, 3)
    cam_mat: np.ndarray   # (N, 3, 3)


@dataclass(frozen=True)
class ObsTerm:
    """One piece of the observations (Table 2), like a reward term of Table 1.

    group "policy": in the policy observation (with noise and, for `fov` terms, the FOV mask) and, clean, in
    the critic's; group "critic": privileged, in the critic's only, after all policy terms. Terms are
    concatenated in table order: the robot's (ROBOT_OBS_TERMS), then the task's (its `obs_terms`).
    """
    name: str
    fn: Callable[[Any, Frames], np.ndarray]  # (env, frames) -> (N, width)
    width: int
    noise: str | None = None  # key of env.noise with the half-width of its uniform noise
    fov: bool = False         # a camera-frame point zeroed when outside the FOV (observations.fov_enabled)
    group: str = "policy"

    def __post_init__(self):
        if self.group not in ("policy", "critic"):
            raise ValueError(f"observation term {self.name}: group must be 'policy' or 'critic', got {self.group!r}")
        if self.group == "policy" and self.noise is None:
            raise ValueError(f"observation term {self.name}: a policy term names its noise key")


def _lin_vel(env, f: Frames) -> np.ndarray:
    return env.xp.einsum("nji,nj->ni", f.base_mat, env.qvel[:, env.base_dadr: env.base_dadr + 3])


def _ang_vel(env, f: Frames) -> np.ndarray:
    return env.qvel[:, env.base_dadr + 3: env.base_dadr + 6]  # a free joint's angular velocity is local


def _gravity(env, f: Frames) -> np.ndarray:
    return -f.base_mat[:, 2, :]  # world -z in the base frame


def _leg_joint_pos(env, f: Frames) -> np.ndarray:
    return env.qpos[:, env.act_qadr[: C.NUM_LEG_JOINTS]] - env.default_joint_pos[: C.NUM_LEG_JOINTS]


def _hooks(env, f: Frames) -> np.ndarray:
    return wheel_angle_features(env.qpos[:, env.front_wheel_qadr])


def _joint_vel(env, f: Frames) -> np.ndarray:
    return env.qvel[:, env.act_dadr]


def _previous_action(env, f: Frames) -> np.ndarray:
    return env.actions


# Robot-related observations of Table 2, shared by all tasks, in the policy's input order.
ROBOT_OBS_TERMS = (
    ObsTerm("lin_vel", _lin_vel, 3, "lin_vel"),
    ObsTerm("ang_vel", _ang_vel, 3, "ang_vel"),
    ObsTerm("gravity", _gravity, 3, "gravity"),
    ObsTerm("joint_pos", _leg_joint_pos, 12, "joint_pos"),
    ObsTerm("hooks", _hooks, 4, "hooks"),
    ObsTerm("joint_vel", _joint_vel, 16, "joint_vel"),
    ObsTerm("action", _previous_action, 16, "action"),
)
ROBOT_OBS_DIM = sum(t.width for t in ROBOT_OBS_TERMS)  # 57


def camera_point(name: str, world_point: Callable[[Any], np.ndarray], fov: bool) -> ObsTerm:
    """A task point (handle, package, ...) observed in the camera frame, with the object-position noise."""
    def fn(env, f: Frames) -> np.ndarray:
        return in_camera_frame(f.cam_pos, f.cam_mat, world_point(env))
    return ObsTerm(name, fn, 3, "object_pos", fov=fov)


def noise_scale_vector(terms, noise_cfg: dict) -> np.ndarray:
    """Per-dimension uniform-noise half-widths of observation terms, in order."""
    return np.concatenate([np.full(t.width, float(noise_cfg[t.noise])) for t in terms])


def in_camera_frame(cam_pos: np.ndarray, cam_mat: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World points relative to the camera, in the camera frame (x right, y up, z backwards, as MuJoCo).

    Args:
        cam_pos: (N, 3) camera positions.
        cam_mat: (N, 3, 3) camera orientations.
        points: (N, 3) world points.

    Returns:
        (N, 3) camera-frame positions.
    """
    return rotate_inverse(cam_mat, points - cam_pos)


def in_fov(rel_cam: np.ndarray, half_angle_rad: float) -> np.ndarray:
    """Whether camera-frame points lie inside the FOV cone around the viewing axis (-z).

    Args:
        rel_cam: (N, 3) points in the camera frame.
        half_angle_rad: half-angle of the cone.

    Returns:
        (N,) bool.
    """
    dist = namespace(rel_cam).linalg.vector_norm(rel_cam, axis=-1)
    return -rel_cam[:, 2] > dist * np.cos(half_angle_rad)


def wheel_angle_features(wheel_angles: np.ndarray) -> np.ndarray:
    """Hook directions: (N, 2) front-wheel angles -> (N, 4) [sin LF, cos LF, sin RF, cos RF]."""
    xp = namespace(wheel_angles)
    return xp.stack([xp.sin(wheel_angles[:, 0]), xp.cos(wheel_angles[:, 0]),
                     xp.sin(wheel_angles[:, 1]), xp.cos(wheel_angles[:, 1])], axis=-1)
