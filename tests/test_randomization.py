"""Randomised values lie inside Table 3's ranges and actually vary."""

import numpy as np
import pytest

from curiosity_rl.envs import make
from curiosity_rl.envs.randomization import check_mean_range, uniform_mean_range
from tests.conftest import quadruped_env

N = 256


@pytest.fixture(scope="module")
def door():
    return quadruped_env("push_door", N, seed=2)


@pytest.fixture(scope="module")
def package():
    return quadruped_env("package", N, seed=2)


def _inside(values, lo, hi, min_spread):
    values = np.asarray(values)
    return values.min() >= lo - 1e-9 and values.max() <= hi + 1e-9 and np.ptp(values) >= min_spread


class TestTable3:
    def test_friction(self, door):
        mu = door.geom_friction[:, :, 0]
        assert np.all(mu == mu[:, :1])  # one global coefficient per env
        assert _inside(mu[:, 0], 0.375, 1.125, 0.5)

    def test_robot_position_and_yaw(self, door):
        q = door.qpos[:, door.base_qadr: door.base_qadr + 7]
        assert _inside(q[:, 0], -0.3, 0.3, 0.4) and _inside(q[:, 1], -0.3, 0.3, 0.4)
        yaw = 2 * np.arctan2(q[:, 6], q[:, 3])
        assert _inside(yaw, -0.5, 0.5, 0.7)
        assert np.abs(q[:, 4:6]).max() == 0.0  # no roll or pitch at spawn

    def test_joint_deviation(self, door):
        dev = door.qpos[:, door.act_qadr] - door.default_joint_pos
        assert dev.min() >= -0.5 - 1e-9 and dev.max() <= 0.5 + 1e-9
        assert np.ptp(dev, axis=0).min() > 0.5

    def test_added_base_mass(self, door):
        added = door.body_mass[:, door.base_id] - door.base_mass
        assert _inside(added, -5.0, 5.0, 7.0)

    def test_package_mass(self, package):
        assert _inside(package.body_mass[:, package.package_id], 0.875, 1.875, 0.7)

    def test_spawn_rests_on_the_wheels(self, door):
        lowest = door.xpos[:, door.wheel_ids, 2].min(axis=1) - 0.1
        assert lowest == pytest.approx(np.full(N, 0.01), abs=1e-6)

    def test_resets_redraw(self):
        env = quadruped_env("push_door", 8, seed=0)
        before = env.qpos[:, :2].copy()
        env._reset_envs(np.arange(8))
        assert np.all(env.qpos[:, :2] != before)


class TestHelpers:
    def test_uniform_mean_range_vector(self):
        values = uniform_mean_range(np.random.default_rng(0), [[10.0, 0.0], [10.0, 0.0]], 1000)
        assert values.shape == (1000, 2)
        assert values[:, 0].min() >= 5.0 and values[:, 0].max() <= 15.0 and np.all(values[:, 1] == 0.0)

    @pytest.mark.parametrize("bad", [[1.0], [1.0, -1.0], "x", [[1.0], [1.0, 2.0]]])
    def test_malformed_entries_name_the_property(self, bad):
        with pytest.raises(ValueError, match="randomization.friction"):
            check_mean_range("friction", bad)

    def test_malformed_yaml_entry_rejected_by_env(self):
        with pytest.raises(ValueError, match="randomization.base_yaw"):
            make("push_door", 2, randomization={"base_yaw": [0.0, -1.0]})

    def test_env_holds_the_section_to_the_robots_and_its_tasks_entries(self):
        """What a task file adds to the open `randomization` section is checked against the task's keys."""
        from curiosity_rl.config import load_task_config

        cfg = load_task_config("package")
        cfg["env"]["randomization"]["handle_height"] = [1.0, 0.0]  # a door entry
        del cfg["env"]["randomization"]["bin_xy"]
        with pytest.raises(ValueError, match=r"randomization of the package task: unknown entries \['handle_height'\], "
                                             r"missing entries \['bin_xy'\]; its entries are \[.*'package_mass'"):
            make("package", 2, cfg=cfg)
        with pytest.raises(ValueError, match=r"randomization.door_damping: mean and range must have shape \(2,\)"):
            make("push_door", 2, randomization={"door_damping": [[25.0], [1.0]]})  # the hinge only


class TestBipedSpawn:
    def test_biped_spawn_stands_on_hind_wheels(self):
        env = make("push_door", 8, seed=0, spawn={"biped_fraction": 1.0}, randomization={"joint_deviation": [0.0, 0.0]})
        state = env._step_state()
        assert state["base_x_up"] == pytest.approx(np.ones(8), abs=1e-6)
        assert np.all(env._standing(state))
        lowest = env.xpos[:, env.wheel_ids, 2].min(axis=1) - 0.1
        assert lowest == pytest.approx(np.full(8, 0.01), abs=1e-6)

    def test_biped_fraction_mixes_spawns(self):
        env = make("push_door", 400, seed=0, spawn={"biped_fraction": 0.25})
        upright = env._step_state()["base_x_up"] > 0.5
        assert 0.15 < upright.mean() < 0.35

    def test_invalid_fraction(self):
        with pytest.raises(ValueError, match="spawn.biped_fraction"):
            make("push_door", 2, spawn={"biped_fraction": 1.5})
