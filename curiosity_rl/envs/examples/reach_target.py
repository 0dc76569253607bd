"""Example task: touch a target point with a front wheel (docs/env.md "Adding a task").

The whole task is this module, its YAML (experiments/examples/reach_target.yaml), its scene
(resources/scenes/reach_target.xml) and its line in envs/registry.py. The robot stands on an empty floor;
every reset draws a target point (`randomization.target_pos`, world x, y, z); the task reward is +1 per
second while a front wheel's centre is within `task.target.radius` of it, which is also the success
condition. Curiosity state: the distance from the nearer front wheel to the target.

Array code of the step path uses the env's namespace (`self.xp`: numpy, or torch on the warp backend) and
writes host draws into the simulation through `self.arrays.asarray` (envs/xp.py), so the task runs on both.
"""

from __future__ import annotations

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.observations import Frames, ObsTerm, camera_point
from curiosity_rl.envs.randomization import uniform_mean_range
from curiosity_rl.envs.rewards import Params, RewardTerm, State, as_float
from curiosity_rl.envs.xp import mean, to_numpy

TARGET_BODY = "target"  # the scene's marker body, moved to each episode's target


def target_reached(s: State, p: Params):
    return as_float(s["wheel_target_dist"] < p["target_radius"])


def _wheel_target_dist(env, f: Frames):
    return env.wheel_target_dist()[:, None]


class ReachTargetEnv(LocoManipEnv):
    """Reach a drawn point with a front wheel."""

    task_kind = "reach_target"
    scene_xml = C.SCENES_DIR / "reach_target.xml"
    obs_terms = (
        camera_point("target", lambda env: env.target_pos, fov=True),
        ObsTerm("wheel_target_dist", _wheel_target_dist, 1, group="critic"),  # privileged
    )
    reward_terms = {"target_reached": RewardTerm(target_reached, "task")}
    randomization_keys = {"target_pos": 3}
    task_config_keys = {"task": ("target",)}

    def _task_setup(self) -> None:
        self.target_radius = float(self.env_cfg["task"]["target"]["radius"])
        if self.target_radius <= 0.0:
            raise ValueError(f"task.target.radius must be > 0 m, got {self.target_radius}")
        self.target_body = self.model.body(TARGET_BODY).id
        self.body_pos = self.sim.expand("body_pos")
        self.target_pos = self.arrays.zeros((self.num_envs, 3))

    def _task_reward_params(self) -> dict:
        return {"target_radius": self.target_radius}

    def _task_randomize_model(self, ids) -> None:
        rand = self.env_cfg["randomization"]
        self.target_pos[ids] = self.arrays.asarray(uniform_mean_range(self.rng, rand["target_pos"], ids.shape[0]))
        self.body_pos[ids, self.target_body] = self.target_pos[ids]  # the marker that play.py shows

    def wheel_target_dist(self):
        """(N,) distance from the nearer front wheel's centre to the target."""
        wheels = self.xpos[:, self.front_wheel_ids]
        return self.xp.min(self.xp.linalg.vector_norm(wheels - self.target_pos[:, None, :], axis=-1), axis=1)

    def _task_state(self, state: dict) -> None:
        state["wheel_target_dist"] = self.wheel_target_dist()

    def _task_rnd_state(self, cam_pos: np.ndarray):
        return self.xp.minimum(self.wheel_target_dist(), self.distance_clip)[:, None]

    def _task_success(self, state: dict):
        return state["wheel_target_dist"] < self.target_radius

    def _task_episode_parameters(self) -> dict[str, np.ndarray]:
        target = np.array(to_numpy(self.target_pos))
        return {f"target_{axis}": target[:, i] for i, axis in enumerate("xyz")}

    def monitor(self, env_id: int = 0) -> dict:
        return {"wheel_target_dist_m": float(self.wheel_target_dist()[env_id])}

    def _task_step_log(self, state: dict) -> dict:
        return {"Metrics/wheel_target_dist": mean(state["wheel_target_dist"])}
