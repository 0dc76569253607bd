"""Joint-level control: PD position targets on the legs, velocity targets on the wheels, DC-motor limits.

The torque-speed envelope is that of a DC motor (as Isaac Lab's DCMotor and ANYmal's ANYdrive
models): at joint speed w the torque available in the direction of motion falls linearly from the
saturation torque at w = 0 to zero at the no-load speed, and is further capped by the continuous limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MotorParams:
    """Per-actuator gains and limits, (16,) arrays in actuator order (12 legs, then 4 wheels)."""

    kp: np.ndarray
    kd: np.ndarray
    torque_limit: np.ndarray
    saturation_torque: np.ndarray
    velocity_limit: np.ndarray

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
    tau = params.kp * (pos_target - pos) + params.kd * (vel_target - vel)
    speed_ratio = vel / params.velocity_limit
    upper = np.minimum(params.torque_limit, params.saturation_torque * (1.0 - speed_ratio))
    lower = np.maximum(-params.torque_limit, params.saturation_torque * (-1.0 - speed_ratio))
    return np.clip(tau, np.minimum(lower, 0.0), np.maximum(upper, 0.0))
