"""Table 1 as a term table: each term is a pure function of the batched step state.

A term returns one value per env, (N,). `RewardManager` multiplies it by its YAML weight and by the
policy step dt (the one place where dt scaling happens), sums the terms, and keeps per-term episode sums.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

State = dict  # name -> (N, ...) numpy array, built by the env and its task each step
Params = dict  # the YAML's `rewards` section plus the task's success window and unlock threshold


def _sq(x: np.ndarray) -> np.ndarray:
    return np.sum(np.square(x), axis=-1)


def _kernel(dist: np.ndarray, scale: float) -> np.ndarray:
    return 1.0 - np.tanh(dist / scale)


def door_opened(s: State, p: Params) -> np.ndarray:
    lo, hi = p["success_range"]
    return ((s["q_hinge"] > lo) & (s["q_hinge"] < hi)).astype(float)


def package_delivered(s: State, p: Params) -> np.ndarray:
    return s["package_in_bin"].astype(float)


def height(s: State, p: Params) -> np.ndarray:
    return s["base_height"]


def upright(s: State, p: Params) -> np.ndarray:
    # (pi/2 - angle between base x-axis and world z) / (pi/2): 1 upright, 0 horizontal, -1 upside down.
    return (np.pi / 2 - np.arccos(np.clip(s["base_x_up"], -1.0, 1.0))) / (np.pi / 2)


def straight_shoulders(s: State, p: Params) -> np.ndarray:
    return -_sq(s["q_shoulders"])


def straight_knees(s: State, p: Params) -> np.ndarray:
    return np.exp(-_sq(s["q_knees"]))


def joint_torque(s: State, p: Params) -> np.ndarray:
    return -_sq(s["torque"])


def joint_acc(s: State, p: Params) -> np.ndarray:
    return -_sq(s["joint_acc"])


def joint_vel(s: State, p: Params) -> np.ndarray:
    return -_sq(s["joint_vel"])


def action_rate(s: State, p: Params) -> np.ndarray:
    return -_sq(s["action"] - s["prev_action"])


def part_contact(s: State, p: Params) -> np.ndarray:
    # Robot parts touching the world without ending the episode (terminations.collision_parts leaves them out).
    return -s["non_terminating_contacts"].sum(axis=1).astype(float)


def table_contact_force(s: State, p: Params) -> np.ndarray:
    return -_sq(s["table_force"])


def package_velocity(s: State, p: Params) -> np.ndarray:
    return -_sq(s["package_vel"])


def dense_wheel_handle(s: State, p: Params) -> np.ndarray:
    return _kernel(s["wheel_handle_dist"], p["dense_distance_scale"])


def dense_handle_angle(s: State, p: Params) -> np.ndarray:
    return s["q_handle"]


def dense_hinge_angle(s: State, p: Params) -> np.ndarray:
    return np.clip(s["q_hinge"], 0.0, p["dense_hinge_clip"])


def dense_right_wheel_package(s: State, p: Params) -> np.ndarray:
    return _kernel(s["right_wheel_package_dist"], p["dense_distance_scale"])


def dense_left_wheel_package(s: State, p: Params) -> np.ndarray:
    return _kernel(s["left_wheel_package_dist"], p["dense_distance_scale"])


def dense_package_bin(s: State, p: Params) -> np.ndarray:
    return _kernel(s["package_bin_dist"], p["dense_distance_scale"])


@dataclass(frozen=True)
class RewardTerm:
    fn: Callable[[State, Params], np.ndarray]
    group: str  # task | standing | shaping | dense: the schedule of A.1 scales standing and shaping
    tasks: frozenset  # task kinds whose state provides the term's inputs


_ALL = frozenset({"door", "package"})
_DOOR = frozenset({"door"})
_PACKAGE = frozenset({"package"})

REWARD_TERMS: dict[str, RewardTerm] = {
    "door_opened": RewardTerm(door_opened, "task", _DOOR),
    "package_delivered": RewardTerm(package_delivered, "task", _PACKAGE),
    "height": RewardTerm(height, "standing", _ALL),
    "upright": RewardTerm(upright, "standing", _ALL),
    "straight_shoulders": RewardTerm(straight_shoulders, "standing", _ALL),
    "straight_knees": RewardTerm(straight_knees, "standing", _ALL),
    "joint_torque": RewardTerm(joint_torque, "shaping", _ALL),
    "joint_acc": RewardTerm(joint_acc, "shaping", _ALL),
    "joint_vel": RewardTerm(joint_vel, "shaping", _ALL),
    "action_rate": RewardTerm(action_rate, "shaping", _ALL),
    "part_contact": RewardTerm(part_contact, "shaping", _ALL),
    "table_contact_force": RewardTerm(table_contact_force, "shaping", _PACKAGE),
    "package_velocity": RewardTerm(package_velocity, "shaping", _PACKAGE),
    "dense_wheel_handle": RewardTerm(dense_wheel_handle, "dense", _DOOR),
    "dense_handle_angle": RewardTerm(dense_handle_angle, "dense", _DOOR),
    "dense_hinge_angle": RewardTerm(dense_hinge_angle, "dense", _DOOR),
    "dense_right_wheel_package": RewardTerm(dense_right_wheel_package, "dense", _PACKAGE),
    "dense_left_wheel_package": RewardTerm(dense_left_wheel_package, "dense", _PACKAGE),
    "dense_package_bin": RewardTerm(dense_package_bin, "dense", _PACKAGE),
}
REWARD_GROUPS = ("task", "standing", "shaping", "dense")


class RewardManager:
    """Weighted, dt-scaled sum of the active terms with per-term episode sums.

    Args:
        weights: term name -> weight (0 disables the term).
        task_kind: "door" or "package".
        params: parameters the terms read.
        dt: policy step in seconds.
        num_envs: number of envs.
    """

    def __init__(self, weights: dict, task_kind: str, params: Params, dt: float, num_envs: int):
        unknown = sorted(set(weights) - set(REWARD_TERMS))
        if unknown:
            raise ValueError(f"unknown reward terms {unknown}; known terms: {sorted(REWARD_TERMS)}")
        self.active = {name: float(w) for name, w in weights.items() if float(w) != 0.0}
        for name in self.active:
            if task_kind not in REWARD_TERMS[name].tasks:
                raise ValueError(f"reward term {name!r} has a non-zero weight but does not apply to the "
                                 f"{task_kind!r} task (it applies to {sorted(REWARD_TERMS[name].tasks)})")
        self.params = params
        self.dt = dt
        self.num_envs = num_envs
        self.group_scale = {group: 1.0 for group in REWARD_GROUPS}
        self.episode_sums = {name: np.zeros(num_envs) for name in self.active}
        self.last_group_rewards = {group: np.zeros(num_envs) for group in REWARD_GROUPS}  # of the last step

    def set_group_scale(self, group: str, scale: float) -> None:
        """Scale a whole group of terms (the discovery-phase schedule of A.1)."""
        if group not in self.group_scale:
            raise ValueError(f"unknown reward group {group!r}; known groups: {list(REWARD_GROUPS)}")
        self.group_scale[group] = float(scale)

    def compute(self, state: State) -> np.ndarray:
        """(N,) total reward of one policy step; updates the episode sums."""
        total = np.zeros(self.num_envs)
        groups = {group: np.zeros(self.num_envs) for group in REWARD_GROUPS}
        for name, weight in self.active.items():
            term = REWARD_TERMS[name]
            value = term.fn(state, self.params) * (weight * self.group_scale[term.group] * self.dt)
            self.episode_sums[name] += value
            groups[term.group] += value
            total = total + value
        self.last_group_rewards = groups
        return total

    def pop_episode_sums(self, env_ids: np.ndarray, episode_length_s: float) -> dict:
        """Mean per-second episode sums of the given envs for logging; resets their sums."""
        log = {}
        for name, sums in self.episode_sums.items():
            log[f"Episode_Reward/{name}"] = float(np.mean(sums[env_ids]) / episode_length_s)
            sums[env_ids] = 0.0
        return log


def schedule_scale(iteration: int, schedule: dict) -> float:
    """Scale of the scheduled reward groups at a learning iteration (A.1's discovery and shaping phases).

    `schedule`: {enabled, discovery_iterations, ramp_iterations, discovery_scale, groups}.
    """
    if not schedule["enabled"]:
        return 1.0
    start, ramp, low = int(schedule["discovery_iterations"]), int(schedule["ramp_iterations"]), float(schedule["discovery_scale"])
    if iteration < start:
        return low
    if ramp <= 0 or iteration >= start + ramp:
        return 1.0
    return low + (1.0 - low) * (iteration - start) / ramp
