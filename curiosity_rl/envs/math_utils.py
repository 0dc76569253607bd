"""Batched rotation helpers on arrays of any array-API namespace (MuJoCo's quaternion order: w, x, y, z)."""

from __future__ import annotations

import numpy as np
from array_api_compat import device

from curiosity_rl.envs.xp import namespace


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions.

    Args:
        q: (N, 4) quaternions, w first.

    Returns:
        (N, 3, 3) matrices R with world_vector = R @ body_vector.
    """
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = namespace(q).empty((q.shape[0], 3, 3), dtype=q.dtype, device=device(q))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - w * z)
    r[:, 0, 2] = 2 * (x * z + w * y)
    r[:, 1, 0] = 2 * (x * y + w * z)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - w * x)
    r[:, 2, 0] = 2 * (x * z - w * y)
    r[:, 2, 1] = 2 * (y * z + w * x)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def yaw_quat(yaw: np.ndarray) -> np.ndarray:
    """(N,) yaw angles -> (N, 4) quaternions about world z."""
    return np.stack([np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)], axis=-1)


def rotate_inverse(mat: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Express world vectors in a frame: (N, 3, 3) frames, (N, 3) vectors -> (N, 3) R^T v."""
    return namespace(mat).einsum("nji,nj->ni", mat, vec)


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a * b of (N, 4) quaternions (w first): rotate by b, then by a."""
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)
