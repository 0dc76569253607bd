"""Actuator models: the DC-motor envelope and MuJoCo's native PD, against hand-computed torques."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import make
from curiosity_rl.envs.motor import MotorParams, motor_torque
from tests.conftest import quadruped_env

CONTROL = dict(leg_kp=80.0, leg_kd=2.0, leg_torque_limit=80.0, leg_saturation_torque=120.0, leg_velocity_limit=7.5,
               wheel_kd=3.0, wheel_torque_limit=20.0, wheel_saturation_torque=30.0, wheel_velocity_limit=40.0)


class TestDcMotor:
    def setup_method(self):
        self.p = MotorParams.from_config(CONTROL, 12, 4)

    def _torque(self, target, vel, wheel_target=0.0):
        z = np.zeros((1, 16))
        pos_target, vel_target, v = z + target, z.copy(), z + vel
        vel_target[:, 12:] = wheel_target
        return motor_torque(pos_target, vel_target, z, v, self.p)[0]

    def test_pd_inside_limits(self):
        tau = self._torque(0.5, 1.0)
        assert tau[0] == pytest.approx(80 * 0.5 - 2 * 1.0)
        assert tau[12] == pytest.approx(3 * (0.0 - 1.0))

    def test_continuous_limit_at_low_speed(self):
        assert self._torque(5.0, 0.0)[0] == pytest.approx(80.0)

    def test_envelope_near_no_load_speed(self):
        tau = self._torque(1.0, 7.0)  # PD asks 66 N m; 120 (1 - 7/7.5) = 8 N m are available
        assert tau[0] == pytest.approx(8.0)

    def test_braking_is_not_limited_by_speed(self):
        assert self._torque(-1.0, 7.0)[0] == pytest.approx(-80.0)

    def test_beyond_no_load_speed_only_braking(self):
        assert self._torque(5.0, 9.0)[0] == pytest.approx(0.0)

    def test_wheel_limit(self):
        assert self._torque(0.0, 0.0, wheel_target=30.0)[12] == pytest.approx(20.0)


class TestNativePd:
    def test_actuator_force_is_clipped_pd(self):
        env = quadruped_env("push_door", 2, seed=0)
        assert env.actuator_mode == "native"
        force = env.sim.bind("actuator_force")
        q = env.qpos[:, env.act_qadr]
        env.ctrl[:, :12] = q[:, :12] + 0.1
        env.ctrl[:, 12:] = 2.0
        env.qvel[:, env.act_dadr] = 0.5
        env.sim.forward()
        expected_legs = np.clip(80 * 0.1 - 2 * 0.5, -80, 80)
        assert force[:, :12] == pytest.approx(np.full((2, 12), expected_legs))
        assert force[:, 12:] == pytest.approx(np.full((2, 4), 3 * (2.0 - 0.5)))


@pytest.mark.parametrize("actuator", ["native", "dc_motor"])
def test_both_actuator_models_hold_the_stance(actuator):
    env = quadruped_env("push_door", 4, seed=3, control={"actuator": actuator},
                        randomization={"joint_deviation": [0.0, 0.0]})
    for _ in range(50):
        _, _, dones, _ = env.step(torch.zeros(4, 16))
        assert not dones.any()
    assert env.qpos[:, 2].min() > 0.5


def test_unknown_actuator_model():
    with pytest.raises(ValueError, match="control.actuator must be one of"):
        make("push_door", 2, control={"actuator": "hydraulic"})
