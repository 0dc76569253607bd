"""Joint-level control: PD position targets on the legs, velocity targets on the wheels.

Two actuator models, chosen by `control.actuator` in the YAML:

- "native": MuJoCo position actuators (kp, kd) on the legs and velocity actuators (kd) on the wheels,
  with the continuous torque limits as force ranges. MuJoCo integrates the gains implicitly and the env
  steps all substeps of a policy step in one batch call: the fast default.
- "dc_motor": the torque of a DC motor's torque-speed line (as Isaac Lab's DCMotor model of ANYdrive),
  computed in the env's array namespace at every physics substep: at joint speed w the torque available in the
  direction of motion falls linearly from the saturation torque at w = 0 to zero at the no-load speed, and is capped by
  the continuous limit. This enforces the 7.5 rad/s leg speed limit, at ~10% of the throughput.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import mujoco
import numpy as np

from curiosity_rl.envs.xp import namespace

ACTUATOR_MODELS = ("native", "dc_motor")


@dataclass(frozen=True)
class MotorParams:
    """Per-actuator gains and limits, (16,) arrays in actuator order (12 legs, then 4 wheels)."""

    kp: np.ndarray
    kd: np.ndarray
    torque_limit: np.ndarray
    saturation_torque: np.ndarray
    velocity_limit: np.ndarray

    def to(self, arrays) -> "MotorParams":
        """These parameters as arrays of an env's namespace and device (envs/xp.py `ArrayContext`)."""
        return MotorParams(*(arrays.asarray(getattr(self, f.name)) for f in fields(self)))

    @classmethod
    def from_config(cls, control: dict, num_legs: int, num_wheels: int) -> "MotorParams":
        def per_joint(leg_key: str, wheel_value) -> np.ndarray:
            return np.concatenate([np.full(num_legs, float(control[leg_key])), np.full(num_wheels, float(wheel_value))])

        return cls(
            kp=per_joint("leg_kp", 0.0),
            kd=per_joint("leg_kd", control["wheel_kd"]),
            torque_limit=per_joint("leg_torque_limit", control["wheel_torque_limit"]),
            saturation_torque=per_joint("leg_saturation_torque", control["wheel_saturation_torque"]),
            velocity_limit=per_joint("leg_velocity_limit", control["wheel_velocity_limit"]),
        )


def motor_torque(pos_target: np.ndarray, vel_target: np.ndarray, pos: np.ndarray, vel: np.ndarray,
                 params: MotorParams) -> np.ndarray:
    """Torques of the actuated joints.

    Args:
        pos_target, vel_target, pos, vel: (N, 16) joint targets and states (wheels: kp = 0, so only the
            velocity target acts).
        params: gains and limits.

    Returns:
        (N, 16) torques inside the DC-motor envelope.
    """
    xp = namespace(pos_target)
    tau = params.kp * (pos_target - pos) + params.kd * (vel_target - vel)
    speed_ratio = vel / params.velocity_limit
    upper = xp.minimum(params.torque_limit, params.saturation_torque * (1.0 - speed_ratio))
    lower = xp.maximum(-params.torque_limit, params.saturation_torque * (-1.0 - speed_ratio))
    return xp.clip(tau, xp.minimum(lower, 0.0), xp.maximum(upper, 0.0))


def configure_actuators(model: mujoco.MjModel, mode: str, params: MotorParams, num_legs: int) -> None:
    """Turn the MJCF's torque motors into the chosen actuator model, in place.

    With "native", ctrl holds leg position targets and wheel velocity targets; with "dc_motor", torques.
    """
    if mode not in ACTUATOR_MODELS:
        raise ValueError(f"control.actuator must be one of {list(ACTUATOR_MODELS)}, got {mode!r}")
    limits = np.stack([-params.torque_limit, params.torque_limit], axis=-1)
    if mode == "dc_motor":
        model.actuator_ctrlrange[:] = limits
        return
    model.actuator_gaintype[:] = mujoco.mjtGain.mjGAIN_FIXED
    model.actuator_biastype[:] = mujoco.mjtBias.mjBIAS_AFFINE
    model.actuator_gainprm[:] = 0.0
    model.actuator_biasprm[:] = 0.0
    legs, wheels = slice(0, num_legs), slice(num_legs, None)
    model.actuator_gainprm[legs, 0] = params.kp[legs]  # force = kp (target - q) - kd q_dot
    model.actuator_biasprm[legs, 1] = -params.kp[legs]
    model.actuator_biasprm[legs, 2] = -params.kd[legs]
    model.actuator_gainprm[wheels, 0] = params.kd[wheels]  # force = kd (target - q_dot)
    model.actuator_biasprm[wheels, 2] = -params.kd[wheels]
    model.actuator_ctrllimited[:] = 0
    model.actuator_forcelimited[:] = 1
    model.actuator_forcerange[:] = limits
