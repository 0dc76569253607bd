"""The warp physics backend (curiosity_rl/envs/sim/warp.py) on Warp's cpu device, against the batch backend.

Skipped without mujoco_warp (CI): install the `gpu` extra, pip install -e ".[gpu]". Compiling Warp's kernels
for the push-door model took 730 s on a busy 2-core machine the first time (LLVM, cached in ~/.cache/warp;
a new model or buffer size recompiles a few kernels, 5-15 s); with the cache this file took 16 s.

Tolerances: Warp computes in float32, MuJoCo's batch in float64, so trajectories agree to float32 rounding
(1.2e-7 relative) amplified by the contact dynamics. Measured on the push-door model, 4 envs, random PD
targets from the same state: 50 steps (touchdown at ~15 steps) differ by at most 9.4e-6 in qpos and 6.5e-5
in qvel (100 steps: 1e-4 / 2e-3; 200 steps: chaotic, 3e-2 / 0.24). The asserted bounds keep a ~10x margin.
"""

import mujoco
import numpy as np
import pytest
import torch

mjw = pytest.importorskip("mujoco_warp", reason='the warp backend needs mujoco_warp: pip install -e ".[gpu]"')

from curiosity_rl.config import load_task_config  # noqa: E402
from curiosity_rl.envs import make  # noqa: E402
from curiosity_rl.envs.door_env import DoorEnv  # noqa: E402
from curiosity_rl.envs.scene import build_model  # noqa: E402
from curiosity_rl.envs.sim import make_simulation  # noqa: E402
from curiosity_rl.envs.sim.warp import WarpCapacityError, WarpSimulation  # noqa: E402
from tests.conftest import NUM_ENVS, quadruped_env  # noqa: E402

QPOS_TOL, QVEL_TOL = 1e-4, 1e-3  # over PARITY_STEPS steps (measured 9.4e-6, 6.5e-5)
PARITY_STEPS = 50


@pytest.fixture(scope="module")
def model_and_cfg():
    cfg = load_task_config("push_door")["env"]["sim"]
    cfg.update(nthread=1)
    return build_model(DoorEnv.scene_xml, sim=cfg), cfg


def _pair(model_and_cfg, num_envs=4, **warp_overrides):
    model, cfg = model_and_cfg
    return (make_simulation(model, num_envs, cfg),
            make_simulation(model, num_envs, {**cfg, "backend": "warp", **warp_overrides}))


def _run(sims, ctrls):
    for ctrl in ctrls:
        for sim in sims:
            sim.bind("ctrl")[:] = ctrl
            assert sim.step(1).size == 0


def test_arrays_are_live_float32_views(model_and_cfg):
    batch, warp = _pair(model_and_cfg, 3)
    assert isinstance(warp, WarpSimulation) and warp.backend == "warp"
    for field in ("qpos", "qvel", "ctrl", "qfrc_applied", "eq_active", "xpos", "site_xpos", "sensordata",
                  "actuator_force", "geom_xpos", "qfrc_passive", "time"):
        assert warp.bind(field).shape == batch.bind(field).shape, field
        assert warp.bind(field) is warp.bind(field)
    for field in ("geom_friction", "body_mass", "jnt_stiffness", "dof_damping", "body_pos"):
        assert warp.expand(field).shape == batch.expand(field).shape, field
        assert warp.expand(field) == pytest.approx(batch.expand(field), rel=1e-6)
    assert warp.bind("qpos").dtype == np.float32
    qpos, xpos = warp.bind("qpos"), warp.bind("xpos")
    qpos[1, 0] += 0.5
    warp.forward(positions_only=True)
    base = warp.model.body("base").id
    assert xpos[1, base, 0] - xpos[0, base, 0] == pytest.approx(0.5, abs=1e-6)
    t0 = warp.bind("time").copy()
    assert warp.step(3).size == 0
    assert warp.bind("time") == pytest.approx(t0 + 3 * warp.model.opt.timestep, rel=1e-6)
    with pytest.raises(KeyError, match="not a per-world"):
        warp.bind("opt")


def test_same_ctrl_sequence_gives_the_same_trajectory(model_and_cfg):
    """Same model, default state and PD targets on both backends: touchdown and standing within tolerance."""
    batch, warp = _pair(model_and_cfg)
    ctrls = np.random.default_rng(0).uniform(-0.5, 0.5, (PARITY_STEPS, 4, batch.model.nu))
    _run((batch, warp), ctrls)
    model, data = batch.env_model_and_data(0)
    mujoco.mj_forward(model, data)
    assert data.ncon >= 4  # the wheels are on the floor: contacts are part of the comparison
    assert np.abs(warp.bind("qpos") - batch.bind("qpos")).max() < QPOS_TOL
    assert np.abs(warp.bind("qvel") - batch.bind("qvel")).max() < QVEL_TOL
    assert warp.bind("sensordata") == pytest.approx(batch.bind("sensordata"), abs=1e-3)


def test_expanded_mass_changes_its_world_only(model_and_cfg):
    batch, warp = _pair(model_and_cfg)
    base = batch.model.body("base").id
    for sim in (batch, warp):
        sim.expand("body_mass")[2, base] += 10.0
        sim.apply_model(np.array([2]))
    # set_const's derived constants, per world, as mj_setConst computes them for each batch env
    for field in ("body_subtreemass", "dof_invweight0", "body_invweight0", "actuator_acc0"):
        derived = getattr(warp._m, field).numpy()
        for env in (0, 2):
            expected = getattr(batch.env_model_and_data(env)[0], field)
            assert derived[env].reshape(expected.shape) == pytest.approx(expected, rel=1e-4), (field, env)
        assert (derived[[1, 3]] == derived[0]).all(), field
    _run((batch, warp), np.zeros((30, 4, batch.model.nu)))
    qpos = warp.bind("qpos")
    assert (qpos[[1, 3]] == qpos[0]).all()  # the unedited worlds are bitwise alike
    assert np.abs(qpos[2] - qpos[0]).max() > 1e-3  # the heavier robot sank or rocked differently
    # ... as in batch: measured 1.5e-6 (3.1e-5 without apply_model: the bound is tighter than QPOS_TOL)
    assert np.abs(qpos - batch.bind("qpos")).max() < 1e-5
    model, data = warp.env_model_and_data(2)
    assert model.body_mass[base] == pytest.approx(batch.model.body_mass[base] + 10.0, rel=1e-6)
    assert data.qpos == pytest.approx(qpos[2], abs=1e-7)
    assert warp.env_model_and_data(0)[0].body_mass[base] == pytest.approx(batch.model.body_mass[base], rel=1e-6)


def test_forward_and_reset_touch_only_the_given_worlds(model_and_cfg):
    """Warp's kernels run on all worlds; the bound arrays of the others keep their values, as in batch."""
    warp = _pair(model_and_cfg, 3)[1]
    qpos, xpos = warp.bind("qpos"), warp.bind("xpos")
    warp.forward()
    base = warp.model.body("base").id
    before = xpos[:, base].copy()
    qpos[:, 0] += 0.25
    warp.forward(np.array([1]), positions_only=True)
    assert xpos[1, base, 0] == pytest.approx(before[1, 0] + 0.25, abs=1e-6)
    assert (xpos[[0, 2], base] == before[[0, 2]]).all()
    qpos[:, 2] += 1.0
    warp.reset(np.array([0]))
    assert qpos[0] == pytest.approx(warp.model.qpos0, abs=1e-7)
    assert qpos[1, 2] == pytest.approx(warp.model.qpos0[2] + 1.0, abs=1e-6)
    qpos[2, 0] = 0.125
    model, data = warp.env_model_and_data(2)
    qpos[2, 0] = -0.5
    same_model, same_data = warp.env_model_and_data(2, model, data)
    assert same_model is model and same_data is data and data.qpos[0] == pytest.approx(-0.5)
    mujoco.mj_forward(model, data)  # a usable MjModel/MjData pair


def test_buffer_overflow_names_the_key(model_and_cfg):
    model, cfg = model_and_cfg
    for sizes, key in (({"nconmax": 1}, "env.sim.nconmax"), ({"njmax": 8}, "env.sim.njmax")):
        warp = make_simulation(model, 2, {**cfg, "backend": "warp", **sizes})
        with pytest.raises(WarpCapacityError, match=key):
            for _ in range(30):  # the robot touches down at ~15 steps
                warp.step(1)


def test_cuda_device_needs_the_torch_namespace(model_and_cfg, monkeypatch):
    import curiosity_rl.envs.sim.warp as backend

    class FakeCuda:
        is_cuda = True

    monkeypatch.setattr(backend.wp, "get_device", lambda *device: FakeCuda())
    with pytest.raises(ValueError, match="needs env.sim.namespace: torch"):
        _pair(model_and_cfg, 2)


def test_torch_namespace_is_zero_copy_and_steps_like_numpy():
    """namespace torch (wp.to_torch views, what CUDA needs) against numpy views of the same warp worlds: the
    same physics (qpos equal after 20 steps), the env's float32 arithmetic rounded in different orders by numpy and
    torch (measured: rewards 1.4e-7 relative, observations 1.2e-7)."""
    envs = [make("push_door", 3, seed=0, sim={"backend": "warp", "namespace": ns}) for ns in ("numpy", "torch")]
    assert isinstance(envs[1].qpos, torch.Tensor) and envs[1].qpos.dtype == torch.float32
    envs[1].qpos[0, 0] += 0.0  # a live view: writes reach the Warp array
    assert envs[1].qpos.data_ptr() == envs[1].sim._d.qpos.ptr
    actions = torch.as_tensor(np.random.default_rng(0).uniform(-1, 1, (20, 3, 16)), dtype=torch.float32)
    for action in actions:
        (obs_n, rew_n, done_n, _), (obs_t, rew_t, done_t, _) = (env.step(action) for env in envs)
        assert torch.equal(done_t, done_n)
        assert torch.allclose(rew_t, rew_n, rtol=1e-5, atol=1e-7)
        for key in ("policy", "critic", "rnd_state"):
            assert torch.allclose(obs_t[key], obs_n[key], rtol=1e-5, atol=1e-5), key


def test_env_steps_like_the_batch_env():
    """Same seed: the same randomised resets, observations and rewards, then independent resets."""
    envs = [make("push_door", 3, seed=0, noise={"enabled": False}, sim={"backend": backend})
            for backend in ("batch", "warp")]
    obs = [env.reset() for env in envs]
    for key in ("policy", "critic", "rnd_state"):
        assert torch.allclose(obs[1][key], obs[0][key], atol=1e-4), key  # measured 2e-6
    actions = torch.as_tensor(np.random.default_rng(0).uniform(-1, 1, (5, 3, 16)), dtype=torch.float32)
    for action in actions:
        (obs_b, rew_b, done_b, _), (obs_w, rew_w, done_w, _) = (env.step(action) for env in envs)
        assert torch.equal(done_w, done_b)
        assert torch.allclose(rew_w, rew_b, atol=1e-4)
        assert torch.allclose(obs_w["policy"], obs_b["policy"], atol=5e-3)  # measured 3.2e-4 (velocities)
    envs[1]._reset_envs(np.array([1]))
    assert np.isfinite(envs[1].qpos).all() and envs[1].episode_length_buf[1] == 0


@pytest.fixture
def warp_door_env():
    return quadruped_env("push_door", NUM_ENVS, seed=0, noise={"enabled": False}, sim={"backend": "warp"})


def test_eq4_door_torque(warp_door_env):
    env = warp_door_env
    q = np.array([[0.3, 0.2], [1.0, 0.5], [0.0, 0.0], [2.0, 0.7]])
    qd = np.array([[0.5, 1.0], [-0.2, 0.0], [0.0, 2.0], [1.0, -1.0]])
    env.qpos[:, env.door_qadr] = q
    env.qvel[:, env.door_dadr] = qd
    tau_const = -env.qfrc_applied[:, env.door_dadr]
    k, d = env.jnt_stiffness[:, env.door_jnt], env.dof_damping[:, env.door_dadr]
    passive = env.sim.bind("qfrc_passive")
    env.sim.forward()
    total = passive[:, env.door_dadr] + env.qfrc_applied[:, env.door_dadr]
    assert total == pytest.approx(-(tau_const + k * q + d * qd), rel=1e-5, abs=1e-4)


def test_latch_holds_until_the_handle_is_pressed(warp_door_env):
    env = warp_door_env
    env.qfrc_applied[:, env.door_dadr[0]] += 80.0
    handle_dof = env.door_dadr[1]
    env.qfrc_applied[0, handle_dof] += 20.0
    env.step(torch.zeros(4, 16))
    env.step(torch.zeros(4, 16))
    env.qfrc_applied[0, handle_dof] -= 20.0
    assert env.unlocked.tolist() == [True, False, False, False]
    assert env.eq_active[:, env.latch_id].tolist() == [False, True, True, True]
    for _ in range(40):
        env.step(torch.zeros(4, 16))
    assert env.qpos[0, env.door_qadr[0]] > 0.2  # the unlatched door swung open under 80 N m
    assert np.abs(env.qpos[1:, env.door_qadr[0]]).max() < 0.02  # the latched ones did not
