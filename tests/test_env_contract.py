"""Every registered task honours rsl_rl's VecEnv contract and gymnasium's spaces (a new task is checked
here as soon as it has its registry line; tests/test_example_task.py reuses TestContract)."""

import re

import pytest
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from curiosity_rl.envs import REGISTRY, make
from curiosity_rl.envs.observations import ROBOT_OBS_DIM


@pytest.fixture(params=sorted(REGISTRY))
def task(request):
    return request.param


# The physics and array set-ups the contract holds on: batch with the numpy and the torch step path, and warp
# (torch path, Warp's cpu device) where mujoco_warp is installed.
SIMS = {"batch": {"backend": "batch"}, "batch_torch": {"backend": "batch", "namespace": "torch"},
        "warp": {"backend": "warp", "namespace": "torch"}}


class TestContract:
    @pytest.fixture(params=sorted(SIMS))
    def sim(self, request):
        if request.param == "warp":
            pytest.importorskip("mujoco_warp", reason='the warp backend needs mujoco_warp: pip install -e ".[gpu]"')
        return SIMS[request.param]

    # (policy observation, curiosity state) widths: Table 2 and the 5-dimensional curiosity states of 3.3 and
    # 3.4 for the paper's tasks; other tasks are held to what their observation terms declare.
    EXPECTED_DIMS = {"push_door": (63, 5), "pull_door": (63, 5), "package": (66, 5)}

    def expected_dims(self, task, env) -> tuple[int, int | None]:
        if task in self.EXPECTED_DIMS:
            return self.EXPECTED_DIMS[task]
        return ROBOT_OBS_DIM + sum(t.width for t in env.obs_terms if t.group == "policy"), None

    def test_attributes(self, task, sim):
        env = make(task, 4, seed=0, sim=sim)
        assert isinstance(env, VecEnv)
        assert env.num_envs == 4 and env.num_actions == 16
        assert env.max_episode_length == 400  # 8 s at 50 Hz
        assert env.step_dt == pytest.approx(0.02)
        assert env.unwrapped is env
        assert env.episode_length_buf.shape == (4,) and env.episode_length_buf.dtype == torch.long
        assert isinstance(env.cfg, dict) and env.device == torch.device("cpu")

    def test_observation_groups_and_shapes(self, task, sim):
        env = make(task, 4, seed=0, sim=sim)
        obs = env.get_observations()
        policy_dim, rnd_dim = self.expected_dims(task, env)
        assert isinstance(obs, TensorDict)
        assert obs["policy"].shape == (4, policy_dim)
        assert obs["rnd_state"].shape[0] == 4 and obs["rnd_state"].shape[1] == (rnd_dim or obs["rnd_state"].shape[1])
        assert obs["critic"].shape[1] > obs["policy"].shape[1]
        for key, space in env.single_observation_space.spaces.items():
            assert space.shape == (obs[key].shape[1],)
        assert env.single_action_space.shape == (16,)

    def test_step_returns(self, task, sim):
        env = make(task, 4, seed=0, sim=sim)
        obs, rew, dones, extras = env.step(torch.zeros(4, 16))
        assert isinstance(obs, TensorDict) and obs.batch_size == torch.Size([4])
        assert rew.shape == (4,) and rew.dtype == torch.float32
        assert dones.shape == (4,)
        assert extras["time_outs"].shape == (4,)
        assert all(k.count("/") == 1 for k in extras["log"])
        for value in obs.values():
            assert value.dtype == torch.float32 and torch.isfinite(value).all()

    def test_one_rsl_rl_ppo_iteration(self, task, sim, tmp_path):
        from rsl_rl.runners import OnPolicyRunner

        env = make(task, 4, seed=0, sim=sim)
        train_cfg = {
            "num_steps_per_env": 4, "save_interval": 100, "run_name": "", "logger": "tensorboard",
            "obs_groups": {"actor": ["policy"], "critic": ["critic"], "rnd_state": ["rnd_state"]},
            "actor": {"class_name": "MLPModel", "hidden_dims": [8], "activation": "elu",
                      "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0}},
            "critic": {"class_name": "MLPModel", "hidden_dims": [8], "activation": "elu"},
            "algorithm": {"class_name": "PPO", "num_learning_epochs": 1, "num_mini_batches": 1,
                          "rnd_cfg": {"weight": 1.0, "predictor_hidden_dims": [5, 5], "target_hidden_dims": [5],
                                      "num_outputs": 1, "state_normalization": True}},
        }
        runner = OnPolicyRunner(env, train_cfg, log_dir=None, device="cpu")
        runner.learn(num_learning_iterations=1)
        # RND ran on the task's curiosity state and produced finite intrinsic rewards.
        assert runner.alg.rnd.num_states == env.get_observations()["rnd_state"].shape[1]
        assert torch.isfinite(runner.alg.intrinsic_rewards).all()


def test_unknown_task_lists_known_tasks():
    with pytest.raises(ValueError, match=re.escape(f"known tasks: {sorted(REGISTRY)}")):
        make("open_window", 4)
