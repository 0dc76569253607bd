"""Table 1 as a term table: each term is a pure function of the batched step state.

A term returns one value per env, (N,). This module holds the robot's terms (standing and shaping, shared by
every task); a task's terms (its task reward, its own shaping and dense terms) live in its module, as its env
class's `reward_terms`, and `reward_table` joins the two. `RewardManager` multiplies each active term by its
YAML weight and by the policy step dt (the one place where dt scaling happens), sums the terms, and keeps
per-term episode sums.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import torch

from curiosity_rl.envs.xp import ArrayContext, namespace

State = dict  # name -> (N, ...) array of the env's namespace (envs/xp.py), built by the env and its task each step
Params = dict  # the YAML's `rewards` section plus the task's reward parameters (_task_reward_params)


def squared_norm(x):
    """Sum of squares over the last axis: the penalty shape of Table 1."""
    return namespace(x).sum(x * x, axis=-1)


def distance_kernel(dist, scale: float):
    """1 - tanh(d / scale): A.3.1's dense distance reward, 1 at the target and 0 far from it."""
    return 1.0 - namespace(dist).tanh(dist / scale)


def as_float(flags):
    """Boolean flags (or counts) as floats, 1.0 / 0.0; RewardManager casts every term to its own dtype."""
    xp = namespace(flags)
    return xp.astype(flags, xp.float64 if xp is np else xp.float32)


def height(s: State, p: Params):
    return s["base_height"]


def upright(s: State, p: Params):
    # (pi/2 - angle between base x-axis and world z) / (pi/2): 1 upright, 0 horizontal, -1 upside down.
    xp = namespace(s["base_x_up"])
    return (np.pi / 2 - xp.acos(xp.clip(s["base_x_up"], -1.0, 1.0))) / (np.pi / 2)


def straight_shoulders(s: State, p: Params):
    return -squared_norm(s["q_shoulders"])


def straight_knees(s: State, p: Params):
    return namespace(s["q_knees"]).exp(-squared_norm(s["q_knees"]))


def joint_torque(s: State, p: Params):
    return -squared_norm(s["torque"])


def joint_acc(s: State, p: Params):
    return -squared_norm(s["joint_acc"])


def joint_vel(s: State, p: Params):
    return -squared_norm(s["joint_vel"])


def action_rate(s: State, p: Params):
    return -squared_norm(s["action"] - s["prev_action"])


def part_contact(s: State, p: Params):
    # Robot parts touching the world without ending the episode (terminations.collision_parts leaves them out).
    return -as_float(namespace(s["non_terminating_contacts"]).sum(s["non_terminating_contacts"], axis=1))


def termination(s: State, p: Params):
    # An episode that ends early (any termination; time-outs are not terminations): without it, a robot whose
    # steps cost more than they pay does best by ending the episode at once (docs/results/package.md, section 4).
    return -as_float(s["terminated"])


REWARD_GROUPS = ("task", "standing", "shaping", "dense")


@dataclass(frozen=True)
class RewardTerm:
    fn: Callable[[State, Params], Any]  # (N,) array of the state's namespace
    group: str  # task | standing | shaping | dense: the schedule of A.1 scales standing and shaping

    def __post_init__(self):
        if self.group not in REWARD_GROUPS:
            raise ValueError(f"reward term group must be one of {list(REWARD_GROUPS)}, got {self.group!r}")


# The robot's terms of Table 1, shared by every task; a task adds its own (its env class's `reward_terms`).
ROBOT_REWARD_TERMS: dict[str, RewardTerm] = {
    "height": RewardTerm(height, "standing"),
    "upright": RewardTerm(upright, "standing"),
    "straight_shoulders": RewardTerm(straight_shoulders, "standing"),
    "straight_knees": RewardTerm(straight_knees, "standing"),
    "joint_torque": RewardTerm(joint_torque, "shaping"),
    "joint_acc": RewardTerm(joint_acc, "shaping"),
    "joint_vel": RewardTerm(joint_vel, "shaping"),
    "action_rate": RewardTerm(action_rate, "shaping"),
    "part_contact": RewardTerm(part_contact, "shaping"),
    "termination": RewardTerm(termination, "shaping"),
}


def reward_table(task_terms: dict[str, RewardTerm]) -> dict[str, RewardTerm]:
    """The robot's terms and a task's, in summation order: by group (REWARD_GROUPS), the robot's terms
    before the task's within a group (an order of the code, not of the YAML's weights)."""
    clash = sorted(set(task_terms) & set(ROBOT_REWARD_TERMS))
    if clash:
        raise ValueError(f"task reward terms {clash} clash with the robot's terms of the same name")
    terms = list(ROBOT_REWARD_TERMS.items()) + list(task_terms.items())
    return dict(sorted(terms, key=lambda item: REWARD_GROUPS.index(item[1].group)))


class RewardManager:
    """Weighted, dt-scaled sum of the active terms with per-term episode sums.

    Args:
        weights: term name -> weight (0 disables the term), for exactly the terms of `terms`.
        terms: the task's reward table (`reward_table`), in summation order.
        params: parameters the terms read.
        dt: policy step in seconds.
        num_envs: number of envs.
        task: the task's name, for error messages.
        arrays: where the sums live (envs/xp.py; default numpy, float64).
    """

    def __init__(self, weights: dict, terms: dict[str, RewardTerm], params: Params, dt: float, num_envs: int,
                 task: str = "this", arrays: ArrayContext | None = None):
        unknown = sorted(set(weights) - set(terms))
        if unknown:
            raise ValueError(f"unknown reward terms {unknown}; known terms of the {task} task: {sorted(terms)}")
        unweighted = sorted(set(terms) - set(weights))
        if unweighted:
            raise ValueError(f"reward terms of the {task} task without a weight in rewards.weights: {unweighted} "
                             f"(the task's YAML gives each of its terms a weight, 0 for off)")
        self.terms = terms
        self.active = {name: float(weights[name]) for name in terms if float(weights[name]) != 0.0}
        self.params = params
        self.dt = dt
        self.num_envs = num_envs
        self.arrays = ArrayContext("numpy") if arrays is None else arrays
        self.group_scale = {group: 1.0 for group in REWARD_GROUPS}
        self.episode_sums = {name: self.arrays.zeros(num_envs) for name in self.active}
        self.last_group_rewards = {group: self.arrays.zeros(num_envs) for group in REWARD_GROUPS}  # of the last step

    def set_group_scale(self, group: str, scale: float) -> None:
        """Scale a whole group of terms (the discovery-phase schedule of A.1)."""
        if group not in self.group_scale:
            raise ValueError(f"unknown reward group {group!r}; known groups: {list(REWARD_GROUPS)}")
        self.group_scale[group] = float(scale)

    def compute(self, state: State):
        """(N,) total reward of one policy step, in the arrays' float dtype; updates the episode sums."""
        xp, dtype = self.arrays.xp, self.arrays.float
        total = self.arrays.zeros(self.num_envs)
        groups = {group: self.arrays.zeros(self.num_envs) for group in REWARD_GROUPS}
        for name, weight in self.active.items():
            term = self.terms[name]
            value = xp.astype(term.fn(state, self.params), dtype, copy=False) * (
                weight * self.group_scale[term.group] * self.dt)
            self.episode_sums[name] += value
            groups[term.group] += value
            total = total + value
        self.last_group_rewards = groups
        return total

    def pop_episode_sums(self, env_ids, episode_length_s: float) -> dict:
        """Mean per-second episode sums of the given envs for logging; resets their sums."""
        log = {}
        for name, sums in self.episode_sums.items():
            log[f"Episode_Reward/{name}"] = float(sums[env_ids].mean()) / episode_length_s
            sums[env_ids] = 0.0
        return log


def schedule_scale(iteration: int, schedule: dict, ramp_start: int | None = None) -> float:
    """Scale of the scheduled reward groups at a learning iteration (A.1's discovery and shaping phases).

    `schedule`: {enabled, discovery_iterations, ramp_iterations, discovery_scale, groups, ...}; the ramp starts
    at `ramp_start` when given (a gated schedule, `RewardSchedule`), else at discovery_iterations.
    """
    if not schedule["enabled"]:
        return 1.0
    start = int(schedule["discovery_iterations"]) if ramp_start is None else int(ramp_start)
    ramp, low = int(schedule["ramp_iterations"]), float(schedule["discovery_scale"])
    if iteration < start:
        return low
    if ramp <= 0 or iteration >= start + ramp:
        return 1.0
    return low + (1.0 - low) * (iteration - start) / ramp


class RewardSchedule:
    """A.1's schedule, optionally gated on the training success (`schedule.ramp_start_success`).

    Ungated (the paper, the default), the ramp starts at `discovery_iterations`. Gated, `discovery_iterations`
    is the earliest start: the ramp starts at the first iteration after which the mean training success of the
    last `ramp_start_window` iterations reaches `ramp_start_success`, and the discovery scale holds until then.
    An iteration's success is what metrics.csv logs as `Metrics/success_rate` (the mean over the iteration's
    steps that ended episodes of their success fractions, in float32 as rsl_rl's logger averages it), so that a
    resumed run replays the logged values (`replay`) to the same decision (exactly with PPO on the CPU; with its
    logger on a GPU the two means may differ in the last bit, which matters only at the threshold itself).
    """

    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.enabled = bool(cfg["enabled"])
        threshold = cfg.get("ramp_start_success")
        self.gated = self.enabled and threshold is not None
        self.ramp_start: int | None = None if self.gated else int(cfg.get("discovery_iterations", 0))
        self.window = int(cfg.get("ramp_start_window", 10))
        if threshold is not None and (isinstance(threshold, bool) or not isinstance(threshold, (int, float))
                                      or not 0.0 < threshold <= 1.0):
            raise ValueError(f"schedule.ramp_start_success must be a number in (0, 1] or null (ungated), "
                             f"got {threshold!r}")
        self.threshold = None if threshold is None else float(threshold)
        if self.gated and self.window < 1:
            raise ValueError(f"schedule.ramp_start_window must be >= 1 iterations, got {cfg['ramp_start_window']}")
        self._recent: deque[float] = deque(maxlen=self.window)

    def scale(self, iteration: int) -> float:
        if self.gated and self.ramp_start is None:
            return float(self.cfg["discovery_scale"])
        return schedule_scale(iteration, self.cfg, self.ramp_start)

    def end_iteration(self, iteration: int, success: float | None) -> None:
        """Record learning iteration `iteration`'s training success (None: no episode ended in it); a gated
        ramp opens at `iteration + 1` once the window's mean reaches the threshold."""
        if not self.gated or self.ramp_start is not None:
            return
        if success is not None:
            self._recent.append(float(success))
        earliest = int(self.cfg["discovery_iterations"])
        if (iteration + 1 >= earliest and len(self._recent) == self.window
                and sum(self._recent) / self.window >= self.threshold):
            self.ramp_start = iteration + 1

    def replay(self, successes: dict[int, float | None], iteration: int) -> None:
        """Rebuild the gate of a run resumed at `iteration` from its logged successes {iteration: value}."""
        if not self.gated:
            return
        missing = [i for i in range(iteration) if i not in successes]
        if missing:
            raise ValueError(f"a gated reward schedule (schedule.ramp_start_success) resumes from the run's logged "
                             f"Metrics/success_rate, which lacks iterations {missing[:5]}"
                             f"{' ...' if len(missing) > 5 else ''} of 0-{iteration - 1}")
        self.ramp_start, self._recent = None, deque(maxlen=self.window)
        for i in range(iteration):
            self.end_iteration(i, successes[i])


def iteration_success(step_means: list[float]) -> float | None:
    """An iteration's `Metrics/success_rate` as rsl_rl's logger computes it: the float32 mean of the per-step
    values (None when no episode ended)."""
    if not step_means:
        return None
    return float(torch.tensor(step_means, dtype=torch.float32).mean())
