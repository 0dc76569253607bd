"""The vectorised wheeled-legged robot env, shared by every task (door, package, the example tasks).

All envs live in one simulation of the `envs/sim` seam (`mujoco.batch` on a C thread pool by default);
everything in the step and reset paths works on whole (num_envs, ...) arrays of the simulation's array
namespace (`self.xp`: numpy, or torch on the simulation's device; envs/xp.py). A task is a subclass that
declares, as class attributes, its scene MJCF (`scene_xml`), observation terms, reward terms, randomisation
keys, OOD sweeps and the paper's results, and adds its scene edits, curiosity state, success condition and
terminations through `edit_scene` and the `_task_*` hooks (docs/env.md "Adding a task").

Timing: joint, base and package states come from qpos/qvel (current). Other kinematic quantities (site
and body positions of the door, wheels) and contact sensors are MuJoCo's values of the last physics
substep, i.e. one substep (10 ms) behind, as after any mj_step: recomputing them costs ~10% throughput.
"""

from __future__ import annotations

import copy as copy_module
import functools
import operator
import time
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from curiosity_rl.config import check_task_sections
from curiosity_rl.envs import constants as C
from curiosity_rl.envs import spawn
from curiosity_rl.envs.curriculum import Curricula
from curiosity_rl.envs.exploration_spec import ExplorationSpec, numbered_spec
from curiosity_rl.envs.math_utils import quat_to_mat
from curiosity_rl.envs.motor import MotorParams, configure_actuators, motor_torque
from curiosity_rl.envs.observations import ROBOT_OBS_TERMS, Frames, ObsTerm, in_fov, noise_scale_vector
from curiosity_rl.envs.ood import POSE_SWEEP, Sweep
from curiosity_rl.envs.randomization import ROBOT_RANDOMIZATION, check_randomization, uniform_mean_range
from curiosity_rl.envs.rewards import RewardManager, RewardSchedule, RewardTerm, reward_table
from curiosity_rl.envs.robot_model import STEP_PATH_FIELDS, check_actuator_order, robot_model
from curiosity_rl.envs.scene import build_model
from curiosity_rl.envs.sim import make_simulation
from curiosity_rl.envs.standup_demos import StandUpDemos
from curiosity_rl.envs.terminations import collision_scope, diverged, robot_terminations, scope_is_narrowed
from curiosity_rl.envs.xp import ArrayContext, copy, flatnonzero, mean, to_numpy


class LocoManipEnv(VecEnv):
    """Base env; use `curiosity_rl.envs.make(task, num_envs)` to build one.

    Args:
        cfg: the resolved experiment config (the env reads its `env` section).
        device: torch device of the returned tensors, and where a GPU physics backend (warp) runs; the batch
            backend runs on the CPU.
    """

    task_kind: str = ""  # what the config's env.task.kind must say
    scene_xml: Path | None = None  # the task's scene MJCF (resources/scenes), which includes the robot's
    # The task's observation terms (task points, then privileged critic terms), after ROBOT_OBS_TERMS.
    obs_terms: tuple[ObsTerm, ...] = ()
    # The task's reward terms, beside rewards.ROBOT_REWARD_TERMS; its YAML gives each a weight.
    reward_terms: dict[str, RewardTerm] = {}
    # The task's env.randomization entries, beside randomization.ROBOT_RANDOMIZATION: name -> vector length
    # (None for a scalar [mean, range]).
    randomization_keys: dict[str, int | None] = {}
    # The keys the task adds to env.task, env.rewards, env.terminations and env.noise (beside common.yaml's).
    task_config_keys: dict[str, tuple[str, ...]] = {}
    # The out-of-distribution sweeps (evaluate.py --ood) the task accepts.
    ood_sweeps: dict[str, Sweep] = {"pose": POSE_SWEEP}
    # What the paper reports per task name and reward formulation family (report.py's table).
    paper_results: dict[str, dict[str, str]] = {}

    def __init__(self, cfg: dict, device: str | torch.device = "cpu"):
        self.cfg = copy_module.deepcopy(cfg)
        self.env_cfg = self.cfg["env"]
        ecfg = self.env_cfg
        if ecfg["task"]["kind"] != self.task_kind:
            raise ValueError(f"{type(self).__name__} runs task kind {self.task_kind!r}, "
                             f"config says {ecfg['task']['kind']!r}")
        self.device = torch.device(device)
        self.num_envs = int(ecfg["num_envs"])
        if self.num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {self.num_envs}")
        self.num_actions = C.NUM_ACTIONS
        self.rng = np.random.default_rng(int(ecfg["seed"]))
        self.task_name = ecfg["task"]["name"] or type(self).__name__  # for error messages
        check_randomization(ecfg["randomization"], {**ROBOT_RANDOMIZATION, **self.randomization_keys}, self.task_name)
        check_task_sections(ecfg, self.task_config_keys, self.task_name)

        sim = ecfg["sim"]
        self.decimation = int(sim["decimation"])
        if self.decimation < 1:
            raise ValueError(f"sim.decimation must be >= 1, got {self.decimation}")
        self.model = self.compile_model(ecfg)
        self.step_dt = self.model.opt.timestep * self.decimation
        self.max_episode_length = int(round(ecfg["episode_length_s"] / self.step_dt))
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)

        self._setup_robot(ecfg["control"])
        self.sim = make_simulation(self.model, self.num_envs, sim, self.device)
        # The step path's arrays: numpy (batch) or torch on the simulation's device (envs/xp.py).
        self.arrays = ArrayContext(self.sim.namespace, self.sim.device, self.sim.float_dtype)
        self.xp = self.arrays.xp
        # The observation noise's generator on a GPU (_uniform_noise); None where host draws are used.
        on_gpu = self.arrays.torch and self.arrays.device.type != "cpu"
        self._device_rng = torch.Generator(self.arrays.device).manual_seed(int(ecfg["seed"])) if on_gpu else None
        self._bind()
        self._task_setup()
        self._to_arrays(*STEP_PATH_FIELDS, "default_joint_pos", "terminating_parts")
        self.motor = self.motor.to(self.arrays)

        obs_cfg = ecfg["observations"]
        self.fov_enabled = bool(obs_cfg["fov_enabled"])
        self.fov_half_angle = np.deg2rad(float(obs_cfg["fov_half_angle_deg"]))
        self.distance_clip = float(obs_cfg["distance_clip"])
        noise = ecfg["noise"]
        self.noise_enabled = bool(noise["enabled"])
        terms = ROBOT_OBS_TERMS + tuple(self.obs_terms)
        self.policy_terms = tuple(t for t in terms if t.group == "policy")
        self.critic_terms = tuple(t for t in terms if t.group == "critic")
        self.noise_scale = self.arrays.asarray(noise_scale_vector(self.policy_terms, noise))

        rcfg = ecfg["rewards"]
        self.only_positive_rewards = bool(rcfg["only_positive"])
        params = {k: v for k, v in rcfg.items() if k not in ("weights", "only_positive")}
        params.update(self._task_reward_params())
        self.rewards = RewardManager(rcfg["weights"], reward_table(self.reward_terms), params, self.step_dt,
                                     self.num_envs, task=self.task_name, arrays=self.arrays)
        # The reward schedule, the spawn curricula and the learning iteration they follow (envs/curriculum.py).
        self.curricula = Curricula(self.cfg, self.rewards, self.step_dt)
        self._standing_cos = np.cos(np.deg2rad(float(rcfg["standing_fraction_upright_deg"])))
        self._standing_height = float(rcfg["standing_fraction_height"])

        self.actions = self.arrays.zeros((self.num_envs, self.num_actions))
        self.prev_actions = self.arrays.zeros((self.num_envs, self.num_actions))
        self._prev_joint_vel = self.arrays.zeros((self.num_envs, self.num_actions))
        self.instability_count = 0
        # Callables observer(env, state, terminations, time_outs, done_ids), run every step before the done envs
        # are reset: what diagnostics read of an episode's last step.
        self.step_observers: list = []
        self.step_success = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        # Per env: standing on this step (the biped stance of _standing), and at any step of the episode so far:
        # Metrics/stood_up_rate and evaluate.py's time to stand read them.
        self.step_standing = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        self.has_stood = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        # spawn.rise_practice: whether each episode is cut short after standing up, and its steps since then.
        self.practice_episode = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        self.steps_since_stood = self.arrays.zeros(self.num_envs, dtype=self.arrays.int_dtype())
        self.spawn_xy = np.zeros((self.num_envs, 2))  # the drawn initial pose, for evaluate.py's records
        self.spawn_yaw = np.zeros(self.num_envs)

        self.single_action_space = gym.spaces.Box(-self.action_clip, self.action_clip, (self.num_actions,), np.float32)
        self.reset()
        self.single_observation_space = gym.spaces.Dict({
            group: gym.spaces.Box(-np.inf, np.inf, (value.shape[-1],), np.float32)
            for group, value in self._obs.items()
        })

    # ------------------------------------------------------------------ set-up
    @classmethod
    def compile_model(cls, env_cfg: dict, edit=None) -> mujoco.MjModel:
        """The task's model as its env builds it from a config's `env` section: the scene MJCF, the task's
        scene edits, the sensors its collision scope needs and the `sim` options; `edit` (a function of the
        MjSpec) runs last, for probes that add to the scene."""
        if cls.scene_xml is None:
            raise TypeError(f"{cls.__name__} names no scene_xml (its scene MJCF in resources/scenes)")

        def edit_spec(spec: mujoco.MjSpec) -> None:
            cls.edit_scene(spec, env_cfg["task"])
            if edit is not None:
                edit(spec)

        return build_model(cls.scene_xml, sim=env_cfg["sim"], self_contact_sensors=scope_is_narrowed(env_cfg),
                           edit=edit_spec)

    @classmethod
    def edit_scene(cls, spec: mujoco.MjSpec, task_cfg: dict) -> None:
        """The task's edits of its scene spec before compiling, from the config's `env.task` section."""

    def _setup_robot(self, control: dict) -> None:
        self.action_clip = float(control["action_clip"])
        self.leg_action_scale = float(control["leg_action_scale"])
        self.wheel_action_scale = float(control["wheel_action_scale"])
        self.motor = MotorParams.from_config(control, C.NUM_LEG_JOINTS, len(C.WHEEL_JOINTS))
        check_actuator_order(self.model)
        self.actuator_mode = control["actuator"]
        configure_actuators(self.model, self.actuator_mode, self.motor, C.NUM_LEG_JOINTS)
        self.leg_poses = spawn.leg_poses(control, self.env_cfg["spawn"])  # default and spawn poses (envs/spawn.py)
        self.robot = robot_model(self.model)  # the model's indices, host arrays (envs/robot_model.py)
        # Every field of both is also an env attribute of its name: env.default_joint_pos, env.base_qadr, ...
        vars(self).update(**vars(self.leg_poses), **self.robot.env_attributes())
        self.terminating_parts, self.self_collision_terminates = collision_scope(self.env_cfg["terminations"])

    def _to_arrays(self, *names: str) -> None:
        """Move host constants of the step path (index arrays, masks, vectors) into the env's namespace and
        onto its device; None stays None. A no-op for numpy."""
        for name in names:
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, self.arrays.asarray(value))

    def _bind(self) -> None:
        b = self.sim
        self.qpos, self.qvel, self.ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self.qfrc_applied, self.eq_active = b.bind("qfrc_applied"), b.bind("eq_active")
        self.xpos, self.site_xpos, self.sensordata = b.bind("xpos"), b.bind("site_xpos"), b.bind("sensordata")
        self.actuator_force = b.bind("actuator_force")
        self.geom_friction = b.expand("geom_friction")
        self.body_mass = b.expand("body_mass")

    # ------------------------------------------------------------------ curricula (envs/curriculum.py)
    def set_learning_iteration(self, iteration: int, logged_success: dict[int, float | None] | None = None) -> None:
        """Continue the curricula from a learning iteration (on resume). A gated schedule
        (schedule.ramp_start_success) replays the run's logged success {iteration: Metrics/success_rate}."""
        self.curricula.set_learning_iteration(iteration, logged_success)

    def activate_spawn_curriculum(self) -> None:
        """Training only (train.py): resets draw from the stand-up demos until the curriculum's end, and the
        spawn's joint deviation grows over `spawn.joint_deviation_curriculum`, and `spawn.rise_practice` cuts a
        share of the episodes short over its window; every env is reset now so that the first episodes follow
        them too. Does nothing when none is configured."""
        if self.curricula.activate():
            self.reset()

    # What the curricula decide now, kept on the env for its callers (tests, benchmarks); see Curricula.
    def spawn_curriculum_progress(self) -> float | None:
        return self.curricula.spawn_curriculum_progress()

    def joint_deviation_scale(self) -> float:
        return self.curricula.joint_deviation_scale()

    def rise_practice_share_now(self) -> float:
        return self.curricula.rise_practice_share_now()

    @property
    def reward_schedule(self) -> RewardSchedule:
        return self.curricula.rewards.schedule

    @property
    def standup_demos(self) -> StandUpDemos | None:
        return self.curricula.standup_demos

    @property
    def common_step_counter(self) -> int:
        return self.curricula.common_step_counter

    # ------------------------------------------------------------------ VecEnv API
    @property
    def unwrapped(self) -> "LocoManipEnv":
        return self

    def get_observations(self) -> TensorDict:
        return self._obs

    def reset(self) -> TensorDict:
        """Reset every env; returns the observations."""
        self._reset_envs(self.arrays.asarray(np.arange(self.num_envs)))
        self._obs = self._compute_observations()
        return self._obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Advance all envs by one policy step (decimation physics substeps).

        Args:
            actions: (num_envs, 16) in [-action_clip, action_clip]; values beyond are clipped.

        Returns:
            observations, rewards (num_envs,), dones (num_envs,), extras with "time_outs" and "log".
        """
        start = time.perf_counter()
        actions = self._validate_actions(actions)
        self.curricula.count_step()
        xp = self.xp
        self.prev_actions[:] = self.actions
        self.actions[:] = xp.clip(actions, -self.action_clip, self.action_clip)
        pos_target = self.default_joint_pos + self.arrays.zeros((self.num_envs, 1))
        pos_target[:, : C.NUM_LEG_JOINTS] += self.leg_action_scale * self.actions[:, : C.NUM_LEG_JOINTS]
        vel_target = self.arrays.zeros((self.num_envs, self.num_actions))
        vel_target[:, C.NUM_LEG_JOINTS:] = self.wheel_action_scale * self.actions[:, C.NUM_LEG_JOINTS:]

        failed = self.arrays.zeros(self.num_envs, dtype=self.arrays.bool_dtype())
        if self.actuator_mode == "native":
            self.ctrl[:, : C.NUM_LEG_JOINTS] = pos_target[:, : C.NUM_LEG_JOINTS]
            self.ctrl[:, C.NUM_LEG_JOINTS:] = vel_target[:, C.NUM_LEG_JOINTS:]
            self._physics(self.decimation, failed)
        else:
            for _ in range(self.decimation):
                self.ctrl[:] = motor_torque(pos_target, vel_target, self.qpos[:, self.act_qadr],
                                            self.qvel[:, self.act_dadr], self.motor)
                self._physics(1, failed)

        unstable = failed | diverged(self.qpos, self.qvel, xp)
        state = self._step_state()
        # Per-env task success of this step, before any reset: evaluate.py reads it at episode ends.
        self.step_success = self._task_success(state)
        self.step_standing = self._standing(state)
        self.steps_since_stood += self.has_stood  # counts from the step after the first standing one
        self.has_stood |= self.step_standing
        terminations = self._terminations(state)  # before the rewards: the termination term reads them
        state["terminated"] = functools.reduce(operator.or_, terminations.values())
        rewards = self.rewards.compute(state)
        if self.only_positive_rewards:  # a step's penalties never make ending the episode early pay
            rewards = xp.clip(rewards, 0.0, None)
        rewards[unstable] = 0.0

        self.episode_length_buf += 1
        time_outs = self.episode_length_buf >= self.max_episode_length  # a torch tensor on the PPO device
        time_outs = time_outs.to(self.arrays.device) if self.arrays.torch else time_outs.cpu().numpy()
        time_outs = self.curricula.practice_time_outs(time_outs, self.practice_episode, self.steps_since_stood)
        terminated = state["terminated"] | unstable
        dones = terminated | time_outs
        log = self._step_log(state, unstable)
        done_ids = flatnonzero(dones)
        for observer in self.step_observers:  # diagnostics (curiosity_rl.diagnose); empty in training
            observer(self, state, {**terminations, "instability": unstable}, time_outs, done_ids)
        resets = done_ids.shape[0] > 0
        if resets:
            log.update(self._episode_log(done_ids, state, terminations, time_outs, unstable))
            self._reset_envs(done_ids)
        # Without resets this step the base frames of `state` are still current.
        frames = None if resets else (state["base_pos"], state["base_mat"])
        self._obs = self._compute_observations(frames)
        log["Perf/env_step_ms"] = 1e3 * (time.perf_counter() - start)
        self.curricula.log_step(log)
        extras = {"time_outs": self.arrays.to_torch(time_outs & ~terminated, self.device, torch.bool), "log": log}
        return (self._obs, self.arrays.to_torch(rewards, self.device),
                self.arrays.to_torch(dones, self.device, torch.long), extras)

    def _physics(self, nstep: int, failed) -> None:
        """Step the simulation; mark envs whose simulation raised an error."""
        failed[self.sim.step(nstep)] = True
        self._task_after_physics()

    def _validate_actions(self, actions: torch.Tensor):
        """The actions as an array of the env's namespace and float dtype, checked for shape and finiteness."""
        actions = torch.as_tensor(actions)
        if tuple(actions.shape) != (self.num_envs, self.num_actions):
            raise ValueError(f"actions must have shape ({self.num_envs}, {self.num_actions}), "
                             f"got {tuple(actions.shape)}")
        bad = ~torch.isfinite(actions.detach()).all(dim=1)
        if bool(bad.any()):
            raise ValueError(f"actions contain NaN or inf in envs {torch.nonzero(bad).flatten().tolist()}")
        if self.arrays.torch:
            return actions.detach().to(self.arrays.device, self.arrays.float)
        return actions.detach().cpu().double().numpy()

    # ------------------------------------------------------------------ state, rewards, terminations
    def _base_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) base positions and (N, 3, 3) orientations from the current qpos."""
        q = self.qpos[:, self.base_qadr: self.base_qadr + 7]
        return q[:, :3], quat_to_mat(q[:, 3:7] / self.xp.linalg.vector_norm(q[:, 3:7], axis=1, keepdims=True))

    def _camera_frames(self, base_pos: np.ndarray, base_mat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) camera positions and (N, 3, 3) orientations, from the base pose."""
        return base_pos + base_mat @ self.cam_local_pos, base_mat @ self.cam_local_mat

    def _step_state(self) -> dict:
        """Everything the reward terms, terminations and logs read, for the current step."""
        base_pos, base_mat = self._base_frames()
        joint_pos = self.qpos[:, self.act_qadr]
        joint_vel = self.qvel[:, self.act_dadr]
        state = {
            "base_pos": base_pos,
            "base_mat": base_mat,
            "base_height": copy(base_pos[:, 2]),
            "base_x_up": copy(base_mat[:, 2, 0]),
            "q_shoulders": joint_pos[:, self.shoulder_idx],
            "q_knees": joint_pos[:, self.knee_idx],
            "torque": copy(self.actuator_force),  # of the last substep
            "joint_vel": joint_vel,
            "joint_acc": (joint_vel - self._prev_joint_vel) / self.step_dt,
            "action": self.actions,
            "prev_action": self.prev_actions,
            "robot_contacts": self.sensordata[:, self.collision_sensor_adr] > 0,
        }
        if self.self_contact_sensor_adr is not None:
            # Contacts counted per body: those with the world are all of them minus those with the robot.
            self_contacts = self.sensordata[:, self.self_contact_sensor_adr]
            state["self_contacts"] = self_contacts > 0
            state["world_contacts"] = self.sensordata[:, self.collision_sensor_adr] > self_contacts
            state["non_terminating_contacts"] = state["world_contacts"] & ~self.terminating_parts
        self._prev_joint_vel = joint_vel
        cam_pos, cam_mat = self._camera_frames(base_pos, base_mat)
        state["cam_pos"], state["cam_mat"] = cam_pos, cam_mat
        self._task_state(state)
        return state

    def _terminations(self, state: dict) -> dict:
        """The robot's terminations (envs/terminations.py), then the task's."""
        narrowed = self.self_contact_sensor_adr is not None  # else the paper's scope: any contact
        terms = robot_terminations(state, self.env_cfg["terminations"], self.xp,
                                   self.terminating_parts if narrowed else None, self.self_collision_terminates)
        terms.update(self._task_terminations(state))
        return terms

    def _standing(self, state: dict) -> np.ndarray:
        """Biped stance: base x-axis near vertical, base high, nothing but the wheels touching."""
        return ((state["base_x_up"] > self._standing_cos) & (state["base_height"] > self._standing_height)
                & ~self.xp.any(state["robot_contacts"], axis=1))

    def _step_log(self, state: dict, unstable: np.ndarray) -> dict:
        self.instability_count += int(unstable.sum())
        log = {
            "Metrics/standing_fraction": mean(self.step_standing),
            "Metrics/sim_instabilities": float(unstable.sum()),
        }
        log.update(self._task_step_log(state))
        return log

    def _episode_log(self, ids: np.ndarray, state: dict, terminations: dict, time_outs: np.ndarray,
                     unstable: np.ndarray) -> dict:
        episode_s = self.env_cfg["episode_length_s"]
        log = self.rewards.pop_episode_sums(ids, episode_s)
        log["Metrics/success_rate"] = mean(self.step_success[ids])
        # Episodes that stood at any step: unlike standing_fraction, neither weighted by episode length (long
        # upright episodes) nor bounded by the time a stand-up from four wheels takes.
        log["Metrics/stood_up_rate"] = mean(self.has_stood[ids])
        for name, flags in terminations.items():
            log[f"Episode_Termination/{name}"] = mean(flags[ids])
        log["Episode_Termination/time_out"] = mean(time_outs[ids])
        log["Episode_Termination/instability"] = mean(unstable[ids])
        return log

    # ------------------------------------------------------------------ observations
    def _compute_observations(self, frames: tuple[np.ndarray, np.ndarray] | None = None) -> TensorDict:
        base_pos, base_mat = self._base_frames() if frames is None else frames
        f = Frames(base_pos, base_mat, *self._camera_frames(base_pos, base_mat))
        xp = self.xp
        pieces = [term.fn(self, f) for term in self.policy_terms]
        clean = xp.concat(pieces, axis=1)
        if self.noise_enabled:
            policy = clean + (2.0 * self._uniform_noise(tuple(clean.shape)) - 1.0) * self.noise_scale
        else:
            policy = copy(clean)  # the FOV mask below must not reach the critic's copy
        visible, offset = {}, 0
        for term, value in zip(self.policy_terms, pieces):
            if term.fov:
                visible[term.name] = (in_fov(value, self.fov_half_angle) if self.fov_enabled
                                      else self.arrays.ones(self.num_envs, dtype=self.arrays.bool_dtype()))
                policy[~visible[term.name], offset: offset + term.width] = 0.0
            offset += term.width
        self.visible = visible  # read by the critic terms and the logs
        critic = xp.concat([clean] + [term.fn(self, f) for term in self.critic_terms], axis=1)
        rnd = self._task_rnd_state(f.cam_pos)
        return TensorDict({
            "policy": self._to_torch(policy),
            "critic": self._to_torch(critic),
            "rnd_state": self._to_torch(rnd),
        }, batch_size=[self.num_envs], device=self.device)

    def _to_torch(self, array) -> torch.Tensor:
        return self.arrays.to_torch(array, self.device)

    def _uniform_noise(self, shape: tuple[int, ...]):
        """U(0, 1) float32 draws for the observation noise: the env's numpy generator (float32 draws cost half
        of float64), so that the torch path on the CPU draws what the numpy path draws; torch's own generator
        on a GPU, where a host draw would cross to the device every step."""
        if self._device_rng is not None:
            return torch.rand(shape, generator=self._device_rng, device=self.arrays.device)
        return self.arrays.asarray(self.rng.random(shape, dtype=np.float32), dtype=self.arrays.float32_dtype())

    # ------------------------------------------------------------------ reset and randomisation
    def _reset_envs(self, ids) -> None:
        """Reset the given envs (ids in the env's namespace) to a freshly randomised initial state (Table 3).

        The draws come from the env's numpy generator on the host and are written into the simulation's
        arrays once per field; `qpos` is composed on a host copy. The task hooks get the same ids and write
        their own fields the same way (`self.arrays.asarray`).
        """
        xp, put = self.xp, self.arrays.asarray
        host_ids = to_numpy(ids)
        n = host_ids.shape[0]
        rand = self.env_cfg["randomization"]
        self.sim.reset(ids)
        self.has_stood[ids] = False
        self.steps_since_stood[ids] = 0
        practice = self.curricula.draw_practice_episodes(self.rng, n)
        self.practice_episode[ids] = False if practice is None else self.arrays.asarray(practice)
        # Model fields: global friction, added base mass; the task adds its own.
        self.geom_friction[ids, :, 0] = put(uniform_mean_range(self.rng, rand["friction"], n)[:, None])
        self.body_mass[ids, self.base_id] = put(
            self.base_mass + uniform_mean_range(self.rng, rand["added_base_mass"], n))
        self._task_randomize_model(ids)
        self.sim.apply_model(ids)

        qpos = np.asarray(to_numpy(self.qpos[ids]))  # a host copy (fancy indexing copies)
        # Base xy and yaw, the hind-wheel stance for a share of them (spawn.biped_fraction), joints (envs/spawn.py).
        drawn = spawn.draw_spawn(self.rng, rand, n, self.leg_poses, self.joint_deviation_scale(), self.robot)
        self.spawn_xy[host_ids], self.spawn_yaw[host_ids] = drawn.xy, drawn.yaw
        spawn.write_spawn(qpos, self.robot, drawn)
        self._task_reset_state(ids, qpos)
        # Checked for self-collision high above the scene, where only the robot's own bodies can touch.
        qpos[:, self.base_qadr + 2] = spawn.CHECK_HEIGHT
        self.qpos[ids] = put(qpos)
        self.qvel[ids] = 0.0
        self.sim.forward(ids, positions_only=True)
        # Table 3's +-0.5 rad joint deviation can cross the legs (~2% of draws): redraw those envs' joints,
        # so that spawns follow Table 3 conditioned on being free of self-collision.
        for _ in range(spawn.REDRAWS):
            crossed = to_numpy(xp.any(self.sensordata[ids][:, self.collision_sensor_adr] > 0, axis=1))
            if not crossed.any():
                break
            colliding = put(host_ids[crossed])
            joints = spawn.sample_joints(self.rng, drawn.pose[crossed], rand, self.joint_deviation_scale(), self.robot)
            self.qpos[colliding[:, None], self.act_qadr] = put(joints)
            self.sim.forward(colliding, positions_only=True)
        clearance = float(self.env_cfg["spawn"]["clearance"])  # lower the robot to its lowest wheel this high
        self.qpos[ids, self.base_qadr + 2] += spawn.clearance_lift(self.xpos[ids][:, self.wheel_ids, 2], clearance, xp)
        demo_progress = self.curricula.demo_spawn_progress()
        if demo_progress is not None:  # training's reverse curriculum: the robot from a stand-up demo
            self._spawn_from_demos(ids, demo_progress)
        self.sim.forward(ids)

        self.actions[ids] = 0.0
        self.prev_actions[ids] = 0.0
        self._prev_joint_vel[ids] = 0.0
        self.episode_length_buf[torch.as_tensor(host_ids).to(self.device)] = 0
        self._task_after_reset(ids)

    def _spawn_from_demos(self, ids, progress: float, exact: bool = False) -> None:
        """Put the robot of envs `ids` into states of the stand-up demos (its scene was reset as usual)."""
        put, host_ids = self.arrays.asarray, to_numpy(ids)
        qpos, qvel = self.standup_demos.sample(self.rng, host_ids.shape[0], progress, exact,
                                               self.curricula.standup_frontier)
        self.qpos[ids, self.base_qadr: self.base_qadr + 7] = put(qpos[:, :7])
        self.qpos[ids[:, None], self.act_qadr] = put(qpos[:, 7:])
        self.qvel[ids, self.base_dadr: self.base_dadr + 6] = put(qvel[:, :6])
        self.qvel[ids[:, None], self.act_dadr] = put(qvel[:, 6:])
        self.spawn_xy[host_ids] = qpos[:, :2]

    # ------------------------------------------------------------------ visualisation (play.py)
    def camera_view(self, env_id: int = 0) -> dict:
        """Camera pose and the first FOV-checked task point of one env, in the world frame: apex, axis
        (viewing direction), up, half_angle, target, visible (geometrically inside the cone)."""
        base_pos, base_mat = self._base_frames()
        cam_pos, cam_mat = self._camera_frames(base_pos, base_mat)
        term = next(t for t in self.obs_terms if t.fov)
        rel = to_numpy(term.fn(self, Frames(base_pos, base_mat, cam_pos, cam_mat))[env_id])
        pos, mat = to_numpy(cam_pos[env_id]), to_numpy(cam_mat[env_id])
        return {"apex": pos, "axis": -mat[:, 2], "up": mat[:, 1], "half_angle": self.fov_half_angle,
                "target": pos + mat @ rel, "visible": bool(in_fov(rel[None], self.fov_half_angle)[0])}

    def monitor(self, env_id: int = 0) -> dict:
        """Task quantities of one env worth plotting over an episode (door angles, package distance)."""
        return {}

    def episode_parameters(self) -> dict[str, np.ndarray]:
        """(N,) arrays of what the current episodes' resets drew: spawn pose and the task's scene layout."""
        params = {"base_x": self.spawn_xy[:, 0].copy(), "base_y": self.spawn_xy[:, 1].copy(),
                  "base_yaw": self.spawn_yaw.copy()}
        params.update(self._task_episode_parameters())
        return params

    def _task_episode_parameters(self) -> dict[str, np.ndarray]:
        return {}

    # ------------------------------------------------------------------ task hooks
    def _task_setup(self) -> None:
        pass

    def _task_reward_params(self) -> dict:
        return {}

    def _task_randomize_model(self, ids: np.ndarray) -> None:
        pass

    def _task_reset_state(self, ids: np.ndarray, qpos: np.ndarray) -> None:
        pass

    def _task_after_reset(self, ids: np.ndarray) -> None:
        pass

    def _task_after_physics(self) -> None:
        """Runs after each batch call: every substep with dc_motor, every policy step with native actuators."""

    def _task_state(self, state: dict) -> None:
        raise NotImplementedError

    def _task_rnd_state(self, cam_pos: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def exploration_spec(self) -> ExplorationSpec:
        """Names, units and ranges of the curiosity state (and context) for the exploration snapshots; a
        task overrides it with its own names (envs/exploration_spec.py)."""
        return numbered_spec(int(self._obs["rnd_state"].shape[1]))

    def exploration_context(self, ids: np.ndarray) -> np.ndarray:
        """(len(ids), n) host array of the spec's context dimensions at the current state, for the
        envs `ids` (host indices); none by default."""
        return np.zeros((len(ids), 0), dtype=np.float32)

    def _task_success(self, state: dict) -> np.ndarray:
        raise NotImplementedError

    def _task_terminations(self, state: dict) -> dict:
        return {}

    def _task_step_log(self, state: dict) -> dict:
        return {}
