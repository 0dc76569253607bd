"""Observation pieces of Table 2 and the field-of-view simulation of A.1 / Fig. 7."""

from __future__ import annotations

import numpy as np

from curiosity_rl.envs.math_utils import rotate_inverse

# Policy observation layout shared by all tasks (Table 2, robot-related): name -> width.
ROBOT_OBS_LAYOUT = (
    ("lin_vel", 3),
    ("ang_vel", 3),
    ("gravity", 3),
    ("joint_pos", 12),
    ("hooks", 4),
    ("joint_vel", 16),
    ("action", 16),
)
ROBOT_OBS_DIM = sum(width for _, width in ROBOT_OBS_LAYOUT)  # 57


def noise_scale_vector(layout, noise_cfg: dict) -> np.ndarray:
    """Per-dimension uniform-noise half-widths for an observation layout [(noise key, width), ...]."""
    return np.concatenate([np.full(width, float(noise_cfg[key])) for key, width in layout])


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
    dist = np.linalg.norm(rel_cam, axis=-1)
    return -rel_cam[:, 2] > dist * np.cos(half_angle_rad)


def wheel_angle_features(wheel_angles: np.ndarray) -> np.ndarray:
    """Hook directions: (N, 2) front-wheel angles -> (N, 4) [sin LF, cos LF, sin RF, cos RF]."""
    return np.stack([np.sin(wheel_angles[:, 0]), np.cos(wheel_angles[:, 0]),
                     np.sin(wheel_angles[:, 1]), np.cos(wheel_angles[:, 1])], axis=-1)
