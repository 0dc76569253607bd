"""Package task (paper 3.4): move the package from the table into the bin; +1 per second while the
package is in or above the bin (eq. 3).

The package's settings are experiments/package.yaml's; this module holds the rest of the task: observation
and reward terms, randomisation, terminations, OOD sweep.
"""

from __future__ import annotations

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.exploration_spec import ExplorationSpec, package_spec
from curiosity_rl.envs.observations import Frames, ObsTerm, camera_point
from curiosity_rl.envs.ood import Sweep
from curiosity_rl.envs.randomization import uniform_mean_range
from curiosity_rl.envs.rewards import Params, RewardTerm, State, as_float, distance_kernel, squared_norm
from curiosity_rl.envs.xp import copy, to_numpy


# ---------------------------------------------------------------- reward terms (Table 1, A.3.1)
def package_delivered(s: State, p: Params):
    return as_float(s["package_in_bin"])


def table_contact_force(s: State, p: Params):
    return -squared_norm(s["table_force"])


def package_velocity(s: State, p: Params):
    return -squared_norm(s["package_vel"])


def dense_right_wheel_package(s: State, p: Params):
    return distance_kernel(s["right_wheel_package_dist"], p["dense_distance_scale"])


def dense_left_wheel_package(s: State, p: Params):
    return distance_kernel(s["left_wheel_package_dist"], p["dense_distance_scale"])


def dense_package_bin(s: State, p: Params):
    return distance_kernel(s["package_bin_dist"], p["dense_distance_scale"])


# ---------------------------------------------------------------- OOD sweep (Fig. 9)
def _package_bin_overrides(cfg: dict, level: float) -> list[str]:
    return [f"env.randomization.package_xy=[0.0, {level}]", f"env.randomization.bin_xy=[0.0, {level}]"]


PACKAGE_BIN_SWEEP = Sweep(_package_bin_overrides, (0.0, 0.1, 0.2, 0.3, 0.4),
                          "package and bin position range (m), x and y")


# ---------------------------------------------------------------- observation terms (Table 2)
def _base_height(env, f: Frames):
    return f.base_pos[:, 2:3]


def _package_vel(env, f: Frames):
    return env.qvel[:, env.package_dadr: env.package_dadr + 3]


def _support_contacts(env, f: Frames):
    return env.xp.astype(env.sensordata[:, env.support_adr] > 0, env.arrays.float)  # table, left wheel, right wheel


class PackageEnv(LocoManipEnv):
    """Grab, move and drop a package into a bin."""

    task_kind = "package"
    scene_xml = C.SCENES_DIR / "package.xml"
    obs_terms = (
        # Table 2's package observations; FOV-masked only if observations.fov_enabled (off in the paper, A.2).
        camera_point("package", lambda env: env.qpos[:, env.package_qadr: env.package_qadr + 3], fov=True),
        camera_point("table", lambda env: env.site_xpos[:, env.sites[C.TABLE_SITE]], fov=True),
        camera_point("bin", lambda env: env.site_xpos[:, env.sites[C.BIN_SITE]], fov=True),
        # Privileged, critic only.
        ObsTerm("base_height", _base_height, 1, group="critic"),
        ObsTerm("package_vel", _package_vel, 3, group="critic"),
        ObsTerm("support_contacts", _support_contacts, 3, group="critic"),
    )
    reward_terms = {
        "package_delivered": RewardTerm(package_delivered, "task"),
        "table_contact_force": RewardTerm(table_contact_force, "shaping"),
        "package_velocity": RewardTerm(package_velocity, "shaping"),
        "dense_right_wheel_package": RewardTerm(dense_right_wheel_package, "dense"),
        "dense_left_wheel_package": RewardTerm(dense_left_wheel_package, "dense"),
        "dense_package_bin": RewardTerm(dense_package_bin, "dense"),
    }
    randomization_keys = {"package_mass": None, "package_xy": None, "bin_xy": None}  # xy: x and y alike
    task_config_keys = {"task": ("package",), "terminations": ("package_unsupported", "package_unsupported_grace_s")}
    ood_sweeps = {**LocoManipEnv.ood_sweeps, "package_bin": PACKAGE_BIN_SWEEP}
    # The paper's 4.1, A.3.1, Figs. 4 and 8.
    paper_results = {"package": {"curiosity": "best policy 99%", "dense": "not learned",
                                 "sparse": "not learned (stands still)"}}

    def _task_setup(self) -> None:
        m = self.model
        pcfg = self.env_cfg["task"]["package"]
        self.bin_height = float(pcfg["bin_height"])
        self.near_bin_margin = float(pcfg["near_bin_margin"])
        self.package_id = m.body(C.PACKAGE_BODY).id
        self.package_qadr = m.jnt_qposadr[m.joint(C.PACKAGE_FREE_JOINT).id]
        self.package_dadr = m.jnt_dofadr[m.joint(C.PACKAGE_FREE_JOINT).id]
        self.package_qpos0 = np.array(m.qpos0[self.package_qadr: self.package_qadr + 7])
        self.package_mass_nominal = float(m.body_mass[self.package_id])
        self.sites = {name: m.site(name).id for name in (C.PACKAGE_SITE, C.PACKAGE_LEFT_SITE, C.PACKAGE_RIGHT_SITE,
                                                          C.TABLE_SITE, C.BIN_SITE)}
        # Inner half-size of the bin: its floor's half-size less the wall thickness.
        floor, wall = m.geom("bin_floor"), m.geom("bin_wall_front")
        self.bin_inner_half = float(floor.size[0] - 2 * wall.size[0])
        self.support_adr = np.array([self._sensor_adr[C.PACKAGE_TABLE_SENSOR]]
                                    + [self._sensor_adr[s] for s in C.PACKAGE_WHEEL_SENSORS])
        adr = self._sensor_adr[C.ROBOT_TABLE_FORCE_SENSOR]
        self.table_force_adr = np.arange(adr, adr + 3)
        # Where the OOD sweep (randomization.package_xy / bin_xy) may put the package and the bin.
        table_top = m.geom("table_top")
        table_centre = np.array(m.body(C.TABLE_BODY).pos[:2]) + np.array(table_top.pos[:2])
        self.table_top_xy = np.stack([table_centre - table_top.size[:2], table_centre + table_top.size[:2]])
        self.bin_id = m.body(C.BIN_BODY).id
        self.bin_pos0 = np.array(m.body_pos[self.bin_id])
        # The bin stays on its side of the table, its walls clear of the table top in y.
        side = np.sign(self.bin_pos0[1] - table_centre[1])
        self.bin_y_limit = (side, table_centre[1] + side * (table_top.size[1] + float(floor.size[1])))
        self.body_pos = self.sim.expand("body_pos")
        self._to_arrays("support_adr", "table_force_adr")
        self.package_start = np.zeros((self.num_envs, 2))  # host: evaluate.py's records
        self.unsupported_grace_steps = self._grace_steps(self.env_cfg["terminations"]["package_unsupported_grace_s"])
        # consecutive unsupported steps, away from the bin
        self.unsupported_steps = self.arrays.zeros(self.num_envs, dtype=self.arrays.int_dtype())

    def _grace_steps(self, grace_s) -> int:
        """Policy steps the package may stay unsupported before the episode ends (0: ends at the first)."""
        if isinstance(grace_s, bool) or not isinstance(grace_s, (int, float)) or not 0 <= grace_s <= 1:
            raise ValueError(f"env.terminations.package_unsupported_grace_s must be a number of seconds in "
                             f"[0, 1], got {grace_s!r}")
        return int(round(float(grace_s) / self.step_dt))

    def _task_randomize_model(self, ids) -> None:
        rand, n = self.env_cfg["randomization"], ids.shape[0]
        self.body_mass[ids, self.package_id] = self.arrays.asarray(
            uniform_mean_range(self.rng, rand["package_mass"], n))
        bin_xy = self.bin_pos0[:2] + uniform_mean_range(self.rng, rand["bin_xy"], (n, 2))
        side, limit = self.bin_y_limit
        bin_xy[:, 1] = side * np.maximum(side * bin_xy[:, 1], side * limit)
        self.body_pos[ids, self.bin_id, :2] = self.arrays.asarray(bin_xy)

    def _task_reset_state(self, ids, qpos: np.ndarray) -> None:
        n = ids.shape[0]
        qpos[:, self.package_qadr: self.package_qadr + 7] = self.package_qpos0
        offset = uniform_mean_range(self.rng, self.env_cfg["randomization"]["package_xy"], (n, 2))
        # Centre kept over the table top: a package beyond its edge would just fall.
        qpos[:, self.package_qadr: self.package_qadr + 2] = np.clip(
            self.package_qpos0[:2] + offset, self.table_top_xy[0], self.table_top_xy[1])
        self.package_start[to_numpy(ids)] = qpos[:, self.package_qadr: self.package_qadr + 2]
        self.unsupported_steps[ids] = 0

    def _bin_offsets(self, package_pos):
        return package_pos - self.site_xpos[:, self.sites[C.BIN_SITE]]

    def _task_state(self, state: dict) -> None:
        xp, norm = self.xp, self.xp.linalg.vector_norm
        package = copy(self.qpos[:, self.package_qadr: self.package_qadr + 3])
        offset = self._bin_offsets(package)
        horizontal = xp.max(xp.abs(offset[:, :2]), axis=1)
        state["package_pos"] = package
        state["package_vel"] = copy(self.qvel[:, self.package_dadr: self.package_dadr + 3])
        state["package_in_bin"] = ((horizontal < self.bin_inner_half) & (offset[:, 2] > 0)
                                   & (offset[:, 2] < self.bin_height))
        state["package_near_bin"] = horizontal < self.bin_inner_half + self.near_bin_margin
        state["package_supported"] = xp.any(self.sensordata[:, self.support_adr] > 0, axis=1)
        state["table_force"] = self.sensordata[:, self.table_force_adr]  # fancy indexing copies
        wheels = self.xpos[:, self.front_wheel_ids]  # LF, RF
        state["left_wheel_package_dist"] = norm(wheels[:, 0] - self.site_xpos[:, self.sites[C.PACKAGE_LEFT_SITE]],
                                                axis=1)
        state["right_wheel_package_dist"] = norm(wheels[:, 1] - self.site_xpos[:, self.sites[C.PACKAGE_RIGHT_SITE]],
                                                 axis=1)
        state["package_bin_dist"] = norm(offset, axis=1)

    def _task_rnd_state(self, cam_pos):
        xp, norm = self.xp, self.xp.linalg.vector_norm
        package = self.qpos[:, self.package_qadr: self.package_qadr + 3]
        d_pb = norm(self._bin_offsets(package), axis=1)
        d_cp = norm(package - cam_pos, axis=1)
        return xp.concat([self.qvel[:, self.package_dadr: self.package_dadr + 3],
                          xp.minimum(d_pb, self.distance_clip)[:, None],
                          xp.minimum(d_cp, self.distance_clip)[:, None]], axis=1)

    def exploration_spec(self) -> ExplorationSpec:
        start_to_bin = float(np.linalg.norm(self.bin_pos0[:2] - self.package_qpos0[:2]))
        return package_spec(start_to_bin, float(self.distance_clip))

    def exploration_context(self, ids: np.ndarray) -> np.ndarray:
        """[displacement of the package from its start along the start-to-bin direction (horizontal),
        package height] of the envs `ids`."""
        package = np.asarray(to_numpy(self.qpos[ids, self.package_qadr: self.package_qadr + 3]), dtype=np.float64)
        bin_xy = np.asarray(to_numpy(self.body_pos[ids, self.bin_id, :2]), dtype=np.float64)
        start = self.package_start[ids]
        towards = bin_xy - start
        towards /= np.maximum(np.linalg.norm(towards, axis=1, keepdims=True), 1e-9)
        moved = np.sum((package[:, :2] - start) * towards, axis=1)
        return np.stack([moved, package[:, 2]], axis=1).astype(np.float32)

    def _task_episode_parameters(self) -> dict[str, np.ndarray]:
        bin_xy = np.array(to_numpy(self.body_pos[:, self.bin_id, :2]))
        return {"package_x": self.package_start[:, 0].copy(), "package_y": self.package_start[:, 1].copy(),
                "bin_x": bin_xy[:, 0], "bin_y": bin_xy[:, 1]}

    def monitor(self, env_id: int = 0) -> dict:
        package = to_numpy(self.qpos[env_id, self.package_qadr: self.package_qadr + 3])
        bin_site = to_numpy(self.site_xpos[env_id, self.sites[C.BIN_SITE]])
        return {"package_bin_dist_m": float(np.linalg.norm(package - bin_site)), "package_height_m": float(package[2])}

    def _task_success(self, state: dict):
        return state["package_in_bin"]

    def _task_terminations(self, state: dict) -> dict:
        if not self.env_cfg["terminations"]["package_unsupported"]:
            return {}
        # A.1: the package must touch the table or a front wheel, except close to the bin. With a grace period
        # only a stretch longer than it ends the episode: a package knocked by a wheel hops on the table
        # for one or two steps (docs/env.md, "Terminations"). A stretch that began away from the bin goes on
        # counting inside the near-bin zone, so the grace does not let the package be tossed into the zone.
        unsupported = ~state["package_supported"] & (~state["package_near_bin"] | (self.unsupported_steps > 0))
        self.unsupported_steps = (self.unsupported_steps + 1) * unsupported  # the count, 0 where supported
        return {"package_unsupported": self.unsupported_steps > self.unsupported_grace_steps}
