"""The env's array namespace (envs/xp.py): the torch path, run on the batch backend through
torch.from_numpy views, against the numpy path. Same model, seed and actions: observations, rewards and
dones (what PPO sees, float32) agree bit for bit, since both compute in float64 with the same operations and
the same host draws; float64 internals (logged means, norms) agree to 1e-12, as numpy and torch round some
reductions differently in the last bit."""

import numpy as np
import pytest
import torch
from array_api_compat import torch as torch_xp

from curiosity_rl.envs import make
from curiosity_rl.envs.xp import ArrayContext, mean, namespace, to_numpy

TASKS = ["push_door", "pull_door", "package", "reach_target"]


def _trace(task, namespace_name, steps=60, num_envs=8, **overrides):
    env = make(task, num_envs, seed=3, sim={"namespace": namespace_name, "nthread": 1}, **overrides)
    gen = torch.Generator().manual_seed(0)
    out = [env.reset()]
    for _ in range(steps):
        out.append(env.step(1.5 * torch.randn(num_envs, 16, generator=gen)))
    return env, out


def _assert_same(numpy_trace, torch_trace):
    first_n, first_t = numpy_trace[0], torch_trace[0]
    for key in ("policy", "critic", "rnd_state"):
        assert torch.equal(first_n[key], first_t[key]), key
    dones = 0
    for i, ((obs_n, rew_n, done_n, ext_n), (obs_t, rew_t, done_t, ext_t)) in enumerate(
            zip(numpy_trace[1:], torch_trace[1:])):
        for key in ("policy", "critic", "rnd_state"):
            assert torch.equal(obs_n[key], obs_t[key]), (i, key)
        assert torch.equal(rew_n, rew_t) and torch.equal(done_n, done_t), i
        assert torch.equal(ext_n["time_outs"], ext_t["time_outs"]), i
        logs_n = {k: v for k, v in ext_n["log"].items() if not k.startswith("Perf/")}
        logs_t = {k: v for k, v in ext_t["log"].items() if not k.startswith("Perf/")}
        assert logs_n.keys() == logs_t.keys(), i
        assert logs_t == pytest.approx(logs_n, rel=1e-12, abs=1e-15), i  # means: numpy sums pairwise, torch not
        dones += int(done_n.sum())
    return dones


@pytest.mark.parametrize("task", TASKS)
def test_torch_path_steps_exactly_like_numpy(task):
    env_n, numpy_trace = _trace(task, "numpy")
    env_t, torch_trace = _trace(task, "torch")
    assert env_n.xp is np and env_t.xp is torch_xp
    assert isinstance(env_t.qpos, torch.Tensor) and env_t.qpos.dtype == torch.float64
    assert _assert_same(numpy_trace, torch_trace) > 0  # resets happened on the way
    assert env_n.episode_parameters().keys() == env_t.episode_parameters().keys()
    for key, values in env_n.episode_parameters().items():
        np.testing.assert_array_equal(env_t.episode_parameters()[key], values, err_msg=key)
    assert env_t.monitor(1) == pytest.approx(env_n.monitor(1), rel=1e-12)


def test_torch_path_with_dc_motors_quadruped_spawns_and_clipped_rewards():
    overrides = dict(control={"actuator": "dc_motor"}, rewards={"only_positive": True}, spawn={"biped_fraction": 0.5},
                     terminations={"package_unsupported_grace_s": 0.1})
    assert _assert_same(_trace("package", "numpy", **overrides)[1], _trace("package", "torch", **overrides)[1]) > 0


def test_torch_views_share_the_simulation_memory():
    env = make("push_door", 2, seed=0, sim={"namespace": "torch", "nthread": 1})
    env.qpos[1, 0] = 0.25
    _, data = env.sim.env_model_and_data(1)
    assert data.qpos[0] == 0.25  # the tensor is the simulation's memory, not a copy


def test_unknown_namespace_names_the_accepted_ones():
    with pytest.raises(ValueError, match=r"sim.namespace must be one of \['numpy', 'torch'\], got 'jax'"):
        make("push_door", 2, seed=0, sim={"namespace": "jax"})


def test_array_context():
    host = ArrayContext("numpy")
    assert host.zeros(3).dtype == np.float64 and host.asarray([1, 2]).dtype.kind == "i"
    dev = ArrayContext("torch", "cpu", np.float32)
    assert dev.asarray(np.ones(2)).dtype == torch.float32 and dev.asarray(np.arange(2)).dtype == torch.int64
    assert dev.zeros((2, 3), dtype=torch.bool).dtype == torch.bool
    assert torch.equal(host.to_torch(np.array([0.5, 1.5]), "cpu"), torch.tensor([0.5, 1.5]))
    assert namespace(np.ones(1)) is np and namespace(np.ones(1), torch.ones(1)) is torch_xp
    assert mean(torch.tensor([True, False, False, True])) == 0.5 and mean(np.array([True, False])) == 0.5
    np.testing.assert_array_equal(to_numpy(torch.tensor([1.0, 2.0])), [1.0, 2.0])
    with pytest.raises(ValueError, match="array namespace must be one of"):
        ArrayContext("cupy")


def test_training_on_the_torch_path(tmp_path):
    from curiosity_rl import train as T
    from tests.test_train import TINY, _rows

    args = ["--run-dir", str(tmp_path), *TINY, "--task", "package", "--max-iterations", "2",
            "--set", "env.sim.namespace=torch", "--set", "env.episode_length_s=0.1"]
    assert T.main(args) == 0
    rows = _rows(tmp_path / "package" / "curiosity_cw100_seed0")
    assert len(rows) == 2 and float(rows[1]["Metrics/success_rate"]) == 0.0


def test_gpu_profile_runs_warp_on_the_torch_path():
    from curiosity_rl import train as T

    cfg = T.resolve_config(T.build_parser().parse_args(["--task", "push_door", "--profile", "gpu"]))
    assert cfg["env"]["sim"]["backend"] == "warp" and cfg["env"]["sim"]["namespace"] == "torch"
    assert cfg["run"]["device"] == "cuda" and cfg["env"]["num_envs"] == 4096
