"""Door latch, eq. (4) torques, FOV masking and door observations."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import make
from tests.conftest import place_biped


def _hinge_handle_forces(env):
    """Passive plus applied generalised forces on hinge and handle after a forward pass."""
    passive_field = env.sim.bind("qfrc_passive")  # bind before the call that computes it
    env.sim.forward()
    passive = passive_field[:, env.door_dadr]
    return passive + env.qfrc_applied[:, env.door_dadr]


class TestDoorTorque:
    def test_eq4_torque_opposes_opening(self, door_env):
        env = door_env
        q = np.array([[0.3, 0.2], [1.0, 0.5], [0.0, 0.0], [2.0, 0.7]])
        qd = np.array([[0.5, 1.0], [-0.2, 0.0], [0.0, 2.0], [1.0, -1.0]])
        env.qpos[:, env.door_qadr] = q
        env.qvel[:, env.door_dadr] = qd
        tau_const = -env.qfrc_applied[:, env.door_dadr]
        k = env.jnt_stiffness[:, env.door_jnt]
        d = env.dof_damping[:, env.door_dadr]
        expected = -(tau_const + k * q + d * qd)
        assert _hinge_handle_forces(env) == pytest.approx(expected, abs=1e-9)

    def test_parameters_drawn_per_env_inside_table3(self):
        env = make("push_door", 256, seed=1)
        tau = -env.qfrc_applied[:, env.door_dadr]
        k, d = env.jnt_stiffness[:, env.door_jnt], env.dof_damping[:, env.door_dadr]
        assert tau[:, 0].min() >= 5.0 and tau[:, 0].max() <= 15.0 and np.ptp(tau[:, 0]) > 5.0
        assert np.all(tau[:, 1] == 0.0)
        assert np.all(k[:, 0] == 0.0) and k[:, 1].min() >= 2.5 and k[:, 1].max() <= 7.5
        assert d[:, 0].min() >= 12.5 and d[:, 0].max() <= 37.5
        assert d[:, 1].min() >= 0.5 and d[:, 1].max() <= 1.5


class TestLatch:
    def _push_door(self, env, torque=40.0):
        env.qfrc_applied[:, env.door_dadr[0]] += torque

    def test_locked_door_does_not_open(self, door_env):
        env = door_env
        self._push_door(env, 80.0)
        for _ in range(25):
            env.step(torch.zeros(4, 16))
        assert np.abs(env.qpos[:, env.door_qadr[0]]).max() < 0.02
        assert not env.unlocked.any()

    def test_pressing_handle_unlocks_for_the_rest_of_the_episode(self, door_env):
        env = door_env
        self._push_door(env, 80.0)
        # Hold the handle pressed in env 0 for two policy steps, then release it.
        handle_dof = env.door_dadr[1]
        env.qfrc_applied[0, handle_dof] += 20.0
        env.step(torch.zeros(4, 16))
        env.step(torch.zeros(4, 16))
        env.qfrc_applied[0, handle_dof] -= 20.0
        assert env.unlocked.tolist() == [True, False, False, False]
        assert env.eq_active[:, env.latch_id].tolist() == [0.0, 1.0, 1.0, 1.0]
        for _ in range(50):
            env.step(torch.zeros(4, 16))
        assert env.qpos[0, env.door_qadr[1]] < env.unlock_threshold  # handle sprang back
        assert env.unlocked[0]
        assert env.qpos[0, env.door_qadr[0]] > 0.2  # the pushed door swung open
        assert np.abs(env.qpos[1:, env.door_qadr[0]]).max() < 0.02

    def test_reset_locks_again(self, door_env):
        env = door_env
        env.qpos[:, env.door_qadr[1]] = env.unlock_threshold + 0.05
        env._task_after_physics()
        env._reset_envs(np.array([0, 1]))
        assert env.unlocked.tolist() == [False, False, True, True]
        assert env.eq_active[:, env.latch_id].tolist() == [1.0, 1.0, 0.0, 0.0]

    def test_pull_door_opens_towards_robot(self):
        env = make("pull_door", 2, seed=0)
        env.qpos[:, env.door_qadr[1]] = env.unlock_threshold + 0.05
        env.qpos[:, env.door_qadr[0]] = 0.5
        env.sim.forward()
        panel = env.sim.bind("geom_xpos")[:, env.model.geom("door_panel").id]
        assert panel[:, 0].max() < 1.5  # door centre moved towards the robot (the wall is at x = 1.5)


class TestFieldOfView:
    def test_marker_in_view_is_observed(self, door_env):
        env = door_env
        place_biped(env, np.array([0.3, 0.5, 0.3, 0.5]))
        obs = env._compute_observations()["policy"].numpy()
        assert env.visible["handle"].all()
        assert np.linalg.norm(obs[:, 57:60], axis=1).min() > 0.5

    def test_marker_out_of_view_is_zeroed_but_initial_position_is_not(self, door_env):
        env = door_env
        place_biped(env, np.array([0.9, 0.3, 0.3, 0.3]))
        obs = env._compute_observations()["policy"].numpy()
        assert not env.visible["handle"][0]  # too close and off to the side
        assert np.all(obs[0, 57:60] == 0.0)
        assert np.linalg.norm(obs[0, 60:63]) > 0.1  # initial handle position is never masked
        assert env.visible["handle"][1] and np.linalg.norm(obs[1, 57:60]) > 0.1

    def test_critic_sees_unmasked_handle(self, door_env):
        env = door_env  # quadruped stance: the camera looks at the floor
        obs = env._compute_observations()
        assert not env.visible["handle"].any()
        assert torch.all(obs["policy"][:, 57:60] == 0.0)
        assert torch.all(obs["critic"][:, 57:60].norm(dim=1) > 0.5)

    def test_relative_position_is_in_camera_frame(self, door_env):
        env = door_env
        place_biped(env, np.array([0.5, 0.5, 0.5, 0.5]))
        obs = env._compute_observations()["critic"].numpy()
        cam_pos, cam_mat = env._camera_frames(*env._base_frames())
        marker = env.site_xpos[:, env.marker_site]
        expected = np.einsum("nji,nj->ni", cam_mat, marker - cam_pos)
        assert obs[:, 57:60] == pytest.approx(expected, abs=1e-5)
        # The handle is to the robot's left (world +y) and ahead: camera x right, z backwards.
        assert np.all(expected[:, 0] < 0) and np.all(expected[:, 2] < 0)


class TestCuriosityState:
    def test_door_rnd_state(self, door_env):
        env = door_env
        env.qpos[:, env.door_qadr] = [0.4, 0.1]
        env.qvel[:, env.door_dadr] = [0.3, -0.2]
        env.sim.forward()
        rnd = env._compute_observations()["rnd_state"].numpy()
        cam_pos, _ = env._camera_frames(*env._base_frames())
        dist = np.linalg.norm(env.site_xpos[:, env.marker_site] - cam_pos, axis=1)
        assert rnd[:, :4] == pytest.approx(np.tile([0.4, 0.1, 0.3, -0.2], (4, 1)), abs=1e-6)
        assert rnd[:, 4] == pytest.approx(np.minimum(dist, 2.0), abs=1e-5)

    def test_distance_is_clipped_at_two_metres(self, door_env):
        env = door_env
        env.qpos[:, 0] = -3.0
        env.sim.forward()
        assert np.all(env._compute_observations()["rnd_state"].numpy()[:, 4] == pytest.approx(2.0))
