"""Bad actions, simulation instability and determinism."""

import numpy as np
import pytest
import torch

from curiosity_rl.envs import make


class TestActions:
    def test_nan_and_inf_actions_name_the_envs(self, door_env):
        actions = torch.zeros(4, 16)
        actions[1, 3] = float("nan")
        actions[3, 0] = float("inf")
        with pytest.raises(ValueError, match=r"NaN or inf in envs \[1, 3\]"):
            door_env.step(actions)

    def test_wrong_shape(self, door_env):
        with pytest.raises(ValueError, match=r"shape \(4, 16\)"):
            door_env.step(torch.zeros(4, 12))

    def test_actions_beyond_limits_are_clipped(self, door_env):
        door_env.step(torch.full((4, 16), 1e6))
        assert np.all(door_env.actions == door_env.action_clip)
        assert np.all(door_env.get_observations()["critic"][:, 41:57].numpy() == pytest.approx(door_env.action_clip))


class TestInstability:
    def test_nan_state_resets_that_env_only(self, door_env):
        env = door_env
        env.step(torch.zeros(4, 16))
        env.qvel[2, 6] = np.nan
        kept = env.episode_length_buf.clone()
        _, rew, dones, extras = env.step(torch.zeros(4, 16))
        assert dones.tolist() == [0, 0, 1, 0] and rew[2] == 0.0
        assert extras["log"]["Metrics/sim_instabilities"] == 1.0
        assert extras["log"]["Episode_Termination/instability"] == 1.0
        assert np.isfinite(env.qpos).all() and np.isfinite(env.qvel).all()
        assert env.episode_length_buf.tolist() == [kept[0] + 1, kept[1] + 1, 0, kept[3] + 1]
        assert env.instability_count == 1

    def test_exploding_velocity_is_caught(self, door_env):
        env = door_env
        env.qvel[1, :] = 1e12
        _, _, dones, extras = env.step(torch.zeros(4, 16))
        assert dones[1] == 1 and extras["log"]["Metrics/sim_instabilities"] >= 1.0
        assert np.isfinite(env.qpos).all()


class TestDeterminism:
    @pytest.mark.parametrize("task", ["push_door", "package"])
    def test_same_seed_same_observations_over_100_steps(self, task):
        envs = [make(task, 4, seed=7) for _ in range(2)]
        gen = torch.Generator().manual_seed(0)
        for _ in range(100):
            actions = torch.randn(4, 16, generator=gen)
            outs = [env.step(actions) for env in envs]
            assert torch.equal(outs[0][0]["policy"], outs[1][0]["policy"])
            assert torch.equal(outs[0][1], outs[1][1]) and torch.equal(outs[0][2], outs[1][2])

    def test_different_seeds_differ(self):
        a, b = make("push_door", 4, seed=1), make("push_door", 4, seed=2)
        assert not torch.equal(a.get_observations()["policy"], b.get_observations()["policy"])
