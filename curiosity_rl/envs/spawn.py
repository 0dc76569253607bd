"""The robot's spawn pose at reset (Table 3 plus `env.spawn`), as functions over whole (n, ...) host arrays.

`leg_poses` reads the configured leg poses once. At each reset the env draws the reset envs' spawns with
`draw_spawn` (from its generator, in a fixed order: base xy, yaw, biped flags, joint deviation) and writes
them into its host copy of their qpos with `write_spawn`; the self-collision redraws (`sample_joints` again,
for the crossed envs) and the lowering to `spawn.clearance` (`clearance_lift`) run on the simulation
(envs/base_env.py `_reset_envs`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.math_utils import quat_mul, yaw_quat
from curiosity_rl.envs.randomization import uniform_mean_range
from curiosity_rl.envs.robot_model import RobotModel

REDRAWS = 10  # at most this many redraws of the joints of envs whose spawn pose self-collides
CHECK_HEIGHT = 10.0  # m, base height of the self-collision check: clear of floor, walls and tables
# The biped spawn's base tilt: -90 deg about y, which turns the base x-axis up (w, x, y, z).
PITCH_UP = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])


@dataclass(frozen=True)
class LegPoses:
    """The configured (16,) joint poses (12 leg joints, wheels at 0) and the share of biped spawns. The env
    copies each field onto itself under the same name (`env.default_joint_pos`, ...)."""

    default_joint_pos: np.ndarray    # control.default_joint_pos: the position targets of zero actions
    biped_fraction: float            # spawn.biped_fraction: share of spawns on the hind wheels, in [0, 1]
    quadruped_joint_pos: np.ndarray  # spawn.quadruped_joint_pos: the four-wheel spawn's nominal joints
    biped_joint_pos: np.ndarray      # spawn.biped_joint_pos: the hind-wheel spawn's nominal joints


@dataclass(frozen=True)
class SpawnDraw:
    """The drawn spawns of n reset envs."""

    xy: np.ndarray      # (n, 2) base positions on the floor
    yaw: np.ndarray     # (n,) base yaw angles
    quat: np.ndarray    # (n, 4) base orientations (w first): the yaw, pitched base x-axis up for biped spawns
    pose: np.ndarray    # (n, 16) nominal joint positions (biped or quadruped pose)
    joints: np.ndarray  # (n, 16) joint positions: the nominal pose plus the deviation, clipped to the ranges


def leg_pose(joints: dict, key: str) -> np.ndarray:
    """(16,) joint positions from a YAML map of all 12 leg joints (wheels at 0); `key` names it in errors."""
    missing = sorted(set(C.LEG_JOINTS) - set(joints))
    extra = sorted(set(joints) - set(C.LEG_JOINTS))
    if missing or extra:
        raise ValueError(f"{key}: missing joints {missing}, unknown joints {extra}; "
                         f"expected exactly {list(C.LEG_JOINTS)}")
    return np.array([float(joints[j]) for j in C.LEG_JOINTS] + [0.0] * 4)


def leg_poses(control: dict, spawn: dict) -> LegPoses:
    """The poses of the config's `env.control` and `env.spawn` sections, checked in that order."""
    default = leg_pose(control["default_joint_pos"], "control.default_joint_pos")
    fraction = float(spawn["biped_fraction"])
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"spawn.biped_fraction must lie in [0, 1], got {fraction}")
    return LegPoses(default, fraction, leg_pose(spawn["quadruped_joint_pos"], "spawn.quadruped_joint_pos"),
                    leg_pose(spawn["biped_joint_pos"], "spawn.biped_joint_pos"))


def base_orientation(yaw: np.ndarray, biped: np.ndarray) -> np.ndarray:
    """(n, 4) base quaternions (w first): yaw (n,) about world z, pitched base x-axis up where biped (n,)."""
    q = yaw_quat(yaw)
    return np.where(biped[:, None], quat_mul(q, PITCH_UP[None]), q)


def sample_joints(rng: np.random.Generator, pose: np.ndarray, rand: dict, scale: float,
                  robot: RobotModel) -> np.ndarray:
    """(n, 16) nominal poses plus `scale` times Table 3's joint deviation (`rand`: env.randomization, whose
    joint_deviation gives one (n, 16) draw of `rng`), clipped to the ranges of the robot's limited joints."""
    joints = pose + scale * uniform_mean_range(rng, rand["joint_deviation"], (pose.shape[0], pose.shape[1]))
    low, high = robot.act_range[:, 0], robot.act_range[:, 1]
    return np.where(robot.act_limited, np.clip(joints, low, high), joints)


def draw_spawn(rng: np.random.Generator, rand: dict, n: int, poses: LegPoses, deviation_scale: float,
               robot: RobotModel) -> SpawnDraw:
    """n spawns of Table 3 (`rand`: env.randomization): base xy, yaw, biped flags (spawn.biped_fraction) and
    joint deviation at the curricula's `deviation_scale`, drawn from `rng` in that order."""
    xy = uniform_mean_range(rng, rand["base_xy"], (n, 2))
    yaw = uniform_mean_range(rng, rand["base_yaw"], n)
    biped = rng.random(n) < poses.biped_fraction
    pose = np.where(biped[:, None], poses.biped_joint_pos, poses.quadruped_joint_pos)
    joints = sample_joints(rng, pose, rand, deviation_scale, robot)
    return SpawnDraw(xy, yaw, base_orientation(yaw, biped), pose, joints)


def write_spawn(qpos: np.ndarray, robot: RobotModel, spawn: SpawnDraw) -> None:
    """Write the spawns' base xy, orientation and joints into the (n, nq) host qpos rows, in place (the base
    height is set later: the self-collision check, then the clearance)."""
    qpos[:, robot.base_qadr: robot.base_qadr + 2] = spawn.xy
    qpos[:, robot.base_qadr + 3: robot.base_qadr + 7] = spawn.quat
    qpos[:, robot.act_qadr] = spawn.joints


def clearance_lift(wheel_z, clearance: float, xp):
    """(n,) base height change that puts each env's lowest wheel `clearance` above the floor, from the (n, 4)
    wheel centre heights (arrays of namespace `xp`)."""
    lowest = xp.min(wheel_z, axis=1) - C.WHEEL_RADIUS
    return clearance - lowest
