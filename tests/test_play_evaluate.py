"""play.py (video, rerun recording) and evaluate.py (success table, OOD sweeps, errors)."""

import csv
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from curiosity_rl import evaluate as E
from curiosity_rl import play as P
from curiosity_rl import train as T
from curiosity_rl.config import load_task_config
from curiosity_rl.envs import make
from curiosity_rl.envs.registry import ood_sweeps
from tests.test_train import TINY

SMALL_VIDEO = ["--width", "96", "--height", "64"]


@pytest.fixture(scope="module")
def door_run(tmp_path_factory):
    """A one-iteration push-door run with a checkpoint."""
    root = tmp_path_factory.mktemp("runs")
    assert T.main(["--run-dir", str(root), *TINY, "--task", "push_door", "--max-iterations", "1"]) == 0
    return root / "push_door" / "curiosity_cw100_seed0"


def _frames(path):
    import imageio.v2 as imageio

    reader = imageio.get_reader(str(path))
    frames = [frame for frame in reader]
    reader.close()
    return frames


class TestPlay:
    def test_random_policy_video_through_the_cli(self, tmp_path):
        """The real command (own process, GL backend chosen before mujoco loads): 30 steps at the 50 Hz
        control rate give 30 frames, and the robot moves."""
        video = tmp_path / "random.mp4"
        env = dict(os.environ)
        env.pop("MUJOCO_GL", None)
        proc = subprocess.run([sys.executable, "-m", "curiosity_rl.play", "--task", "push_door", "--random-policy",
                               "--video", str(video), "--max-steps", "30", "--fps", "50", *SMALL_VIDEO],
                              capture_output=True, text=True, env=env, timeout=300)
        assert proc.returncode == 0, proc.stderr
        assert "30 frames" in proc.stdout
        frames = _frames(video)
        assert len(frames) == 30
        assert frames[0].shape == (64, 96, 3)
        assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.5  # not all alike

    def test_fps_resamples_and_episodes_concatenate(self, tmp_path):
        video = tmp_path / "two.mp4"
        args = P.build_parser().parse_args(["--task", "package", "--random-policy", "--video", str(video),
                                            "--max-steps", "25", "--episodes", "2", "--fps", "30",
                                            "--no-overlay", *SMALL_VIDEO])
        summary = P.play(args)
        # 25 steps of 20 ms = 0.5 s per episode: frames at 0, 1/30, ... < 0.5 s, i.e. 15 per episode.
        assert summary["episodes"] == 2 and summary["frames"] == 30
        assert len(_frames(video)) == 30

    def test_rerun_recording_reads_back(self, tmp_path, door_run):
        rrd = tmp_path / "door.rrd"
        assert P.main(["--run", str(door_run), "--rerun", str(rrd), "--max-steps", "10"]) == 0
        proc = subprocess.run([sys.executable, "-m", "rerun", "rrd", "print", str(rrd)], capture_output=True,
                              text=True, timeout=120, env=dict(os.environ, HOME=str(tmp_path)))
        assert proc.returncode == 0, proc.stderr
        for entity in ("/world/bodies/base", "/world/bodies/door", "/world/bodies/base/base_geom",
                       "/metrics/door_hinge_rad", "/metrics/task_reward", "/metrics/intrinsic_reward",
                       "/world/fov/cone", "/metrics/target_in_view"):
            assert f" - {entity} " in proc.stdout, entity

    def test_nothing_to_write_is_an_error(self, capsys):
        assert P.main(["--task", "push_door", "--random-policy"]) == 2
        assert "--video" in capsys.readouterr().err

    def test_task_without_random_policy_is_an_error(self, capsys, tmp_path):
        assert P.main(["--task", "push_door", "--video", str(tmp_path / "x.mp4")]) == 2
        assert "--random-policy" in capsys.readouterr().err

    def test_odd_frame_size_is_an_error(self, capsys, tmp_path):
        assert P.main(["--task", "push_door", "--random-policy", "--video", str(tmp_path / "x.mp4"),
                       "--width", "95", "--height", "64", "--max-steps", "2"]) == 2
        assert "even" in capsys.readouterr().err


class TestEvaluate:
    def test_table_and_csv(self, tmp_path, door_run, capsys):
        out = tmp_path / "eval"
        # 6 episodes on 4 envs: two batches, the second one cut to 2 episodes.
        assert E.main(["--run", str(door_run), "--episodes", "6", "--num-envs", "4", "--out", str(out)]) == 0
        printed = capsys.readouterr().out
        assert "in_distribution" in printed and "95% CI" in printed
        with open(out / "eval.csv", newline="") as f:
            (row,) = list(csv.DictReader(f))
        assert row["episodes"] == "6"
        rate = float(row["success_rate"])
        assert 0.0 <= float(row["ci95_low"]) <= rate <= float(row["ci95_high"]) <= 1.0
        with open(out / "eval_episodes.csv", newline="") as f:
            episodes = list(csv.DictReader(f))
        assert len(episodes) == 6
        # The door run spawns standing: every episode stands on its first step.
        assert [float(e["time_to_stand_s"]) for e in episodes] == [pytest.approx(0.02)] * 6
        assert float(row["stood_rate"]) == 1.0 and float(row["median_time_to_stand_s"]) == pytest.approx(0.02)

    def test_handle_height_sweep_writes_csv_and_plot(self, tmp_path, door_run):
        out = tmp_path / "ood"
        assert E.main(["--run", str(door_run), "--episodes", "8", "--ood", "handle_height", "--levels", "0", "0.4",
                       "--out", str(out)]) == 0
        assert (out / "ood_handle_height.png").stat().st_size > 0
        with open(out / "ood_handle_height_episodes.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        heights = {lvl: np.array([float(r["handle_height"]) for r in rows if r["level"] == lvl])
                   for lvl in ("0", "0.4")}
        assert np.allclose(heights["0"], 1.0)
        assert heights["0.4"].std() > 0.01 and heights["0.4"].min() >= 0.8 and heights["0.4"].max() <= 1.2

    def test_sweep_of_the_wrong_task_is_an_error(self, door_run, capsys):
        assert E.main(["--run", str(door_run), "--episodes", "2", "--ood", "package_bin"]) == 2
        assert "package_bin applies to ['package']" in capsys.readouterr().err

    def test_missing_run_directory(self, tmp_path, capsys):
        assert E.main(["--run", str(tmp_path / "nope"), "--episodes", "2"]) == 2
        assert "does not exist" in capsys.readouterr().err

    def test_run_without_checkpoint(self, tmp_path, door_run, capsys):
        empty = tmp_path / "empty_run"
        empty.mkdir()
        (empty / "config.yaml").write_text((door_run / "config.yaml").read_text())
        assert E.main(["--run", str(empty), "--episodes", "2"]) == 2
        assert "no checkpoint" in capsys.readouterr().err

    def test_missing_checkpoint_lists_the_run_checkpoints(self, door_run, capsys):
        assert E.main(["--run", str(door_run), "--checkpoint", "model_999.pt", "--episodes", "2"]) == 2
        err = capsys.readouterr().err
        assert "model_999.pt" in err and "model_0.pt" in err


class TestSweepsChangeTheScene:
    """Each --ood option's overrides reach the env's resets and stay inside the requested range."""

    def _params(self, task, sweep, level, n=32):
        cfg = load_task_config(task)
        env = make(task, n, cfg=None, overrides=ood_sweeps(task)[sweep].overrides(cfg, level))
        return env.episode_parameters()

    def test_pose_multiplies_the_training_ranges(self):
        p1, p3 = self._params("push_door", "pose", 1.0), self._params("push_door", "pose", 3.0)
        assert np.abs(p1["base_x"]).max() <= 0.3 and np.abs(p1["base_yaw"]).max() <= 0.5
        assert np.abs(p3["base_x"]).max() <= 0.9 and np.abs(p3["base_yaw"]).max() <= 1.5
        assert np.abs(p3["base_x"]).max() > 0.3 and np.abs(p3["base_yaw"]).max() > 0.5

    def test_package_and_bin_positions(self):
        p0, p4 = self._params("package", "package_bin", 0.0), self._params("package", "package_bin", 0.4)
        for key in ("package_x", "package_y", "bin_x", "bin_y"):
            assert np.ptp(p0[key]) == 0.0
            assert np.ptp(p4[key]) > 0.05, key
            assert np.abs(p4[key] - p0[key][0]).max() <= 0.2 + 1e-9, key

    def test_bin_stays_clear_of_the_table(self):
        p = self._params("package", "package_bin", 0.4, n=256)
        assert p["bin_y"].max() <= -0.68 + 1e-9  # table half-width 0.4 + bin half-width 0.28

    def test_handle_height(self):
        p = self._params("pull_door", "handle_height", 0.3)
        assert p["handle_height"].min() >= 0.85 - 1e-9 and p["handle_height"].max() <= 1.15 + 1e-9
        assert np.ptp(p["handle_height"]) > 0.05


@pytest.mark.parametrize("k,n,low,high", [(0, 10, 0.0, 0.2775), (5, 10, 0.2366, 0.7634), (10, 10, 0.7225, 1.0)])
def test_wilson_interval(k, n, low, high):
    lo, hi = E.wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=1e-4) and hi == pytest.approx(high, abs=1e-4)


class TestStochasticRollout:
    def test_sampled_actions_differ_from_the_mean_and_repeat_with_the_seed(self, door_run):
        from curiosity_rl.rollout import open_rollout

        def first_actions(stochastic, seed):
            env, policy, _ = open_rollout(str(door_run), None, 4, seed, stochastic=stochastic)
            obs, _ = env.get_observations(), None
            return policy(obs)

        mean = first_actions(False, 7)
        sampled, again = first_actions(True, 7), first_actions(True, 7)
        assert torch.equal(sampled, again)  # the rollout's seed fixes the samples
        # the actor's initial std is 1: samples lie about one unit from the mean
        assert 0.3 < float((sampled - mean).std()) < 3.0
        assert not torch.equal(first_actions(True, 8), sampled)
