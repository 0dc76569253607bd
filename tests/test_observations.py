"""The observation term table (envs/observations.py): layout, validation, and a task adding a term."""

import numpy as np
import pytest

from curiosity_rl.config import load_task_config
from curiosity_rl.envs import make
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.observations import ROBOT_OBS_DIM, ROBOT_OBS_TERMS, ObsTerm


@pytest.mark.parametrize("task, policy_dim, critic_extra", [("push_door", 63, 7), ("package", 66, 7)])
def test_groups_are_the_terms_in_table_order(task, policy_dim, critic_extra):
    env = make(task, 2, seed=0, sim={"nthread": 1})
    obs = env.get_observations()
    widths = [t.width for t in env.policy_terms]
    assert sum(widths) == policy_dim == obs["policy"].shape[1] == ROBOT_OBS_DIM + 3 * (len(env.policy_terms) - 7)
    assert obs["critic"].shape[1] == policy_dim + critic_extra == policy_dim + sum(t.width for t in env.critic_terms)
    names = [t.name for t in env.policy_terms + env.critic_terms]
    assert len(set(names)) == len(names)
    assert env.policy_terms[: len(ROBOT_OBS_TERMS)] == ROBOT_OBS_TERMS
    assert env.noise_scale.shape == (policy_dim,)


def test_a_term_without_noise_key_or_with_unknown_group_is_refused():
    with pytest.raises(ValueError, match="names its noise key"):
        ObsTerm("x", lambda env, f: None, 1)
    with pytest.raises(ValueError, match="group must be 'policy' or 'critic'"):
        ObsTerm("x", lambda env, f: None, 1, "lin_vel", group="actor")


def test_a_task_adds_a_term_in_one_place():
    """A subclass appending one privileged term gets it at the end of the critic observation."""
    class DoorWithBaseYaw(DoorEnv):
        obs_terms = DoorEnv.obs_terms + (
            ObsTerm("base_xy", lambda env, f: f.base_pos[:, :2], 2, group="critic"),)

    cfg = load_task_config("push_door", overrides=["env.num_envs=2", "env.sim.nthread=1"])
    env = DoorWithBaseYaw(cfg)
    base = make("push_door", 2, seed=0, sim={"nthread": 1})
    critic = env.get_observations()["critic"].numpy()
    assert critic.shape[1] == base.get_observations()["critic"].shape[1] + 2
    np.testing.assert_allclose(critic[:, -2:], env.qpos[:, env.base_qadr: env.base_qadr + 2], atol=1e-6)
