"""The robot and scene models compile and the robot holds its stance."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.registry import task_model
from tests.conftest import quadruped_env


class TestRobotModel:
    @pytest.mark.parametrize("task", ["push_door", "pull_door", "package", "reach_target"])
    def test_compiles_with_16_actuators_and_mass_in_range(self, task):
        m = task_model(task)
        assert m.nu == 16
        robot_mass = m.body_subtreemass[m.body(C.BASE_BODY).id]
        assert 55.0 <= robot_mass <= 65.0
        for j in C.ACTUATED_JOINTS:
            assert m.joint(j).id >= 0

    def test_leg_dimensions_and_limits(self):
        m = task_model("push_door")
        for leg in C.LEGS:
            assert m.body(f"{leg}_SHANK").pos[2] == pytest.approx(-0.3)
            assert m.body(f"{leg}_WHEEL").pos[2] == pytest.approx(-0.3)
            assert m.geom(f"{leg}_WHEEL_geom").size[0] == pytest.approx(0.1)
        assert m.joint("LF_HAA").range == pytest.approx([-0.72, 0.49])
        assert m.joint("RF_HAA").range == pytest.approx([-0.49, 0.72])

    def test_hooks_only_on_the_hook_variant(self):
        with_hooks, without = task_model("pull_door"), task_model("push_door")
        names = [with_hooks.geom(i).name for i in range(with_hooks.ngeom)]
        for leg in C.FRONT_LEGS:
            for g in C.hook_geoms(leg):
                assert g in names
                assert with_hooks.geom(g).bodyid[0] == with_hooks.body(f"{leg}_WHEEL").id
        assert without.ngeom == with_hooks.ngeom - 4

    def test_pull_door_hinge_swings_towards_robot(self):
        push, pull = task_model("push_door"), task_model("pull_door")
        assert push.joint(C.DOOR_HINGE).axis[2] == -1.0 and pull.joint(C.DOOR_HINGE).axis[2] == 1.0


class TestStance:
    def test_pd_held_default_stance_neither_collapses_nor_explodes(self):
        env = quadruped_env("push_door", 4, seed=3, randomization={"joint_deviation": [0.0, 0.0]})
        heights = []
        for _ in range(100):  # 2 s
            _, _, dones, _ = env.step(torch.zeros(4, 16))
            assert not dones.any()
            heights.append(env.qpos[:, 2].copy())
        heights = np.array(heights)
        assert np.isfinite(env.qpos).all()
        assert heights.min() > 0.5 and heights.max() < 0.7
        # Settled: the base moves less than 1 cm over the last half second.
        assert np.ptp(heights[-25:], axis=0).max() < 0.01
