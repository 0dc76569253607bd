"""Push and pull door tasks (paper 3.1-3.3, A.1 "Door Model", Fig. 7).

The door is latched (an equality constraint holds the hinge at 0) until the handle is pressed beyond
`unlock_threshold` once; it then stays unlocked for the rest of the episode. Hinge and handle receive
eq. (4), tau = tau_const + k q + d q_dot, opposing opening: k and d as MuJoCo joint stiffness (spring
reference 0) and damping, evaluated implicitly at every substep, and tau_const as a constant applied
generalised force.

The door's settings are experiments/door.yaml's (push_door.yaml and pull_door.yaml extend it); this module
holds the rest of the task: scene edits, observation and reward terms, randomisation, OOD sweep.
"""

from __future__ import annotations

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.exploration_spec import ExplorationSpec, door_spec
from curiosity_rl.envs.observations import Frames, ObsTerm, camera_point
from curiosity_rl.envs.ood import Sweep
from curiosity_rl.envs.randomization import uniform_mean_range
from curiosity_rl.envs.rewards import Params, RewardTerm, State, as_float, distance_kernel
from curiosity_rl.envs.scene import add_hooks
from curiosity_rl.envs.xp import copy, mean, namespace, to_numpy

AJAR_RAD = 0.5  # hinge angle past which `Metrics/door_ajar` counts a door as opened, short of success


# ---------------------------------------------------------------- scene
def set_hinge_direction(spec: mujoco.MjSpec, opens: str) -> None:
    """door.xml is a push door (opens away from the robot); a pull door's positive hinge angle swings the
    free edge towards the robot (-x)."""
    if opens not in ("push", "pull"):
        raise ValueError(f"task.door.opens must be 'push' or 'pull', got {opens!r}")
    if opens == "pull":
        spec.joint(C.DOOR_HINGE).axis = [0.0, 0.0, 1.0]


def set_handle_standoff(spec: mujoco.MjSpec, standoff: float) -> None:
    """Place the lever `standoff` m off the door face; the shaft spans the distance (door.xml's layout:
    face at x = -DOOR_HALF_THICKNESS of the door frame, lever C.LEVER_OFFSET in front of the handle frame)."""
    if not 2 * C.LEVER_RADIUS <= standoff <= 0.2:
        raise ValueError(f"task.door.handle_standoff must lie in [{2 * C.LEVER_RADIUS}, 0.2] m, got {standoff}")
    handle = spec.body(C.DOOR_HANDLE_BODY)
    x = -(C.DOOR_HALF_THICKNESS + standoff - C.LEVER_OFFSET)
    handle.pos = [x, handle.pos[1], handle.pos[2]]
    spec.geom("handle_shaft").fromto = [standoff - C.LEVER_OFFSET, 0.0, 0.0, -C.LEVER_OFFSET, 0.0, 0.0]


# ---------------------------------------------------------------- reward terms (Table 1, A.3.1)
def door_opened(s: State, p: Params):
    lo, hi = p["success_range"]
    return as_float((s["q_hinge"] > lo) & (s["q_hinge"] < hi))


def dense_wheel_handle(s: State, p: Params):
    return distance_kernel(s["wheel_handle_dist"], p["dense_distance_scale"])


def dense_handle_angle(s: State, p: Params):
    return s["q_handle"]


def dense_hinge_angle(s: State, p: Params):
    return namespace(s["q_hinge"]).clip(s["q_hinge"], 0.0, p["dense_hinge_clip"])


# ---------------------------------------------------------------- OOD sweep (Fig. 9)
def _handle_height_overrides(cfg: dict, level: float) -> list[str]:
    return [f"env.randomization.handle_height=[{cfg['env']['randomization']['handle_height'][0]}, {level}]"]


HANDLE_HEIGHT_SWEEP = Sweep(_handle_height_overrides, (0.0, 0.1, 0.2, 0.3, 0.4),
                            "handle height range (m), centred on 1.0 m")


# ---------------------------------------------------------------- observation terms (Table 2)
def _base_height(env, f: Frames):
    return f.base_pos[:, 2:3]


def _door_joint_pos(env, f: Frames):
    return env.qpos[:, env.door_qadr]


def _door_joint_vel(env, f: Frames):
    return env.qvel[:, env.door_dadr]


def _unlocked(env, f: Frames):
    return env.xp.astype(env.unlocked[:, None], env.arrays.float)


def _handle_visible(env, f: Frames):
    return env.xp.astype(env.visible["handle"][:, None], env.arrays.float)


class DoorEnv(LocoManipEnv):
    """Open a door: +1 per second while 1.5 < q_hinge < 2.1 (eq. 2)."""

    task_kind = "door"
    scene_xml = C.SCENES_DIR / "door.xml"
    obs_terms = (
        # Table 2's door observations: the handle marker (FOV-masked, A.2) and its initial position, which
        # the robot keeps by localisation and is never masked.
        camera_point("handle", lambda env: env.site_xpos[:, env.marker_site], fov=True),
        camera_point("handle_initial", lambda env: env.initial_marker, fov=False),
        # Privileged, critic only.
        ObsTerm("base_height", _base_height, 1, group="critic"),
        ObsTerm("door_joint_pos", _door_joint_pos, 2, group="critic"),  # hinge, handle
        ObsTerm("door_joint_vel", _door_joint_vel, 2, group="critic"),
        ObsTerm("door_unlocked", _unlocked, 1, group="critic"),
        ObsTerm("handle_visible", _handle_visible, 1, group="critic"),
    )
    reward_terms = {
        "door_opened": RewardTerm(door_opened, "task"),
        "dense_wheel_handle": RewardTerm(dense_wheel_handle, "dense"),
        "dense_handle_angle": RewardTerm(dense_handle_angle, "dense"),
        "dense_hinge_angle": RewardTerm(dense_hinge_angle, "dense"),
    }
    randomization_keys = {"door_tau_const": 2, "door_stiffness": 2, "door_damping": 2,  # [hinge, handle]
                          "handle_height": None}
    task_config_keys = {"task": ("door",), "rewards": ("dense_hinge_clip",)}
    ood_sweeps = {**LocoManipEnv.ood_sweeps, "handle_height": HANDLE_HEIGHT_SWEEP}
    # The paper's 4.1, A.3.1, Figs. 4 and 8.
    paper_results = {
        "push_door": {"curiosity": "best policy 99%", "dense": "91% average", "sparse": "not learned (stands still)"},
        "pull_door": {"curiosity": "best policy 92%", "dense": "not learned", "sparse": "not learned (stands still)"},
    }

    @classmethod
    def edit_scene(cls, spec: mujoco.MjSpec, task_cfg: dict) -> None:
        door = task_cfg["door"]
        if door["hooks"]:
            add_hooks(spec)
        set_hinge_direction(spec, door["opens"])
        set_handle_standoff(spec, float(door["handle_standoff"]))

    def _task_setup(self) -> None:
        m = self.model
        door = self.env_cfg["task"]["door"]
        self.success_range = tuple(float(v) for v in door["success_range"])
        self.unlock_threshold = float(door["unlock_threshold"])
        hinge, handle = m.joint(C.DOOR_HINGE), m.joint(C.DOOR_HANDLE)
        self.door_jnt = np.array([hinge.id, handle.id])
        self.door_qadr = m.jnt_qposadr[self.door_jnt]
        self.door_dadr = m.jnt_dofadr[self.door_jnt]
        if not 0.0 < self.unlock_threshold < float(handle.range[1]):
            raise ValueError(f"task.door.unlock_threshold must lie in (0, {float(handle.range[1])}) rad, "
                             f"the handle's range; got {self.unlock_threshold}")
        self.latch_id = m.equality(C.DOOR_LATCH).id
        self.handle_body = m.body(C.DOOR_HANDLE_BODY).id
        self.marker_site = m.site(C.HANDLE_MARKER_SITE).id
        self.jnt_stiffness = self.sim.expand("jnt_stiffness")
        self.dof_damping = self.sim.expand("dof_damping")
        self.body_pos = self.sim.expand("body_pos")
        self._to_arrays("door_jnt", "door_qadr", "door_dadr")
        self.unlocked = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        self.initial_marker = self.arrays.zeros((self.num_envs, 3))

    def _task_reward_params(self) -> dict:
        return {"success_range": self.success_range, "unlock_threshold": self.unlock_threshold}

    def _task_randomize_model(self, ids) -> None:
        rand, put = self.env_cfg["randomization"], self.arrays.asarray
        n = ids.shape[0]
        self.jnt_stiffness[ids[:, None], self.door_jnt] = put(uniform_mean_range(self.rng, rand["door_stiffness"], n))
        self.dof_damping[ids[:, None], self.door_dadr] = put(uniform_mean_range(self.rng, rand["door_damping"], n))
        self.body_pos[ids, self.handle_body, 2] = put(uniform_mean_range(self.rng, rand["handle_height"], n))
        self._tau_const = put(uniform_mean_range(self.rng, rand["door_tau_const"], n))

    def _task_reset_state(self, ids, qpos: np.ndarray) -> None:
        qpos[:, to_numpy(self.door_qadr)] = 0.0
        # Constant torque offset of eq. (4), opposing opening (positive joint angles open).
        self.qfrc_applied[ids[:, None], self.door_dadr] = -self._tau_const
        self.unlocked[ids] = False
        self.eq_active[ids, self.latch_id] = 1.0

    def _task_after_reset(self, ids) -> None:
        # The handle marker's world position at reset: a static point the robot keeps localising (A.1).
        self.initial_marker[ids] = self.site_xpos[ids, self.marker_site]

    def _task_after_physics(self) -> None:
        newly = (self.qpos[:, self.door_qadr[1]] > self.unlock_threshold) & ~self.unlocked
        self.unlocked |= newly  # unconditional: no host sync on a GPU
        self.eq_active[newly, self.latch_id] = 0

    def _task_state(self, state: dict) -> None:
        marker = self.site_xpos[:, self.marker_site]
        xp = self.xp
        state["q_hinge"] = copy(self.qpos[:, self.door_qadr[0]])
        state["q_handle"] = copy(self.qpos[:, self.door_qadr[1]])
        state["marker_pos"] = marker
        wheels = self.xpos[:, self.front_wheel_ids]
        state["wheel_handle_dist"] = xp.min(xp.linalg.vector_norm(wheels - marker[:, None, :], axis=-1), axis=1)

    def _task_rnd_state(self, cam_pos):
        xp = self.xp
        dist = xp.linalg.vector_norm(self.site_xpos[:, self.marker_site] - cam_pos, axis=1)
        return xp.concat([self.qpos[:, self.door_qadr], self.qvel[:, self.door_dadr],
                          xp.minimum(dist, self.distance_clip)[:, None]], axis=1)

    def exploration_spec(self) -> ExplorationSpec:
        hinge_max, handle_max = (float(v) for v in self.model.jnt_range[to_numpy(self.door_jnt), 1])
        return door_spec(hinge_max, handle_max, float(self.distance_clip))

    def _task_success(self, state: dict):
        lo, hi = self.success_range
        return (state["q_hinge"] > lo) & (state["q_hinge"] < hi)

    def _task_episode_parameters(self) -> dict[str, np.ndarray]:
        return {"handle_height": np.array(to_numpy(self.initial_marker[:, 2]))}  # world height of the handle marker

    def monitor(self, env_id: int = 0) -> dict:
        return {"door_hinge_rad": float(self.qpos[env_id, self.door_qadr[0]]),
                "door_handle_rad": float(self.qpos[env_id, self.door_qadr[1]]),
                "door_unlocked": float(self.unlocked[env_id])}

    def _task_step_log(self, state: dict) -> dict:
        hinge = state["q_hinge"]
        # How far doors are opened, short of success: a pull that stalls shows here first (docs/results/pull_door.md).
        return {"Metrics/door_unlocked": mean(self.unlocked),
                "Metrics/marker_visible": mean(self.visible["handle"]),
                "Metrics/door_hinge_rad": mean(hinge),
                "Metrics/door_ajar": mean(hinge > AJAR_RAD)}
