"""The robot's indices in a compiled scene: joint, body, actuator and sensor addresses, looked up once.

`robot_model(m)` reads them from an MjModel that includes the robot (envs/constants.py names its parts) into a
frozen `RobotModel`, host numpy arrays throughout. The env copies each field onto itself under the same name
(`env.base_qadr`, `env.act_qadr`, `env.wheel_ids`, ...; `sensor_adr` as `env._sensor_adr`), then moves the
step path's index arrays into its array namespace.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C

# The fields that the step path indexes or multiplies with: the env moves them into its array namespace.
STEP_PATH_FIELDS = ("act_qadr", "act_dadr", "wheel_ids", "front_wheel_ids", "front_wheel_qadr", "shoulder_idx",
                    "knee_idx", "cam_local_pos", "cam_local_mat", "collision_sensor_adr", "self_contact_sensor_adr")

@dataclass(frozen=True)
class RobotModel:
    """Indices of the robot in one compiled model (16 actuated joints in ACTUATED_JOINTS order)."""

    act_qadr: np.ndarray        # (16,) qpos addresses of the actuated joints
    act_dadr: np.ndarray        # (16,) qvel addresses of the actuated joints
    act_range: np.ndarray       # (16, 2) joint ranges [low, high]
    act_limited: np.ndarray     # (16,) bool: whether the joint's range is enforced
    base_qadr: np.integer       # qpos address of the base free joint (7: position, quaternion w x y z)
    base_dadr: np.integer       # qvel address of the base free joint (6)
    base_id: int                # body id of the base
    base_mass: float            # kg, the base's mass as compiled (before randomisation)
    wheel_ids: np.ndarray       # (4,) body ids of the wheels, LEGS order
    front_wheel_ids: np.ndarray  # (2,) body ids of the front wheels (LF, RF)
    front_wheel_qadr: np.ndarray  # (2,) qpos addresses of the front wheel joints
    shoulder_idx: np.ndarray    # (4,) HAA columns among the 16 actuated joints
    knee_idx: np.ndarray        # (4,) KFE columns among the 16 actuated joints
    cam_local_pos: np.ndarray   # (3,) camera site position in the base frame
    cam_local_mat: np.ndarray   # (3, 3) camera site orientation in the base frame
    collision_sensor_adr: np.ndarray  # (13,) sensordata addresses of the COLLISION_BODIES contact sensors
    self_contact_sensor_adr: np.ndarray | None  # (13,) of their self-contact sensors; None: model has none
    sensor_adr: dict[str, int]  # every sensor's name -> sensordata address

    def env_attributes(self) -> dict[str, object]:
        """{env attribute name: value} of every field: the field's own name, `sensor_adr` as `_sensor_adr`."""
        names = {"sensor_adr": "_sensor_adr"}
        return {names.get(f.name, f.name): getattr(self, f.name) for f in fields(self)}


def check_actuator_order(m: mujoco.MjModel) -> None:
    """Fail unless the model's actuators drive ACTUATED_JOINTS in that order (the MJCF declares them so)."""
    act_joints = [m.joint(int(m.actuator_trnid[i, 0])).name for i in range(m.nu)]
    if tuple(act_joints) != C.ACTUATED_JOINTS:
        raise RuntimeError(f"actuator order {act_joints} differs from {C.ACTUATED_JOINTS}")


def _joint_field(m: mujoco.MjModel, field: np.ndarray, joints: tuple[str, ...]) -> np.ndarray:
    """(len(joints), ...) rows of a per-joint model array (jnt_qposadr, jnt_range, ...) for named joints."""
    return np.array([field[m.joint(j).id] for j in joints])


def _camera_pose(m: mujoco.MjModel, base_id: int) -> tuple[np.ndarray, np.ndarray]:
    """(3,) position and (3, 3) orientation of the camera site in the base frame; it must sit on the base."""
    cam = m.site(C.CAMERA_SITE)
    if int(cam.bodyid[0]) != base_id:
        raise RuntimeError("the camera site must be on the base")
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.array(cam.quat))
    return np.array(cam.pos), mat.reshape(3, 3)


def _sensor_addresses(m: mujoco.MjModel) -> dict[str, int]:
    """Every sensor's name -> its sensordata address."""
    return {m.sensor(i).name: int(m.sensor_adr[i]) for i in range(m.nsensor)}


def robot_model(m: mujoco.MjModel) -> RobotModel:
    """The robot's indices in `m` (a scene compiled with the robot; see compile_model). The names are looked up
    in a fixed order (joints, base, wheels, camera, sensors), so a model lacking several fails on the first."""
    acts = C.ACTUATED_JOINTS
    act = {"act_qadr": _joint_field(m, m.jnt_qposadr, acts), "act_dadr": _joint_field(m, m.jnt_dofadr, acts),
           "act_range": _joint_field(m, m.jnt_range, acts),
           "act_limited": np.array([bool(m.jnt_limited[m.joint(j).id]) for j in acts])}
    base_joint, base_id = m.joint(C.BASE_FREE_JOINT).id, m.body(C.BASE_BODY).id
    wheel_ids = np.array([m.body(b).id for b in C.WHEEL_BODIES])
    front_wheel_ids = np.array([m.body(b).id for b in C.FRONT_WHEEL_BODIES])
    front_wheel_qadr = _joint_field(m, m.jnt_qposadr, C.FRONT_WHEEL_JOINTS)
    cam_pos, cam_mat = _camera_pose(m, base_id)
    sensor_adr = _sensor_addresses(m)
    collision = np.array([sensor_adr[C.contact_sensor(b)] for b in C.COLLISION_BODIES])
    # The model carries the self-contact sensors exactly when the collision scope needs them (compile_model).
    self_contact = (np.array([sensor_adr[C.self_contact_sensor(b)] for b in C.COLLISION_BODIES])
                    if C.self_contact_sensor(C.BASE_BODY) in sensor_adr else None)
    return RobotModel(
        **act,
        base_qadr=m.jnt_qposadr[base_joint],
        base_dadr=m.jnt_dofadr[base_joint],
        base_id=base_id,
        base_mass=float(m.body_mass[base_id]),
        wheel_ids=wheel_ids,
        front_wheel_ids=front_wheel_ids,
        front_wheel_qadr=front_wheel_qadr,
        shoulder_idx=np.array([acts.index(f"{leg}_HAA") for leg in C.LEGS]),
        knee_idx=np.array([acts.index(f"{leg}_KFE") for leg in C.LEGS]),
        cam_local_pos=cam_pos,
        cam_local_mat=cam_mat,
        collision_sensor_adr=collision,
        self_contact_sensor_adr=self_contact,
        sensor_adr=sensor_adr,
    )
