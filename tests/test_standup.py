"""Standing up from four wheels: the searched stand-up script (benchmarks/standup_probe.py) and the
reverse-curriculum spawns from its recorded stand-ups (envs/standup_demos.py)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from curiosity_rl.envs import make
from curiosity_rl.envs.standup_demos import StandUpDemos, curriculum_progress, ramps_progress
from tests.conftest import load_benchmark

RESULTS = Path(__file__).resolve().parents[1] / "docs" / "results" / "standup"
DEMOS = RESULTS / "demos.npz"
SCRIPT = RESULTS / "script_k4_seed1.json"
PAPER_SPAWN = ["env.spawn.biped_fraction=0", "env.sim.nthread=1"]


def tiny_demos(lengths=(2, 4), step_dt=0.02) -> StandUpDemos:
    m, t = len(lengths), max(lengths) + 1
    qpos = np.zeros((m, t, 23))
    qpos[:, :, 3] = 1.0
    qpos[:, :, 7] = np.arange(t)  # the first joint's position names the state's index
    return StandUpDemos(qpos=qpos, qvel=np.zeros((m, t, 22)), length=np.array(lengths), step_dt=step_dt)


class TestDemos:
    def test_progress_zero_draws_the_stood_up_state_and_one_the_whole_demo(self):
        demos, rng = tiny_demos(), np.random.default_rng(0)
        qpos, _ = demos.sample(rng, 200, 0.0)
        assert set(qpos[:, 7]) == {2.0, 4.0}  # each demo's last state
        qpos, _ = demos.sample(rng, 2000, 1.0)
        assert set(qpos[:, 7]) == {0.0, 1.0, 2.0, 3.0, 4.0}
        qpos, _ = demos.sample(rng, 2000, 0.5)
        assert qpos[:, 7].min() == 1.0  # demo lengths 2 and 4: the last half starts at index 1 and 2

    def test_frontier_share_starts_at_the_window_start(self):
        demos, rng = tiny_demos(lengths=(4, 4)), np.random.default_rng(0)
        qpos, _ = demos.sample(rng, 4000, 0.5, frontier=0.5)  # window: indices 2..4
        share = np.mean(qpos[:, 7] == 2.0)
        assert 0.5 + 0.5 / 3 - 0.03 < share < 0.5 + 0.5 / 3 + 0.03
        assert qpos[:, 7].min() == 2.0
        qpos, _ = demos.sample(rng, 100, 1.0, exact=True)
        assert set(qpos[:, 7]) == {0.0}

    def test_curriculum_progress(self):
        assert [curriculum_progress(i, 100, 300) for i in (0, 100, 200, 300, 900)] == [0.0, 0.0, 0.5, 1.0, 1.0]

    def test_ramps_progress_restarts_at_each_window(self):
        windows = ((200, 400), (1000, 1300))
        its = (0, 200, 300, 400, 999, 1000, 1150, 1300, 5000)
        assert [ramps_progress(i, windows) for i in its] == [0.0, 0.0, 0.5, 1.0, 1.0, 0.0, 0.5, 1.0, 1.0]
        assert [ramps_progress(i, ((100, 300),)) for i in (0, 200, 900)] == [0.0, 0.5, 1.0]

    def test_save_load_round_trip_and_checks(self, tmp_path):
        path = tmp_path / "d.npz"
        tiny_demos().save(path)
        demos = StandUpDemos.load(path)
        assert demos.length.tolist() == [2, 4] and demos.step_dt == pytest.approx(0.02)
        demos.check_env(23, 22, 0.02, "test")
        with pytest.raises(ValueError, match="policy step of 0.02 s"):
            demos.check_env(23, 22, 0.01, "test")
        with pytest.raises(ValueError, match="23 positions"):
            demos.check_env(30, 22, 0.02, "test")
        with pytest.raises(ValueError, match="lengths must lie"):
            StandUpDemos(qpos=np.zeros((1, 3, 23)), qvel=np.zeros((1, 3, 22)), length=np.array([3]), step_dt=0.02)
        with pytest.raises(FileNotFoundError, match="env.spawn.standup_demos"):
            StandUpDemos.load(tmp_path / "missing.npz")


class TestCurriculumSpawns:
    def env(self, num_envs=16, curriculum="[0,100]"):
        return make("push_door", num_envs, seed=2, overrides=PAPER_SPAWN + [
            f"env.spawn.standup_demos={DEMOS.relative_to(DEMOS.parents[3])}",
            f"env.spawn.standup_curriculum={curriculum}"])

    def test_off_unless_training_turns_it_on(self):
        env = self.env()
        assert env.spawn_curriculum_progress() is None
        x_up = env._step_state()["base_x_up"]
        assert np.abs(x_up).max() < 0.6  # four-wheel spawns: base roughly horizontal

    def test_training_starts_from_stood_up_states_and_ends_at_the_paper_spawn(self):
        env = self.env()
        env.activate_spawn_curriculum()
        demos = env.standup_demos
        last = demos.qpos[np.arange(demos.length.size), demos.length]
        base = env.qpos[:, env.base_qadr: env.base_qadr + 7]
        joints = env.qpos[:, env.act_qadr]
        robot = np.concatenate([base, joints], axis=1)
        nearest = np.abs(robot[:, None, :] - last[None]).max(axis=2).min(axis=1)
        assert nearest.max() < 1e-5  # every robot is in a demo's stood-up state
        _, _, _, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
        assert extras["log"]["Metrics/standing_fraction"] >= 0.9
        assert extras["log"]["Metrics/spawn_curriculum_progress"] == 0.0
        env.set_learning_iteration(100)  # the curriculum's end: the paper's spawn again
        env.reset()
        assert np.abs(env._step_state()["base_x_up"]).max() < 0.6

    def test_joint_deviation_grows_over_its_curriculum_in_training_only(self):
        def spread(env):
            return np.abs(env.qpos[:, env.act_qadr][:, :12] - env.quadruped_joint_pos[:12]).max()

        overrides = PAPER_SPAWN + ["env.spawn.joint_deviation_curriculum=[100,300]"]
        env = make("push_door", 64, seed=4, overrides=overrides)
        assert spread(env) > 0.4  # not training: Table 3's +-0.5 rad
        env.activate_spawn_curriculum()
        assert spread(env) < 1e-9  # iteration 0, before the curriculum's start: no deviation
        env.set_learning_iteration(200)
        env.reset()
        assert 0.15 < spread(env) <= 0.25 + 1e-9
        _, _, _, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
        assert extras["log"]["Metrics/spawn_joint_deviation_scale"] == pytest.approx(0.5)
        assert "Metrics/spawn_curriculum_progress" not in extras["log"]  # no demos configured
        env.set_learning_iteration(300)
        env.reset()
        assert spread(env) > 0.4

    def test_a_second_deviation_ramp_starts_from_zero_again(self):
        overrides = PAPER_SPAWN + ["env.spawn.joint_deviation_curriculum=[[100,200],[500,700]]"]
        env = make("push_door", 64, seed=4, overrides=overrides)
        env.activate_spawn_curriculum()
        scales = {}
        for iteration in (150, 300, 500, 600, 700):
            env.set_learning_iteration(iteration)
            _, _, _, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
            scales[iteration] = extras["log"]["Metrics/spawn_joint_deviation_scale"]
        assert scales == pytest.approx({150: 0.5, 300: 1.0, 500: 0.0, 600: 0.5, 700: 1.0})
        env.set_learning_iteration(500)
        env.reset()
        assert np.abs(env.qpos[:, env.act_qadr][:, :12] - env.quadruped_joint_pos[:12]).max() < 1e-9

    def test_the_reramp_overlay_replaces_one_window_by_two(self):
        from curiosity_rl.config import load_task_config

        overlays = [f"experiments/ablations/standup_curriculum{tail}.yaml"
                    for tail in ("", "_2048envs", "_2048envs_reramp")]
        cfg = load_task_config("push_door", overlays)
        assert cfg["env"]["spawn"]["joint_deviation_curriculum"] == [[200, 350], [1000, 1300]]
        assert cfg["env"]["num_envs"] == 2048

    def test_rise_practice_ends_episodes_stood_s_after_standing_as_time_outs(self):
        # The default spawn stands (biped), so every env stands from its first step.
        overrides = ["env.sim.nthread=1", "env.spawn.rise_practice.share=1.0", "env.spawn.rise_practice.stood_s=0.2",
                     "env.spawn.rise_practice.window=[100,300]"]
        env = make("push_door", 8, seed=2, overrides=overrides)
        zeros = torch.zeros(env.num_envs, env.num_actions)

        def first_time_out(steps=40):
            for step in range(1, steps + 1):
                _, _, dones, extras = env.step(zeros)
                if dones.any():
                    return step, bool(extras["time_outs"][dones.bool()].all()), extras["log"]
            return None, False, extras["log"]

        assert env.rise_practice_share_now() == 0.0  # not training: off
        env.activate_spawn_curriculum()
        assert first_time_out()[0] is None  # iteration 0, before the window: no practice
        env.set_learning_iteration(100)
        env.reset()
        step, all_time_outs, log = first_time_out()
        assert step == 11 and all_time_outs  # stood at step 1, 10 policy steps (0.2 s) later a time-out
        assert log["Metrics/rise_practice_share"] == pytest.approx(1.0)
        env.set_learning_iteration(200)
        assert env.rise_practice_share_now() == pytest.approx(0.5)  # falls linearly to 0 at the window's end
        env.set_learning_iteration(300)
        env.reset()
        assert env.rise_practice_share_now() == 0.0 and first_time_out()[0] is None

    def test_bad_rise_practice_is_refused(self):
        for bad, match in (("share=1.5", r"rise_practice.share must lie in \[0, 1\]"),
                           ("stood_s=0", "rise_practice.stood_s must be > 0"),
                           ("window=[300,100]", r"rise_practice.window must be \[start, end\]"),
                           ("share=0.5", r"its window is \[0, 0\]")):
            with pytest.raises(ValueError, match=match):
                make("push_door", 2, overrides=PAPER_SPAWN + [f"env.spawn.rise_practice.{bad}"])

    def test_bad_curriculum_is_refused(self):
        with pytest.raises(ValueError, match="standup_curriculum"):
            self.env(curriculum="[300,100]")
        with pytest.raises(ValueError, match="joint_deviation_curriculum"):
            make("push_door", 2, overrides=PAPER_SPAWN + ["env.spawn.joint_deviation_curriculum=[5,5]"])
        for bad in ("[[100,300],[200,400]]", "[[100,300],[400,400]]", "[1,2,3]", "[[1,2,3]]", "[[1,2],3]"):
            with pytest.raises(ValueError, match=r"joint_deviation_curriculum.*accepted: \[start, end\]"):
                make("push_door", 2, overrides=PAPER_SPAWN + [f"env.spawn.joint_deviation_curriculum={bad}"])
        with pytest.raises(ValueError, match="joint_deviation_curriculum' expects a list"):
            make("push_door", 2, overrides=PAPER_SPAWN + ["env.spawn.joint_deviation_curriculum=700"])
        with pytest.raises(ValueError, match="standup_frontier"):
            make("push_door", 2, overrides=PAPER_SPAWN + ["env.spawn.standup_frontier=1.5"])


def test_the_searched_script_stands_the_robot_up_from_four_wheels():
    probe = load_benchmark("standup_probe")
    saved = json.loads(SCRIPT.read_text())
    names, _, _ = probe.parameter_bounds(saved["keyframes"])
    script = np.array([saved["script"][n] for n in names])
    env = make("push_door", 32, seed=11, overrides=PAPER_SPAWN)
    rec = probe.rollout(env, np.repeat(script[None], env.num_envs, axis=0), saved["keyframes"], saved["settle"], 1.4)
    stood = ~np.isnan(rec.stood_at)
    assert stood.mean() >= 0.4, probe.summarize(rec, env.step_dt)  # 73% of 1024 spawns (docs/results/standing.md)
    assert np.nanmax(rec.stood_at) < 1.4


def test_training_follows_the_curriculum_and_the_benchmark_reads_the_run(tmp_path, capsys):
    """train.py turns the curriculum on (its progress is logged); standup_from_states runs the checkpoint."""
    import csv

    from curiosity_rl import train as T
    from tests.test_train import TINY

    overlay = Path(__file__).resolve().parents[1] / "experiments" / "ablations" / "standup_curriculum.yaml"
    assert T.main(["--run-dir", str(tmp_path), *TINY, "--task", "push_door", "--max-iterations", "2",
                   "--overlay", str(overlay), "--set", "env.spawn.standup_curriculum=[0,4]"]) == 0
    run = tmp_path / "push_door" / "curiosity_cw100_seed0"
    rows = list(csv.DictReader(open(run / "metrics.csv")))
    # the mean over an iteration's 4 steps; like the reward schedule, the count moves on at its last step
    assert [float(r["Metrics/spawn_curriculum_progress"]) for r in rows] == [0.0625, 0.3125]
    capsys.readouterr()
    bench = load_benchmark("standup_from_states")
    assert bench.main(["--run", str(run), "--envs", "4", "--horizon", "0.1", "--fractions", "0", "1"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["starts"]) == {"paper spawn", "demo 0", "demo 1"}
    assert report["starts"]["demo 1"]["stood"] == 1.0  # the stood-up states stand on their first step


def test_settle_probe_holds_the_crouch_then_hands_over():
    probe = load_benchmark("standup_settle_probe")
    env = make("push_door", 4, seed=0, spawn={"biped_fraction": 0.0})
    act = probe.settling_policy(env, lambda obs: torch.ones(env.num_envs, env.num_actions), settle_s=0.1)  # 5 steps
    env.episode_length_buf[:] = torch.tensor([0, 4, 5, 9])
    actions = act(None).numpy()
    targets = env.default_joint_pos + env.leg_action_scale * actions[0]
    np.testing.assert_allclose(targets[:12], env.quadruped_joint_pos[:12], atol=1e-6)  # the crouch's targets
    assert (actions[0, 12:] == 0).all() and (actions[0] == actions[1]).all()  # wheels still; env 1 still settling
    assert (actions[2:] == 1).all()  # from the 0.1 s on, the policy's own actions
