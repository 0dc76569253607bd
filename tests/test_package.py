"""Package task: observations, curiosity state, bin condition and table force."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import constants as C


def _pk(env):
    return slice(env.package_qadr, env.package_qadr + 3)


class TestPackageObservations:
    def test_relative_positions_in_camera_frame_without_fov(self, package_env):
        env = package_env
        assert not env.fov_enabled
        obs = env._compute_observations()["policy"].numpy()
        cam_pos, cam_mat = env._camera_frames(*env._base_frames())
        for offset, point in ((57, env.qpos[:, _pk(env)]), (60, env.site_xpos[:, env.sites[C.TABLE_SITE]]),
                              (63, env.site_xpos[:, env.sites[C.BIN_SITE]])):
            expected = np.einsum("nji,nj->ni", cam_mat, point - cam_pos)
            assert obs[:, offset: offset + 3] == pytest.approx(expected, abs=1e-5)
            assert np.linalg.norm(expected, axis=1).min() > 0.3  # not masked although out of view

    def test_rnd_state(self, package_env):
        env = package_env
        dadr = env.package_dadr
        env.qvel[:, dadr: dadr + 3] = [0.1, -0.2, 0.3]
        rnd = env._compute_observations()["rnd_state"].numpy()
        cam_pos, _ = env._camera_frames(*env._base_frames())
        package = env.qpos[:, _pk(env)]
        d_pb = np.linalg.norm(package - env.site_xpos[:, env.sites[C.BIN_SITE]], axis=1)
        d_cp = np.linalg.norm(package - cam_pos, axis=1)
        assert rnd[:, :3] == pytest.approx(np.tile([0.1, -0.2, 0.3], (4, 1)), abs=1e-6)
        assert rnd[:, 3] == pytest.approx(np.minimum(d_pb, 2.0), abs=1e-5)
        assert rnd[:, 4] == pytest.approx(np.minimum(d_cp, 2.0), abs=1e-5)


class TestBin:
    def test_in_and_above_the_bin_counts(self, package_env):
        env = package_env
        bin_floor = env.site_xpos[0, env.sites[C.BIN_SITE]]
        offsets = [[0.0, 0.0, 0.12], [0.1, -0.1, 0.9], [0.4, 0.0, 0.3], [0.0, 0.0, 1.2]]
        env.qpos[:, _pk(env)] = bin_floor + np.array(offsets)
        state = env._step_state()
        assert state["package_in_bin"].tolist() == [True, True, False, False]
        assert env._task_success(state).tolist() == [True, True, False, False]

    def test_package_delivered_reward_and_success(self, package_env):
        env = package_env
        env.qpos[0, _pk(env)] = env.site_xpos[0, env.sites[C.BIN_SITE]] + [0.0, 0.0, 0.15]
        env.rewards.episode_sums["package_delivered"][:] = 0.0
        _, _, dones, _ = env.step(torch.zeros(4, 16))
        assert not dones.any()  # near the bin the package may leave the table
        assert env.rewards.episode_sums["package_delivered"] == pytest.approx([0.02, 0, 0, 0])


class TestTableForce:
    def test_robot_standing_on_table_is_measured(self, package_env):
        env = package_env
        assert np.all(env._step_state()["table_force"] == 0.0)
        # Stand env 0's robot on the table (yawed 90 deg so all four wheels are on the top), package aside.
        env.qpos[0, _pk(env)] = env.site_xpos[0, env.sites[C.BIN_SITE]] + [0.0, 0.0, 0.15]
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [1.25, 0.0, 2.0, np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)]
        env.sim.forward()
        lowest = env.xpos[0, env.wheel_ids, 2].min() - C.WHEEL_RADIUS
        env.qpos[0, env.base_qadr + 2] += 0.72 - lowest - 0.002  # 2 mm into the table top
        env.sim.forward()
        state = env._step_state()
        assert state["table_force"][0, 2] != 0.0 and np.linalg.norm(state["table_force"][0]) > 10.0
        assert np.all(state["table_force"][1:] == 0.0)
