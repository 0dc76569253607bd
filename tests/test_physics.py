"""The physics settings keep the behaviour of the previous default physics (5 ms x 4 substeps, Newton 20/10,
experiments/ablations/physics_5ms.yaml): the same scripted scenes follow the same trajectories within stated
tolerances over 2 s, and random actions cause no simulation instabilities.

Tolerances: over 2 s the 5 ms physics itself differs from a 2.5 ms x 8 reference by 0.5 mm (base), 0.004 rad
(joints), 0.4 mrad (door hinge) and 0.9 mm (package); the 10 ms default differs from the 5 ms physics by 1.5 mm,
0.004 rad, 0.7 mrad and 2.4 mm (measured 2026-12-14). The bounds below leave about a factor 2-3 above that.
"""

import numpy as np
import pytest
import torch

from curiosity_rl.config import EXPERIMENTS_DIR, load_task_config
from curiosity_rl.envs import constants as C
from curiosity_rl.envs import make

PREVIOUS = [EXPERIMENTS_DIR / "ablations" / "physics_5ms.yaml"]
STEPS = 100  # policy steps: 2 s
BASE_TOL = 0.005  # m
JOINT_TOL = 0.01  # rad
HINGE_TOL = 0.005  # rad
PACKAGE_TOL = 0.005  # m
# Every Table 3 range at zero, so that both physics start from and see the same scene (means of Table 3):
# the robot's entries and each task kind's.
NO_RANDOMIZATION = {
    "friction": [0.75, 0.0], "base_xy": [0.0, 0.0], "base_yaw": [0.0, 0.0], "joint_deviation": [0.0, 0.0],
    "added_base_mass": [0.0, 0.0],
}
NO_TASK_RANDOMIZATION = {
    "door": {"door_tau_const": [[10.0, 0.0], [0.0, 0.0]], "door_stiffness": [[0.0, 5.0], [0.0, 0.0]],
             "door_damping": [[25.0, 1.0], [0.0, 0.0]]},
    "package": {"package_mass": [1.375, 0.0]},
}


def quiet_env(task: str, overlays=(), num_envs: int = 2):
    """Robots on four wheels holding the quadruped stance by PD (zero action), nothing randomised."""
    cfg = load_task_config(task, overlays=list(overlays))
    quadruped = cfg["env"]["spawn"]["quadruped_joint_pos"]
    randomization = {**NO_RANDOMIZATION, **NO_TASK_RANDOMIZATION[cfg["env"]["task"]["kind"]]}
    return make(task, num_envs, seed=0, cfg=cfg, noise={"enabled": False}, randomization=randomization,
                spawn={"biped_fraction": 0.0}, control={"default_joint_pos": quadruped})


def trajectory(env, steps: int = STEPS) -> np.ndarray:
    """(steps, nq) qpos of env 0 after every policy step of zero actions."""
    out = []
    for _ in range(steps):
        _, _, dones, _ = env.step(torch.zeros(env.num_envs, 16))
        assert not dones.any(), "the scripted scene must not end an episode"
        out.append(env.qpos[0].copy())
    return np.array(out)


def unlock_and_push(env, torque: float = 30.0) -> None:
    env.eq_active[:, env.latch_id] = 0.0
    env.unlocked[:] = True
    env.qfrc_applied[:, env.door_dadr[0]] += torque


def both_physics(task: str, setup=None) -> tuple:
    trajectories = []
    for overlays in ([], PREVIOUS):
        env = quiet_env(task, overlays)
        if setup is not None:
            setup(env)
        trajectories.append(trajectory(env))
    return env, trajectories[0], trajectories[1]


class TestSameTrajectories:
    def test_defaults_differ_from_the_previous_physics(self):
        new, old = quiet_env("push_door"), quiet_env("push_door", PREVIOUS)
        assert new.model.opt.timestep * new.decimation == pytest.approx(old.model.opt.timestep * old.decimation)
        assert new.model.opt.timestep != old.model.opt.timestep  # else this file tests nothing

    def test_pd_held_stance(self):
        env, new, old = both_physics("push_door")
        base = slice(env.base_qadr, env.base_qadr + 3)
        assert np.abs(new[:, base] - old[:, base]).max() < BASE_TOL
        assert np.abs(new[:, env.act_qadr[:12]] - old[:, env.act_qadr[:12]]).max() < JOINT_TOL
        assert new[-1, env.base_qadr + 2] > 0.5  # still standing on four wheels

    def test_door_pushed_by_a_fixed_torque(self):
        env, new, old = both_physics("push_door", unlock_and_push)
        hinge = env.door_qadr[0]
        assert new[-1, hinge] > 1.0  # 30 N m against 10 N m and the damping swings it wide open in 2 s
        assert np.abs(new[:, hinge] - old[:, hinge]).max() < HINGE_TOL

    def test_package_resting_on_the_table(self):
        env, new, old = both_physics("package")
        package = slice(env.package_qadr, env.package_qadr + 3)
        assert np.abs(new[:, package] - old[:, package]).max() < PACKAGE_TOL
        assert np.abs(new[-1, package] - new[0, package]).max() < 0.02  # it stays where it was put


class TestStability:
    @pytest.mark.parametrize("task,actuator", [("push_door", "native"), ("pull_door", "native"),
                                               ("package", "native"), ("push_door", "dc_motor")])
    def test_random_actions_cause_no_instability(self, task, actuator):
        # CI-sized; benchmarks/physics_options.py --stability runs 4096 envs x 400 steps of each task.
        # dc_motor's PD is explicit at the physics rate, now 100 Hz: it must stay stable too.
        env = make(task, 64, seed=1, control={"actuator": actuator})
        gen = torch.Generator().manual_seed(1)
        for _ in range(150):
            env.step(torch.randn(64, 16, generator=gen))
        assert env.instability_count == 0


class TestSimOptions:
    def test_yaml_solver_options_reach_the_model(self):
        env = make("push_door", 2, overrides=["env.sim.tolerance=1e-6", "env.sim.ccd_iterations=12"])
        assert env.model.opt.tolerance == pytest.approx(1e-6)
        assert env.model.opt.ccd_iterations == 12

    def test_contact_excludes_skip_only_unreachable_pairs(self):
        plain = make("pull_door", 2).model
        excluded = make("pull_door", 2, overrides=["env.sim.contact_excludes=true"]).model
        assert excluded.nexclude == plain.nexclude + len(C.UNREACHABLE_BODY_PAIRS)
        names = {tuple(sorted(pair)) for pair in C.UNREACHABLE_BODY_PAIRS}
        # Pairs that can touch stay tested, so their contact still ends an episode.
        for pair in (("LF_SHANK", "RF_SHANK"), ("LF_WHEEL", "LH_WHEEL"), ("LF_SHANK", "base"),
                     ("LF_THIGH", "RF_THIGH")):
            assert tuple(sorted(pair)) not in names

    def test_unreachable_pairs_never_touch(self):
        from benchmarks.contact_pairs import touching_pairs

        _, counts = touching_pairs(samples=20_000, margin=0.02, seed=7)
        assert not set(counts) & {tuple(sorted(pair)) for pair in C.UNREACHABLE_BODY_PAIRS}

    def test_self_colliding_spawns_are_redrawn(self):
        env = make("push_door", 1024, seed=3)  # ~2% of Table 3's joint draws cross two legs
        contacts = env.sensordata[:, env.collision_sensor_adr] > 0
        assert not contacts.any()
