"""Each termination condition, and time-outs."""

import numpy as np
import pytest
import torch

from curiosity_rl.config import ConfigError
from curiosity_rl.envs import constants as C
from curiosity_rl.envs import make
from tests.conftest import quadruped_env


def _step(env):
    return env.step(torch.zeros(env.num_envs, env.num_actions))


class TestTerminations:
    def test_base_contact_is_a_collision(self, door_env):
        env = door_env
        # Lay env 0's base on the floor, wheels up.
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]
        _, _, dones, extras = _step(env)
        assert dones.tolist() == [1, 0, 0, 0]
        assert extras["log"]["Episode_Termination/collision"] == 1.0
        assert not extras["time_outs"].any()

    def test_base_too_low(self):
        env = quadruped_env("push_door", 2, seed=0,
                            terminations={"collision": False, "base_height_min": 1.0})  # above any quadruped spawn
        _, _, dones, extras = _step(env)
        assert dones.all() and extras["log"]["Episode_Termination/base_low"] == 1.0

    def test_wheels_only_is_not_a_collision(self, door_env):
        for _ in range(10):
            _, _, dones, _ = _step(door_env)
            assert not dones.any()

    def test_time_out(self):
        env = quadruped_env("push_door", 2, seed=0, episode_length_s=0.1)  # 5 steps
        for i in range(4):
            _, _, dones, _ = _step(env)
            assert not dones.any()
        _, _, dones, extras = _step(env)
        assert dones.all() and extras["time_outs"].all()
        assert extras["log"]["Episode_Termination/time_out"] == 1.0
        assert env.episode_length_buf.tolist() == [0, 0]

    def test_package_unsupported(self, package_env):
        env = package_env
        pk = env.package_qadr
        env.qpos[0, pk: pk + 3] = [0.8, 1.0, 0.4]  # in the air beside the table, far from the bin
        env.qpos[1, pk: pk + 3] = env.site_xpos[1, env.sites["bin_site"]] + [0.0, 0.0, 0.5]  # above the bin
        _, _, dones, extras = _step(env)  # contact sensors lag one substep of the four
        assert dones.tolist() == [1, 0, 0, 0]
        assert extras["log"]["Episode_Termination/package_unsupported"] == 1.0

    def test_package_unsupported_grace_period(self):
        """With a 0.1 s grace (5 policy steps) a package in the air ends the episode at its sixth unsupported
        step, and a package back on the table restarts the count."""
        env = quadruped_env("package", 2, seed=0, noise={"enabled": False},
                            terminations={"package_unsupported_grace_s": 0.1})
        assert env.unsupported_grace_steps == 5
        pk = env.package_qadr

        def lift(e):  # env 0's package held 1 m up beside the table, far from the bin
            e.qpos[0, pk: pk + 7] = [0.8, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]
            e.qvel[0, env.package_dadr: env.package_dadr + 6] = 0.0

        for step in range(5):
            lift(env)
            _, _, dones, _ = _step(env)
            assert not dones.any(), step
            assert env.unsupported_steps[0] == step + 1 and env.unsupported_steps[1] == 0
        lift(env)
        _, _, dones, extras = _step(env)
        assert dones.tolist() == [1, 0] and extras["log"]["Episode_Termination/package_unsupported"] == 1.0
        assert env.unsupported_steps[0] == 0  # reset with the episode

    def test_package_grace_does_not_cover_a_toss_into_the_near_bin_zone(self):
        """A package that leaves the table away from the bin and flies into the near-bin zone still ends the
        episode when the grace runs out; one that is let go inside the zone does not."""
        env = quadruped_env("package", 2, seed=0, noise={"enabled": False},
                            terminations={"package_unsupported_grace_s": 0.1})
        pk, dof = env.package_qadr, env.package_dadr
        bin_xy = env.site_xpos[0, env.sites["bin_site"], :2]
        far = [0.8, 1.0, 1.5, 1.0, 0.0, 0.0, 0.0]                                     # beside the table
        above_bin = [bin_xy[0], bin_xy[1], 1.5, 1.0, 0.0, 0.0, 0.0]                   # inside the zone
        ends = []
        for step in range(6):
            env.qpos[0, pk: pk + 7] = far if step < 2 else above_bin  # env 0: unsupported, then tossed in
            env.qpos[1, pk: pk + 7] = above_bin                       # env 1: let go above the bin
            env.qvel[:, dof: dof + 6] = 0.0
            _, _, dones, _ = _step(env)
            ends.append(dones.tolist())
        assert ends == [[0, 0]] * 5 + [[1, 0]]

    def test_package_grace_must_be_seconds(self):
        for bad in (-0.1, 2.0):
            with pytest.raises(ValueError,
                               match=r"package_unsupported_grace_s must be a number of seconds in \[0, 1\]"):
                quadruped_env("package", 1, seed=0, terminations={"package_unsupported_grace_s": bad})
        with pytest.raises(ConfigError, match="package_unsupported_grace_s' expects"):  # the config's type check
            quadruped_env("package", 1, seed=0, terminations={"package_unsupported_grace_s": "0.1s"})

    def test_package_on_table_is_supported(self, package_env):
        for _ in range(25):
            _, _, dones, _ = _step(package_env)
            assert not dones.any()

    def test_only_done_envs_are_reset(self, door_env):
        env = door_env
        for _ in range(5):
            _step(env)
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]
        kept = env.qpos[1:, :2].copy()
        lengths = env.episode_length_buf.clone()
        _step(env)
        assert env.episode_length_buf.tolist() == [0] + (lengths[1:] + 1).tolist()
        assert np.abs(env.qpos[1:, :2] - kept).max() < 0.01  # base moved on by one step, not redrawn


class TestCollisionScope:
    """terminations.collision_parts / self_collision and the part_contact penalty."""

    @staticmethod
    def _crossed_thighs_in_the_air(env):
        m = env.model
        env.qpos[:, env.base_qadr + 2] = 5.0
        env.qpos[:, env.act_qadr] = env.default_joint_pos  # the quadruped stance, without Table 3's deviation
        env.qpos[:, m.jnt_qposadr[m.joint("LF_HAA").id]] = -0.72
        env.qpos[:, m.jnt_qposadr[m.joint("RF_HAA").id]] = 0.72
        env.sim.forward(np.arange(env.num_envs))

    def test_self_contact_sensors_see_leg_on_leg_only(self, door_env):
        env = quadruped_env("push_door", 2, seed=0, noise={"enabled": False},
                            terminations={"collision_parts": ["base", "thigh"]})
        self._crossed_thighs_in_the_air(env)
        state = env._step_state()
        thighs = [C.COLLISION_BODIES.index(b) for b in ("LF_THIGH", "RF_THIGH")]
        assert state["self_contacts"][:, thighs].all() and not state["world_contacts"].any()
        assert env._terminations(state)["collision"].all()  # self-collision still terminates
        # the default scope (no self-contact sensors in its model) ends the episode on any contact
        assert door_env.self_contact_sensor_adr is None
        self._crossed_thighs_in_the_air(door_env)
        assert door_env._terminations(door_env._step_state())["collision"].all()

    def test_self_collision_can_be_allowed(self):
        env = quadruped_env("push_door", 2, seed=0, noise={"enabled": False},
                            terminations={"self_collision": False})
        self._crossed_thighs_in_the_air(env)
        assert not env._terminations(env._step_state())["collision"].any()

    def test_world_contact_of_a_part_outside_the_scope_is_penalised_not_terminating(self):
        env = quadruped_env("push_door", 2, seed=0, noise={"enabled": False},
                            terminations={"collision_parts": ["hip", "thigh", "shank"], "base_height_min": 0.0},
                            rewards={"weights": {"part_contact": 1.0}})
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]  # base on the floor
        _, _, dones, extras = _step(env)
        assert dones.tolist() == [0, 0]
        assert extras["log"]["Metrics/standing_fraction"] == 0.0
        env.qpos[0, env.base_qadr: env.base_qadr + 7] = [0.0, 0.0, 0.085, 0.0, 1.0, 0.0, 0.0]
        _step(env)
        sums = env.rewards.episode_sums["part_contact"]
        assert sums[0] < 0.0 and sums[1] == 0.0

    def test_stood_up_rate_counts_episodes_that_stood_at_any_step(self):
        # Standing spawns stand from their first step; four-wheel spawns with zero actions never get up.
        for spawn, expected in (("standing", 1.0), ("four wheels", 0.0)):
            env = (make("push_door", 2, seed=0, episode_length_s=0.1, spawn={"biped_fraction": 1.0})
                   if spawn == "standing" else quadruped_env("push_door", 2, seed=0, episode_length_s=0.1))
            for _ in range(5):
                _, _, dones, extras = _step(env)
            assert dones.all()
            assert extras["log"]["Metrics/stood_up_rate"] == expected
            assert not env.has_stood.any()  # cleared by the reset that followed

    def test_stood_up_rate_is_not_the_standing_fraction(self):
        # An episode that stood once and then fell counts as stood up; the per-step fraction sees the fall.
        env = quadruped_env("push_door", 2, seed=0, episode_length_s=0.1)
        env.has_stood[0] = True  # as if env 0 had stood earlier in its episode
        for _ in range(5):
            _, _, dones, extras = _step(env)
        assert extras["log"]["Metrics/stood_up_rate"] == 0.5
        assert extras["log"]["Metrics/standing_fraction"] == 0.0

    def test_unknown_part_is_refused(self):
        with pytest.raises(ValueError, match="collision_parts.*accepted"):
            quadruped_env("push_door", 2, seed=0, terminations={"collision_parts": ["base", "knee"]})
