"""The env's curricula (envs/curriculum.py): bit-identical to the recorded fingerprints (the logged means to a
relative 1e-6: their last bits depend on the CPU), and the pieces against
hand-computed values."""

from __future__ import annotations

import json

import numpy as np
import pytest

from curiosity_rl.config import load_task_config
from curiosity_rl.envs.curriculum import Curricula, RisePractice, iteration_ramps, iteration_window
from tests import curriculum_fingerprints as fingerprints


def test_every_case_matches_the_recorded_fingerprints(capsys):
    expected = json.loads(fingerprints.DEFAULT_FILE.read_text())
    assert sorted(expected) == sorted(fingerprints.CASES)
    results = {name: fingerprints.run_case(name) for name in fingerprints.CASES}
    assert fingerprints.report(expected, results) == 0, capsys.readouterr().out


class FakeRewards:
    """What the schedule asks of the reward manager."""

    def __init__(self):
        self.group_scale = {"standing": 1.0, "shaping": 1.0, "task": 1.0}

    def set_group_scale(self, group, scale):
        self.group_scale[group] = scale


def curricula(*overrides: str, step_dt: float = 0.02) -> tuple[Curricula, FakeRewards]:
    cfg = load_task_config("push_door", overrides=["train.num_steps_per_env=4", *overrides])
    rewards = FakeRewards()
    return Curricula(cfg, rewards, step_dt), rewards


SCHEDULE = ("schedule.enabled=true", "schedule.discovery_iterations=3", "schedule.ramp_iterations=5",
            "schedule.discovery_scale=0.1")


class TestParsing:
    def test_window(self):
        assert iteration_window({"w": [2, 7]}, "w", allow_off=False) == (2, 7)
        assert iteration_window({"w": [0, 0]}, "w", allow_off=True) is None
        for bad in ([0, 0], [5, 3], [1], "x", [True, 3]):
            with pytest.raises(ValueError, match=r"spawn.w must be \[start, end\]"):
                iteration_window({"w": bad}, "w", allow_off=False)

    def test_ramps(self):
        assert iteration_ramps({"r": []}, "r") is None and iteration_ramps({"r": [0, 0]}, "r") is None
        assert iteration_ramps({"r": [1, 4]}, "r") == ((1, 4),)
        assert iteration_ramps({"r": [[1, 4], [4, 9]]}, "r") == ((1, 4), (4, 9))
        with pytest.raises(ValueError, match="start at or after the previous one's end.*accepted"):
            iteration_ramps({"r": [[1, 5], [4, 9]]}, "r")

    def test_rise_practice(self):
        practice = RisePractice.from_config({"share": 0.8, "stood_s": 0.1, "window": [100, 300]}, 0.02)
        assert practice.steps == 5 and practice.window == (100, 300)
        # 0.8 at the window's start, falling linearly to 0 at its end, 0 outside it
        assert [practice.share_at(i) for i in (99, 100, 200, 300)] == [0.0, 0.8, pytest.approx(0.4), 0.0]
        assert practice.share_at(299) == pytest.approx(0.8 * (1 - 199 / 200))
        off = RisePractice.from_config({"share": 0.0, "stood_s": 1.0, "window": [100, 300]}, 0.02)
        assert off.window is None and off.share_at(150) == 0.0


class TestCurricula:
    def test_schedule_scales_the_groups_at_each_iteration_start(self):
        c, rewards = curricula(*SCHEDULE)
        assert rewards.group_scale == {"standing": 0.1, "shaping": 0.1, "task": 1.0}
        for _ in range(4 * 5 - 1):
            c.count_step()
        assert c.learning_iteration() == 4 and rewards.group_scale["shaping"] == pytest.approx(0.1 + 0.9 * 1 / 5)
        c.count_step()  # iteration 5: 0.1 + 0.9 * (5 - 3) / 5
        assert rewards.group_scale["standing"] == pytest.approx(0.46)
        log = {}
        c.log_step(log)
        assert log == {"Metrics/reward_schedule_scale": pytest.approx(0.46)}
        c.set_learning_iteration(100)
        assert c.common_step_counter == 400 and rewards.group_scale["shaping"] == 1.0

    def test_gated_schedule_closes_each_iteration_and_replays_on_resume(self):
        c, rewards = curricula(*SCHEDULE, "schedule.ramp_start_success=0.5", "schedule.ramp_start_window=2")
        log = {}
        for _ in range(4):
            c.count_step()
            log = {"Metrics/success_rate": 1.0}
            c.log_step(log)
        assert log["Metrics/reward_ramp_start"] == -1.0  # iteration 0 closed: one of the window's two iterations
        with pytest.raises(ValueError, match="needs the run's logged success"):
            c.set_learning_iteration(6)
        c.set_learning_iteration(6, {i: 1.0 for i in range(6)})
        assert c.rewards.schedule.ramp_start == 3 and rewards.group_scale["shaping"] == pytest.approx(0.64)

    def test_spawn_curricula_only_once_activated(self):
        c, _ = curricula("env.spawn.joint_deviation_curriculum=[[2,6],[8,10]]", "env.spawn.standup_curriculum=[0,4]")
        c.set_learning_iteration(4)
        assert c.joint_deviation_scale() == 1.0 and c.spawn_curriculum_progress() is None
        assert c.demo_spawn_progress() is None  # no demos configured
        assert c.activate()
        assert c.joint_deviation_scale() == 0.5 and c.spawn_curriculum_progress() == 1.0
        c.set_learning_iteration(9)
        assert c.joint_deviation_scale() == 0.5  # the second ramp, from 0 at iteration 8
        log = {}
        c.log_step(log)
        assert log == {"Metrics/spawn_joint_deviation_scale": 0.5}

    def test_nothing_configured_stays_off(self):
        c, _ = curricula()
        assert not c.activate() and c.rise_practice_share_now() == 0.0
        assert c.draw_practice_episodes(np.random.default_rng(0), 3) is None
        time_outs = np.array([True, False])
        assert c.practice_time_outs(time_outs, np.array([True, True]), np.array([99, 99])) is time_outs

    def test_rise_practice_time_outs(self):
        c, _ = curricula("env.spawn.rise_practice.share=1.0", "env.spawn.rise_practice.stood_s=0.1",
                         "env.spawn.rise_practice.window=[0,10]")
        assert c.activate() and c.rise_practice_share_now() == 1.0
        assert c.draw_practice_episodes(np.random.default_rng(0), 3).all()
        time_outs = c.practice_time_outs(np.array([False, False, True]), np.array([True, False, False]),
                                         np.array([5, 5, 0]))
        assert time_outs.tolist() == [True, False, True]  # 5 steps = stood_s / step_dt
