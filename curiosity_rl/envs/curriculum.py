"""The env's curricula over learning iterations: what changes as training goes on, beside the step itself.

    reward schedule       A.1's scale of the scheduled reward groups (top-level `schedule`; envs/rewards.py
                          RewardSchedule), set at each learning iteration's start; a gated schedule
                          (schedule.ramp_start_success) is fed each step's success, and on resume replays
                          the run's logged success
    stand-up demos        training resets start from states of recorded stand-ups, a reverse curriculum over
                          env.spawn.standup_curriculum (envs/standup_demos.py)
    joint-deviation ramps Table 3's spawn joint deviation scaled from 0 to 1 over each window of
                          env.spawn.joint_deviation_curriculum
    rise practice         a share of the training episodes ends `stood_s` after standing up
                          (env.spawn.rise_practice), falling linearly to 0 over its window

The env builds one `Curricula` from its config, counts its policy steps in it (`count_step`), asks it at reset
what the spawns follow (`demo_spawn_progress`, `joint_deviation_scale`, `draw_practice_episodes`) and lets it
log at each step's end (`log_step`). The three spawn curricula apply only once training turns them on
(`activate`); evaluation and play never do. Learning iterations are counted in policy steps
(train.num_steps_per_env per iteration), and set on resume (`set_learning_iteration`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.rewards import REWARD_GROUPS, RewardManager, RewardSchedule, iteration_success
from curiosity_rl.envs.standup_demos import StandUpDemos, curriculum_progress, ramps_progress

Window = tuple[int, int]  # [start, end) learning iterations


def iteration_window(spawn: dict, key: str, allow_off: bool) -> Window | None:
    """spawn.<key> as (start, end) learning iterations, 0 <= start < end; [0, 0] is None when allowed."""
    value = spawn[key]
    off = ", or [0, 0] (off)" if allow_off else ""
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        raise ValueError(f"spawn.{key} must be [start, end] iterations{off}, got {value!r}")
    start, end = (int(v) for v in value)
    if allow_off and start == end == 0:
        return None
    if not 0 <= start < end:
        raise ValueError(f"spawn.{key} must be [start, end] iterations with 0 <= start < end{off}, "
                         f"got {spawn[key]}")
    return start, end


def iteration_ramps(spawn: dict, key: str) -> tuple[Window, ...] | None:
    """spawn.<key> as ramps: one [start, end] window, or a list of them in order without overlap
    ([[200, 350], [1000, 1300]]: the factor ramps up, holds at 1, drops to 0 and ramps up again); [] and
    [0, 0] are None (off)."""
    value = spawn[key]
    accepted = "accepted: [start, end], windows in order such as [[200, 350], [1000, 1300]], or [] / [0, 0] (off)"
    if isinstance(value, (list, tuple)) and not value:
        return None
    try:
        if isinstance(value, (list, tuple)) and all(isinstance(v, (list, tuple)) for v in value):
            windows = tuple(iteration_window({key: w}, key, allow_off=False) for w in value)
            for (_, end), (start, _) in zip(windows, windows[1:]):
                if start < end:
                    raise ValueError(f"spawn.{key}: each window must start at or after the previous one's "
                                     f"end, got {value}")
            return windows
        window = iteration_window(spawn, key, allow_off=True)
    except ValueError as err:
        raise ValueError(f"{err}; {accepted}") from None
    return None if window is None else (window,)


@dataclass(frozen=True)
class RisePractice:
    """spawn.rise_practice: the share of training episodes cut short once they have stood up."""

    share: float          # at the window's start; falls linearly to 0 at its end
    window: Window | None  # None: off (share 0)
    steps: int            # policy steps after the first standing step at which a practice episode times out

    @classmethod
    def from_config(cls, practice: dict, step_dt: float) -> "RisePractice":
        share, stood_s = float(practice["share"]), float(practice["stood_s"])
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"spawn.rise_practice.share must lie in [0, 1] (0: off), got {practice['share']}")
        if stood_s <= 0.0:
            raise ValueError(f"spawn.rise_practice.stood_s must be > 0 seconds, got {practice['stood_s']}")
        window = iteration_window({"rise_practice.window": practice["window"]}, "rise_practice.window",
                                  allow_off=True)
        if share > 0.0 and window is None:
            raise ValueError(f"spawn.rise_practice.share is {share} but its window is [0, 0] "
                             "(off): give window: [start, end] iterations, or share 0")
        return cls(share, window if share > 0.0 else None, max(1, int(round(stood_s / step_dt))))

    def share_at(self, iteration: int) -> float:
        """The share of resets that become practice episodes at `iteration`: 0 outside the window."""
        if self.window is None:
            return 0.0
        start, end = self.window
        if not start <= iteration < end:
            return 0.0
        return self.share * (1.0 - curriculum_progress(iteration, start, end))


class ScheduledRewards:
    """A.1's reward schedule applied to the reward manager: the scheduled groups' scale per learning iteration,
    and a gated schedule's inputs (each step's success, each iteration's end)."""

    def __init__(self, schedule: dict, rewards: RewardManager):
        self.enabled = bool(schedule["enabled"])
        if self.enabled:
            unknown = sorted(set(schedule["groups"]) - set(REWARD_GROUPS))
            if unknown:
                raise ValueError(f"schedule.groups: unknown groups {unknown}; known groups: {list(REWARD_GROUPS)}")
        self.groups = tuple(schedule["groups"]) if self.enabled else ()
        self.schedule = RewardSchedule(schedule)
        self.rewards = rewards
        self.scale: float | None = None  # the groups' scale now (None: no schedule)
        self._step_success: list[float] = []  # this iteration's per-step success fractions (the gate's input)

    def apply(self, iteration: int) -> None:
        """Scale the scheduled groups for learning iteration `iteration`."""
        if not self.enabled:
            return
        self.scale = self.schedule.scale(iteration)
        for group in self.groups:
            self.rewards.set_group_scale(group, self.scale)

    def resume(self, iteration: int, logged_success: dict[int, float | None] | None) -> None:
        """Continue from `iteration`; a gated schedule replays the run's logged success {iteration: value}."""
        self._step_success = []
        if self.schedule.gated:
            if logged_success is None:
                raise ValueError("a gated reward schedule (schedule.ramp_start_success) needs the run's logged "
                                 "success to resume from")
            self.schedule.replay(logged_success, iteration)
        self.apply(iteration)

    def log_step(self, log: dict, ended_iteration: int | None) -> None:
        """Log the scale; feed a gated schedule this step's success, and close `ended_iteration` (None: the
        iteration goes on)."""
        if not self.enabled:
            return
        log["Metrics/reward_schedule_scale"] = self.scale
        if not self.schedule.gated:
            return
        if "Metrics/success_rate" in log:
            self._step_success.append(log["Metrics/success_rate"])
        if ended_iteration is not None:
            self.schedule.end_iteration(ended_iteration, iteration_success(self._step_success))
            self._step_success = []
            # Logged at the iteration's last step only, so that the iteration's mean is the value itself.
            start = self.schedule.ramp_start
            log["Metrics/reward_ramp_start"] = -1.0 if start is None else float(start)


class Curricula:
    """Every curriculum of one env, and the learning iteration they follow.

    Args:
        cfg: the resolved experiment config (its `schedule`, `train.num_steps_per_env` and `env.spawn`).
        rewards: the env's reward manager, whose groups the schedule scales.
        step_dt: the env's policy step in seconds (rise practice's `stood_s`, the demos' rate).
    """

    def __init__(self, cfg: dict, rewards: RewardManager, step_dt: float):
        spawn = cfg["env"]["spawn"]
        self.active = False  # the spawn curricula: off until training turns them on
        self.standup_window = iteration_window(spawn, "standup_curriculum", allow_off=False)
        self.joint_deviation_ramps = iteration_ramps(spawn, "joint_deviation_curriculum")
        self.rise_practice = RisePractice.from_config(spawn["rise_practice"], step_dt)
        self.standup_frontier = float(spawn["standup_frontier"])
        if not 0.0 <= self.standup_frontier <= 1.0:
            raise ValueError(f"spawn.standup_frontier must lie in [0, 1], got {self.standup_frontier}")
        self.standup_demos = self._load_demos(spawn["standup_demos"], step_dt)
        self.steps_per_iteration = int(cfg.get("train", {}).get("num_steps_per_env", 24))
        self.common_step_counter = 0  # policy steps since the start of training (set on resume)
        self.rewards = ScheduledRewards(cfg.get("schedule", {"enabled": False}), rewards)
        self.rewards.apply(self.learning_iteration())

    @staticmethod
    def _load_demos(path: str, step_dt: float) -> StandUpDemos | None:
        """spawn.standup_demos, checked against the robot and the policy rate; None when not set."""
        if not path:
            return None
        demos = StandUpDemos.load(path)
        nact = len(C.ACTUATED_JOINTS)
        demos.check_env(7 + nact, 6 + nact, step_dt, f"spawn.standup_demos {path}")
        return demos

    # ------------------------------------------------------------------ learning iterations
    def learning_iteration(self) -> int:
        """The learning iteration the env is in, counted in policy steps (set on resume)."""
        return self.common_step_counter // self.steps_per_iteration

    def count_step(self) -> None:
        """Count one policy step (at its start); a new learning iteration rescales the scheduled rewards."""
        self.common_step_counter += 1
        if self.common_step_counter % self.steps_per_iteration == 0:
            self.rewards.apply(self.learning_iteration())

    def set_learning_iteration(self, iteration: int, logged_success: dict[int, float | None] | None = None) -> None:
        """Continue every curriculum from a learning iteration (on resume); see ScheduledRewards.resume."""
        self.common_step_counter = int(iteration) * self.steps_per_iteration
        self.rewards.resume(int(iteration), logged_success)

    def log_step(self, log: dict) -> None:
        """At a step's end: the schedule's and the active spawn curricula's metrics."""
        ended = self.common_step_counter % self.steps_per_iteration == 0
        self.rewards.log_step(log, self.learning_iteration() - 1 if ended else None)
        if not self.active:
            return
        if self.standup_demos is not None:
            log["Metrics/spawn_curriculum_progress"] = self.spawn_curriculum_progress()
        if self.joint_deviation_ramps is not None:
            log["Metrics/spawn_joint_deviation_scale"] = self.joint_deviation_scale()
        if self.rise_practice.window is not None:
            log["Metrics/rise_practice_share"] = self.rise_practice_share_now()

    # ------------------------------------------------------------------ spawn curricula (training only)
    def activate(self) -> bool:
        """Turn the spawn curricula on (training); False when none is configured (then nothing changes)."""
        if (self.standup_demos is not None or self.joint_deviation_ramps is not None
                or self.rise_practice.window is not None):
            self.active = True
        return self.active

    def spawn_curriculum_progress(self) -> float | None:
        """How far back into the demos resets reach now (0..1), 1 from the curriculum's end on; None when the
        spawn curricula are off."""
        if not self.active:
            return None
        return curriculum_progress(self.learning_iteration(), *self.standup_window)

    def demo_spawn_progress(self) -> float | None:
        """The demo window of resets now (spawn_curriculum_progress), or None where resets use the env's own
        spawn: no demos, not training, or past the curriculum's end."""
        if not self.active or self.standup_demos is None or self.learning_iteration() >= self.standup_window[1]:
            return None
        return self.spawn_curriculum_progress()

    def joint_deviation_scale(self) -> float:
        """Factor on Table 3's spawn joint deviation: 1 unless training follows a joint-deviation curriculum."""
        if not self.active or self.joint_deviation_ramps is None:
            return 1.0
        return ramps_progress(self.learning_iteration(), self.joint_deviation_ramps)

    def rise_practice_share_now(self) -> float:
        """The share of training resets that become practice episodes now: 0 outside the window."""
        return self.rise_practice.share_at(self.learning_iteration()) if self.active else 0.0

    def practice_time_outs(self, time_outs, practice_episode, steps_since_stood):
        """The step's time-outs, with practice episodes ending `stood_s` after they first stood (per-env
        arrays of the env's namespace); unchanged when rise practice is off."""
        if self.rise_practice.window is None:
            return time_outs
        return time_outs | (practice_episode & (steps_since_stood >= self.rise_practice.steps))

    def draw_practice_episodes(self, rng: np.random.Generator, n: int) -> np.ndarray | None:
        """(n,) host flags of which of n resets become practice episodes; None (no draw) when the share is 0."""
        share = self.rise_practice_share_now()
        return rng.random(n) < share if share > 0.0 else None
