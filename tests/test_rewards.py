"""Reward terms against hand-computed values, and the term table's weighting and bookkeeping."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import door_env as D
from curiosity_rl.envs import package_env as P
from curiosity_rl.envs import rewards as R

PARAMS = {"success_range": (1.5, 2.1), "dense_distance_scale": 0.5, "dense_hinge_clip": 1.8}


class TestTerms:
    def test_door_opened_window(self):
        s = {"q_hinge": np.array([1.4, 1.5, 1.6, 2.09, 2.1, 2.5])}
        assert D.door_opened(s, PARAMS).tolist() == [0, 0, 1, 1, 0, 0]

    def test_upright(self):
        s = {"base_x_up": np.array([1.0, 0.0, -1.0, np.cos(np.pi / 3)])}
        assert R.upright(s, PARAMS) == pytest.approx([1.0, 0.0, -1.0, (np.pi / 2 - np.pi / 3) / (np.pi / 2)])

    def test_standing_terms(self):
        s = {"base_height": np.array([0.9, 0.3]), "q_shoulders": np.array([[0.1, 0.2, 0.0, 0.0], [0.0] * 4]),
             "q_knees": np.array([[0.5, 0.5, 0.0, 0.0], [0.0] * 4])}
        assert R.height(s, PARAMS).tolist() == [0.9, 0.3]
        assert R.straight_shoulders(s, PARAMS) == pytest.approx([-0.05, 0.0])
        assert R.straight_knees(s, PARAMS) == pytest.approx([np.exp(-0.5), 1.0])

    def test_shaping_terms(self):
        s = {"torque": np.array([[3.0, 4.0]]), "joint_acc": np.array([[1.0, 2.0]]), "joint_vel": np.array([[2.0, 0.0]]),
             "action": np.array([[1.0, 1.0]]), "prev_action": np.array([[0.0, 3.0]]),
             "table_force": np.array([[0.0, 0.0, 10.0]]), "package_vel": np.array([[1.0, 1.0, 1.0]])}
        assert R.joint_torque(s, PARAMS).tolist() == [-25.0]
        assert R.joint_acc(s, PARAMS).tolist() == [-5.0]
        assert R.joint_vel(s, PARAMS).tolist() == [-4.0]
        assert R.action_rate(s, PARAMS).tolist() == [-5.0]
        assert P.table_contact_force(s, PARAMS).tolist() == [-100.0]
        assert P.package_velocity(s, PARAMS).tolist() == [-3.0]

    def test_dense_terms(self):
        s = {"wheel_handle_dist": np.array([0.0, 0.5]), "q_handle": np.array([0.3, 0.0]),
             "q_hinge": np.array([2.5, 1.0]), "right_wheel_package_dist": np.array([0.25]),
             "left_wheel_package_dist": np.array([1.0]), "package_bin_dist": np.array([0.0])}
        assert D.dense_wheel_handle(s, PARAMS) == pytest.approx([1.0, 1.0 - np.tanh(1.0)])
        assert D.dense_handle_angle(s, PARAMS).tolist() == [0.3, 0.0]
        assert D.dense_hinge_angle(s, PARAMS).tolist() == [1.8, 1.0]
        assert P.dense_right_wheel_package(s, PARAMS) == pytest.approx([1.0 - np.tanh(0.5)])
        assert P.dense_left_wheel_package(s, PARAMS) == pytest.approx([1.0 - np.tanh(2.0)])
        assert P.dense_package_bin(s, PARAMS).tolist() == [1.0]

    def test_package_delivered(self):
        assert P.package_delivered({"package_in_bin": np.array([True, False])}, PARAMS).tolist() == [1.0, 0.0]


DOOR_TERMS = R.reward_table(D.DoorEnv.reward_terms)


def _weights(**nonzero) -> dict:
    """Every door term at weight 0 but the given ones."""
    return {name: nonzero.get(name, 0.0) for name in DOOR_TERMS}


class TestManager:
    def test_weights_and_dt_applied_once_and_episode_sums(self):
        mgr = R.RewardManager(_weights(height=0.5, joint_vel=2.0), DOOR_TERMS, PARAMS, dt=0.02, num_envs=2)
        s = {"base_height": np.array([1.0, 0.5]), "joint_vel": np.array([[1.0], [0.0]])}
        total = mgr.compute(s)
        assert total == pytest.approx([0.02 * (0.5 * 1.0 - 2.0 * 1.0), 0.02 * 0.25])
        mgr.compute(s)
        assert set(mgr.episode_sums) == {"height", "joint_vel"}  # weight 0 disables the term
        log = mgr.pop_episode_sums(np.array([0]), episode_length_s=8.0)
        assert log["Episode_Reward/height"] == pytest.approx(2 * 0.02 * 0.5 / 8.0)
        assert mgr.episode_sums["height"][0] == 0.0 and mgr.episode_sums["height"][1] > 0

    def test_group_scale(self):
        mgr = R.RewardManager(_weights(height=1.0, door_opened=1.0), DOOR_TERMS, PARAMS, dt=1.0, num_envs=1)
        mgr.set_group_scale("standing", 0.1)
        s = {"base_height": np.array([1.0]), "q_hinge": np.array([1.8])}
        assert mgr.compute(s) == pytest.approx([1.1])
        with pytest.raises(ValueError, match="known groups"):
            mgr.set_group_scale("nonsense", 1.0)

    def test_unknown_term_is_an_error_listing_the_tasks_terms(self):
        with pytest.raises(ValueError, match="unknown reward terms \\['hieght'\\]; known terms of the push_door "
                                             "task: \\[.*'door_opened'.*'height'"):
            R.RewardManager({**_weights(), "hieght": 1.0}, DOOR_TERMS, PARAMS, 0.02, 1, task="push_door")

    def test_term_of_other_task_is_an_error(self):
        with pytest.raises(ValueError, match="unknown reward terms \\['package_delivered'\\]"):
            R.RewardManager({**_weights(), "package_delivered": 1.0}, DOOR_TERMS, PARAMS, 0.02, 1)

    def test_a_term_without_weight_is_an_error(self):
        weights = _weights()
        del weights["dense_hinge_angle"]
        with pytest.raises(ValueError, match="without a weight in rewards.weights: \\['dense_hinge_angle'\\]"):
            R.RewardManager(weights, DOOR_TERMS, PARAMS, 0.02, 1)

    def test_terms_sum_in_group_order_whatever_the_yaml_order(self):
        """The robot's terms and the task's join by group, the robot's first within a group: the order of
        the sum (and so its float rounding) does not depend on where a YAML file writes the weights."""
        table = R.reward_table(P.PackageEnv.reward_terms)
        assert list(table)[:2] == ["package_delivered", "height"]
        shaping = [name for name, term in table.items() if term.group == "shaping"]
        assert shaping[-4:] == ["part_contact", "termination", "table_contact_force", "package_velocity"]
        weights = {name: 1.0 for name in reversed(list(table))}
        assert list(R.RewardManager(weights, table, PARAMS, 0.02, 1).active) == list(table)

    def test_task_terms_may_not_shadow_the_robots(self):
        with pytest.raises(ValueError, match="clash with the robot's terms"):
            R.reward_table({"height": R.RewardTerm(R.height, "task")})


class TestEnvRewards:
    def test_door_opened_reward_in_env(self, door_env):
        env = door_env
        env.qpos[:, env.door_qadr[1]] = 0.6  # unlock all
        env._task_after_physics()
        env.qpos[:2, env.door_qadr[0]] = 1.8
        env.qvel[:, env.door_dadr] = 0.0
        env.rewards.episode_sums["door_opened"][:] = 0.0
        env.step(torch.zeros(4, 16))
        # Only the first two envs are in the window; one step is worth dt = 0.02.
        assert env.rewards.episode_sums["door_opened"] == pytest.approx([0.02, 0.02, 0.0, 0.0], abs=1e-9)

    def test_hinge_progress_logged_every_step(self, door_env):
        env = door_env
        env.qpos[:, env.door_qadr[1]] = 0.6
        env._task_after_physics()
        env.qpos[:, env.door_qadr[0]] = [1.0, 0.3, 0.0, 0.0]
        env.qvel[:, env.door_dadr] = 0.0
        _, _, _, extras = env.step(torch.zeros(4, 16))
        hinge = env.qpos[:, env.door_qadr[0]]
        assert extras["log"]["Metrics/door_ajar"] == pytest.approx(0.25)  # only env 0 past 0.5 rad
        assert extras["log"]["Metrics/door_hinge_rad"] == pytest.approx(float(hinge.mean()))
        assert 0.3 < extras["log"]["Metrics/door_hinge_rad"] < 0.4

    def test_total_reward_equals_sum_of_weighted_terms(self, door_env):
        env = door_env
        before = {k: v.copy() for k, v in env.rewards.episode_sums.items()}
        _, rew, _, _ = env.step(torch.full((4, 16), 0.3))
        parts = sum(env.rewards.episode_sums[k] - before[k] for k in before)
        assert rew.numpy() == pytest.approx(parts, rel=1e-5, abs=1e-7)

    def test_only_positive_clips_the_total_at_zero(self):
        """legged_gym's only_positive_rewards: with large penalties (noisy actions, stiff weights) the step's
        total is negative without the clip and exactly max(total, 0) with it."""
        from curiosity_rl.envs import make

        rewards = {}
        for clip in (False, True):
            env = make("push_door", 4, seed=0, sim={"nthread": 1},
                       rewards={"only_positive": clip, "weights": {"action_rate": 10.0}})
            gen = torch.Generator().manual_seed(0)
            rewards[clip] = np.stack([env.step(torch.randn(4, 16, generator=gen) * 3)[1].numpy() for _ in range(5)])
        assert (rewards[False] < 0).any()
        np.testing.assert_allclose(rewards[True], np.maximum(rewards[False], 0.0), rtol=1e-6, atol=1e-9)

    def test_termination_term_charges_the_step_that_ends_early_only(self):
        """-weight x dt on a step that terminates (here: the base laid on the floor), nothing on a time-out."""
        from curiosity_rl.envs import make

        env = make("push_door", 2, seed=0, sim={"nthread": 1}, episode_length_s=0.1,
                   rewards={"weights": {"termination": 50.0}})
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]
        env.step(torch.zeros(2, 16))
        assert env.rewards.episode_sums["termination"].tolist() == [0.0, 0.0]  # env 0's episode ended and reset
        for _ in range(4):
            _, _, dones, extras = env.step(torch.zeros(2, 16))
        assert dones.tolist() == [0, 1] and extras["time_outs"].tolist() == [False, True]
        assert extras["log"]["Episode_Reward/termination"] == pytest.approx(0.0)
        env = make("push_door", 2, seed=0, sim={"nthread": 1}, rewards={"weights": {"termination": 50.0}})
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]
        _, _, dones, extras = env.step(torch.zeros(2, 16))
        assert dones.tolist() == [1, 0]
        # The log reports episode sums per second of the episode length (8 s): -50 x 0.02 / 8.
        assert extras["log"]["Episode_Reward/termination"] == pytest.approx(-50.0 * 0.02 / 8.0)

    def test_success_and_episode_sums_logged_at_episode_end(self, door_env):
        env = door_env
        env.qpos[:, env.door_qadr[1]] = 0.6
        env._task_after_physics()
        env.qpos[:1, env.door_qadr[0]] = 1.8
        env.episode_length_buf[:] = env.max_episode_length - 1
        _, _, dones, extras = env.step(torch.zeros(4, 16))
        assert dones.all() and extras["time_outs"].all()
        assert extras["log"]["Metrics/success_rate"] == pytest.approx(0.25)
        assert "Episode_Reward/height" in extras["log"]
