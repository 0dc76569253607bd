"""The physics seam (curiosity_rl/envs/sim): backend choice, live arrays, per-env model fields, failed
envs, and the single-env copies that drawing and diagnostics read."""

import mujoco
import numpy as np
import pytest

from curiosity_rl.config import load_task_config
from curiosity_rl.envs import make
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.scene import build_model
from curiosity_rl.envs.sim import BACKENDS, make_simulation


def _sim(num_envs=3, **sim_overrides):
    cfg = load_task_config("push_door")["env"]["sim"]
    cfg.update(nthread=1, **sim_overrides)
    return make_simulation(build_model(DoorEnv.scene_xml, sim=cfg), num_envs, cfg)


def test_unknown_backend_names_the_accepted_ones():
    with pytest.raises(ValueError, match=r"sim.backend must be one of \['batch', 'warp'\], got 'physx'"):
        _sim(backend="physx")
    with pytest.raises(ValueError, match="sim.backend must be one of"):
        make("push_door", 2, seed=0, overrides=["env.sim.backend=physx"])
    assert set(BACKENDS) == {"batch", "warp"}


def test_warp_without_mujoco_warp_says_how_to_install(monkeypatch):
    """The warp backend is optional: it is imported only when chosen (tests/test_sim_warp.py tests it)."""
    import sys

    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # makes `import mujoco_warp` fail
    monkeypatch.delitem(sys.modules, "curiosity_rl.envs.sim.warp", raising=False)
    with pytest.raises(ImportError, match=r'pip install -e "\.\[gpu\]"'):
        _sim(backend="warp")


def test_bound_arrays_are_live_and_per_env():
    sim = _sim()
    qpos, xpos = sim.bind("qpos"), sim.bind("xpos")
    assert qpos.shape == (3, sim.model.nq) and xpos.shape == (3, sim.model.nbody, 3)
    qpos[1, 0] += 0.5  # the base's free joint x
    sim.forward(positions_only=True)
    base = sim.model.body("base").id
    assert xpos[1, base, 0] - xpos[0, base, 0] == pytest.approx(0.5)
    t0 = sim.bind("time").copy()
    assert sim.step(3).size == 0
    assert sim.bind("time") == pytest.approx(t0 + 3 * sim.model.opt.timestep)


def test_expanded_model_field_reaches_its_env_only():
    sim = _sim()
    mass = sim.expand("body_mass")
    base = sim.model.body("base").id
    mass[2, base] += 10.0
    sim.apply_model(np.array([2]))
    model, _ = sim.env_model_and_data(2)
    assert model.body_mass[base] == pytest.approx(sim.model.body_mass[base] + 10.0)
    assert sim.env_model_and_data(0)[0].body_mass[base] == pytest.approx(sim.model.body_mass[base])


def test_failed_envs_are_returned_not_raised(monkeypatch):
    """MuJoCo errors of some envs (mujoco.batch.SimulationError) come back as ids; a NaN state is only a
    MuJoCo warning, which the env itself detects (base_env's instability check)."""
    import mujoco.batch as mjb

    sim = _sim()
    sim.bind("qvel")[1, :] = np.nan
    assert sim.step(1).size == 0
    assert np.isfinite(sim.bind("qpos")[[0, 2]]).all()

    def failing_step(nstep):
        raise mjb.SimulationError(np.array([0, 2]), "mj_stackAlloc: out of memory")
    monkeypatch.setattr(sim._batch, "step", failing_step)
    assert sim.step(2).tolist() == [0, 2]


def test_reset_restores_the_model_defaults():
    sim = _sim()
    qpos = sim.bind("qpos")
    qpos[:, 2] += 1.0
    sim.reset(np.array([0]))
    assert qpos[0] == pytest.approx(sim.model.qpos0) and qpos[1, 2] == pytest.approx(sim.model.qpos0[2] + 1.0)


def test_env_copy_writes_into_given_structs():
    sim = _sim()
    sim.bind("qpos")[1, 0] = 0.25
    model, data = sim.env_model_and_data(1)
    assert data.qpos[0] == pytest.approx(0.25)
    sim.bind("qpos")[1, 0] = -0.5
    same_model, same_data = sim.env_model_and_data(1, model, data)
    assert same_model is model and same_data is data and data.qpos[0] == pytest.approx(-0.5)
    mujoco.mj_forward(model, data)  # a usable MjModel/MjData pair
