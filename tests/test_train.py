"""Training entry point: runs, CSV, checkpoints, resume, config errors, RND state."""

import csv

import numpy as np
import pytest
import torch
import yaml

from curiosity_rl import train as T
from curiosity_rl.config import ConfigError
from curiosity_rl.run_dir import runner_cfg

TINY = ["--num-envs", "4", "--set", "train.num_steps_per_env=4", "--set", "train.save_interval=1",
        "--set", "train.actor.hidden_dims=[8]", "--set", "train.critic.hidden_dims=[8]",
        "--set", "train.algorithm.num_mini_batches=1", "--set", "train.algorithm.num_learning_epochs=1"]


def _run(tmp_path, *args):
    return T.main(["--run-dir", str(tmp_path), *TINY, *args])


def _rows(run_dir):
    with open(run_dir / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("task", ["push_door", "pull_door", "package"])
@pytest.mark.parametrize("reward", ["curiosity", "sparse", "dense"])
def test_two_iterations_every_task_and_reward(tmp_path, task, reward):
    assert _run(tmp_path, "--task", task, "--reward", reward, "--max-iterations", "2") == 0
    cw = {"pull_door": 200}.get(task, 100)  # the task YAML's rnd.weight (the pull door's is raised)
    name = f"curiosity_cw{cw}_seed0" if reward == "curiosity" else f"{reward}_seed0"
    run_dir = tmp_path / task / name
    rows = _rows(run_dir)
    assert [r["iteration"] for r in rows] == ["0", "1"]
    assert (run_dir / "config.yaml").exists() and (run_dir / "policy.onnx").exists()
    assert ("Loss/rnd" in rows[0]) == (reward == "curiosity")  # RND trained only with curiosity


class TestRunDirectory:
    def test_csv_columns_checkpoint_and_onnx(self, tmp_path):
        # 0.1 s episodes, so that episodes end and the per-episode columns appear.
        assert _run(tmp_path, "--task", "push_door", "--max-iterations", "3", "--cw", "50", "--seed", "3",
                    "--set", "env.episode_length_s=0.1") == 0
        run_dir = tmp_path / "push_door" / "curiosity_cw50_seed3"
        rows = _rows(run_dir)
        assert len(rows) == 3
        for column in ("iteration", "env_steps", "wall_s", "Train/mean_reward", "Rnd/mean_extrinsic_reward",
                       "Rnd/mean_intrinsic_reward", "Rnd/weight", "Metrics/success_rate", "Episode_Reward/height",
                       "Loss/surrogate", "Loss/rnd", "Loss/learning_rate", "Policy/mean_std",
                       "Metrics/standing_fraction"):
            assert column in rows[0], column
        assert [int(r["env_steps"]) for r in rows] == [16, 32, 48]
        assert float(rows[0]["Rnd/weight"]) == pytest.approx(50 * 0.02)
        assert (run_dir / "model_2.pt").exists() and (run_dir / "policy.onnx").exists()

    def test_resume_continues_iterations_and_appends_csv(self, tmp_path):
        args = ["--task", "push_door", "--reward", "sparse"]
        assert _run(tmp_path, *args, "--max-iterations", "2") == 0
        run_dir = tmp_path / "push_door" / "sparse_seed0"
        first = _rows(run_dir)
        assert _run(tmp_path, *args, "--max-iterations", "4", "--resume") == 0
        rows = _rows(run_dir)
        assert [r["iteration"] for r in rows] == ["0", "1", "2", "3"]
        assert rows[:2] == first  # appended, not overwritten
        assert float(rows[2]["wall_s"]) >= float(rows[1]["wall_s"])
        assert (run_dir / "model_3.pt").exists()

    def test_existing_run_is_not_overwritten(self, tmp_path, capsys):
        args = ["--task", "push_door", "--reward", "sparse", "--max-iterations", "1"]
        assert _run(tmp_path, *args) == 0
        assert _run(tmp_path, *args) == 2
        assert "pass --resume" in capsys.readouterr().err

    def test_resume_with_a_different_config_is_refused(self, tmp_path, capsys):
        args = ["--task", "push_door", "--reward", "sparse", "--max-iterations", "1"]
        assert _run(tmp_path, *args) == 0
        assert _run(tmp_path, *args, "--resume", "--set", "env.rewards.weights.height=0.3") == 2
        assert "env.rewards.weights.height" in capsys.readouterr().err

    def test_resume_of_a_run_that_predates_a_config_key(self, tmp_path, capsys):
        args = ["--task", "push_door", "--reward", "sparse"]
        assert _run(tmp_path, *args, "--max-iterations", "1") == 0
        config = tmp_path / "push_door" / "sparse_seed0" / "config.yaml"
        saved = yaml.safe_load(config.read_text())
        del saved["env"]["sim"]["tolerance"]  # as written before the key existed
        config.write_text(yaml.safe_dump(saved, sort_keys=False))
        assert _run(tmp_path, *args, "--max-iterations", "2", "--resume") == 0
        assert "env.sim.tolerance" in capsys.readouterr().out
        assert yaml.safe_load(config.read_text())["env"]["sim"]["tolerance"] == pytest.approx(1e-8)

    def test_resume_without_run(self, tmp_path, capsys):
        assert _run(tmp_path, "--task", "push_door", "--max-iterations", "1", "--resume") == 2
        assert "no run to resume" in capsys.readouterr().err


class TestFork:
    """--fork-from: a new run that starts from another run's checkpoint under a changed config."""

    ARGS = ["--task", "push_door", "--reward", "sparse"]

    def _source(self, tmp_path):
        assert _run(tmp_path / "a", *self.ARGS, "--max-iterations", "3") == 0
        return tmp_path / "a" / "push_door" / "sparse_seed0"

    def test_fork_continues_the_source_under_the_new_config(self, tmp_path, capsys, monkeypatch):
        monkeypatch.chdir(tmp_path)  # fork.yaml names a source under the working directory relative to it
        source = self._source(tmp_path)
        assert _run(tmp_path / "b", *self.ARGS, "--max-iterations", "5", "--fork-from", str(source / "model_1.pt"),
                    "--set", "train.algorithm.entropy_coef=0.0") == 0
        fork = tmp_path / "b" / "push_door" / "sparse_seed0"
        rows, source_rows = _rows(fork), _rows(source)
        assert [r["iteration"] for r in rows] == ["0", "1", "2", "3", "4"]
        assert rows[:2] == source_rows[:2]  # the source's history up to the checkpoint, then the fork's own
        assert yaml.safe_load((fork / "config.yaml").read_text())["train"]["algorithm"]["entropy_coef"] == 0.0
        record = yaml.safe_load((fork / "fork.yaml").read_text())
        assert record["iteration"] == 1 and record["forked_from"] == "a/push_door/sparse_seed0/model_1.pt"
        assert record["config_differences"] == ["train.algorithm.entropy_coef: 0.005 (source) vs 0.0 (command line)"]
        # It starts from the source's weights: the copied checkpoint equals the source's.
        copied = torch.load(fork / "model_1.pt", weights_only=False)["actor_state_dict"]
        original = torch.load(source / "model_1.pt", weights_only=False)["actor_state_dict"]
        assert all(torch.equal(copied[k], original[k]) for k in original)
        assert (fork / "model_4.pt").exists()
        assert _rows(source) == source_rows  # the source run is not touched
        assert _run(tmp_path / "b", *self.ARGS, "--max-iterations", "6", "--resume",
                    "--set", "train.algorithm.entropy_coef=0.0") == 0  # a fork resumes like any run
        assert len(_rows(fork)) == 6

    @pytest.mark.parametrize("case, message", [
        ("other_task", "is of a push_door run; this command trains package"),
        ("missing", "no model_9.pt in"),
        ("bad_name", "not named like a checkpoint"),
        ("too_few_iterations", "must be more than that"),
        ("with_resume", "pass one of them"),
        ("other_networks", "does not fit this config's networks"),
        ("existing_run", "already holds a run"),
    ])
    def test_bad_fork_names_the_problem_and_writes_nothing(self, tmp_path, capsys, case, message):
        source = self._source(tmp_path)
        args, checkpoint = list(self.ARGS) + ["--max-iterations", "5"], source / "model_1.pt"
        if case == "other_task":
            args = ["--task", "package", "--reward", "sparse", "--max-iterations", "5"]
        elif case == "missing":
            checkpoint = source / "model_9.pt"
        elif case == "bad_name":
            checkpoint = source / "config.yaml"
        elif case == "too_few_iterations":
            args[-1] = "2"
        elif case == "with_resume":
            args.append("--resume")
        elif case == "other_networks":
            args += ["--set", "train.actor.hidden_dims=[16]"]
        elif case == "existing_run":
            assert _run(tmp_path / "b", *self.ARGS, "--max-iterations", "1") == 0
        before = sorted(p.name for p in (tmp_path / "b").rglob("*")) if (tmp_path / "b").exists() else []
        assert _run(tmp_path / "b", *args, "--fork-from", str(checkpoint)) == 2
        assert message in capsys.readouterr().err
        after = sorted(p.name for p in (tmp_path / "b").rglob("*")) if (tmp_path / "b").exists() else []
        assert after == before


class TestCsvWriter:
    def test_new_column_mid_run_rewrites_header(self, tmp_path):
        from curiosity_rl.csv_logging import CsvLogWriter, read_metrics

        w = CsvLogWriter(str(tmp_path))
        w.add_scalar("a", 1.0, 0)
        w.end_iteration(0, 10, 1.0)
        w.add_scalar("a", 2.0, 1)
        w.add_scalar("b", 5.0, 1)
        w.end_iteration(1, 20, 2.0)
        rows = read_metrics(tmp_path / "metrics.csv")
        assert rows[0]["a"] == "1.0" and rows[0]["b"] == "" and rows[1]["b"] == "5.0"
        w2 = CsvLogWriter(str(tmp_path))  # reopened on resume: keeps the header, appends
        w2.add_scalar("b", 6.0, 2)
        w2.end_iteration(2, 30, 3.0)
        assert [r["iteration"] for r in read_metrics(tmp_path / "metrics.csv")] == ["0", "1", "2"]


class TestConfig:
    def test_unknown_set_key(self, tmp_path, capsys):
        assert _run(tmp_path, "--task", "push_door", "--set", "train.algoritm.gamma=0.9") == 2
        assert "unknown key 'train.algoritm'" in capsys.readouterr().err

    def test_wrong_type_names_key_value_and_type_and_writes_nothing(self, tmp_path, capsys):
        assert _run(tmp_path, "--task", "push_door", "--set", "env.sim.decimation=abc") == 2
        err = capsys.readouterr().err
        assert "'env.sim.decimation' expects an integer (default 2), got 'abc' (a string)" in err
        assert not (tmp_path / "push_door").exists()
        assert _run(tmp_path, "--task", "push_door", "--max-iterations", "1", "--set", "env.sim.decimation=2") == 0

    def test_value_the_env_refuses_writes_nothing(self, tmp_path, capsys):
        """A well-typed value that the env rejects fails before the run directory exists, so the corrected
        command starts the run instead of asking for --resume."""
        assert _run(tmp_path, "--task", "push_door", "--set", "env.sim.solver=Jacobi") == 2
        assert "sim.solver must be one of" in capsys.readouterr().err
        assert not (tmp_path / "push_door").exists()

    def test_unknown_task(self, tmp_path):
        with pytest.raises(SystemExit):
            T.main(["--task", "open_window"])

    def test_cw_with_sparse_is_an_error(self):
        args = T.build_parser().parse_args(["--task", "push_door", "--reward", "sparse", "--cw", "50"])
        with pytest.raises(ConfigError, match="applies to --reward curiosity only"):
            T.resolve_config(args)

    def test_rnd_state_is_the_curiosity_state(self):
        args = T.build_parser().parse_args(["--task", "push_door"])
        train_cfg = runner_cfg(T.resolve_config(args))
        assert train_cfg["obs_groups"]["rnd_state"] == ["rnd_state"]
        assert train_cfg["algorithm"]["rnd_cfg"]["predictor_hidden_dims"] == [5, 5]
        assert train_cfg["algorithm"]["rnd_cfg"]["target_hidden_dims"] == [5]
        assert train_cfg["algorithm"]["rnd_cfg"]["reward_normalization"] is False

    def test_full_obs_rnd(self):
        args = T.build_parser().parse_args(["--task", "push_door", "--overlay",
                                            "experiments/ablations/full_obs_rnd.yaml"])
        assert runner_cfg(T.resolve_config(args))["obs_groups"]["rnd_state"] == ["policy"]

    def test_sparse_has_no_rnd(self):
        args = T.build_parser().parse_args(["--task", "package", "--reward", "sparse"])
        train_cfg = runner_cfg(T.resolve_config(args))
        assert "rnd_cfg" not in train_cfg["algorithm"] and "rnd_state" not in train_cfg["obs_groups"]

    def test_dense_weights_per_task_kind(self):
        door = T.resolve_config(T.build_parser().parse_args(["--task", "pull_door", "--reward", "dense"]))
        assert door["env"]["rewards"]["weights"]["dense_hinge_angle"] > 0 and not door["rnd"]["enabled"]
        pkg = T.resolve_config(T.build_parser().parse_args(["--task", "package", "--reward", "dense"]))
        assert pkg["env"]["rewards"]["weights"]["dense_package_bin"] > 0


class TestSchedule:
    def test_schedule_scale(self):
        from curiosity_rl.envs.rewards import schedule_scale

        s = {"enabled": True, "discovery_iterations": 1000, "ramp_iterations": 500, "discovery_scale": 0.1}
        assert [schedule_scale(i, s) for i in (0, 999, 1000, 1250, 1500, 3000)] == pytest.approx(
            [0.1, 0.1, 0.1, 0.55, 1.0, 1.0])
        assert schedule_scale(0, {**s, "enabled": False}) == 1.0

    def test_env_applies_schedule_to_standing_and_shaping(self):
        from curiosity_rl.envs import make

        env = make("package", 2, seed=0)
        assert env.rewards.group_scale == {"task": 1.0, "standing": 0.1, "shaping": 0.1, "dense": 1.0}
        env.set_learning_iteration(1250)
        assert env.rewards.group_scale["standing"] == pytest.approx(0.55)


class TestGatedSchedule:
    """schedule.ramp_start_success: the ramp waits for the training success (an overlay, not the paper)."""

    CFG = {"enabled": True, "discovery_iterations": 3, "ramp_iterations": 4, "discovery_scale": 0.1,
           "groups": ["standing", "shaping"], "ramp_start_success": 0.5, "ramp_start_window": 2}

    def test_ramp_opens_after_the_window_reaches_the_threshold_and_not_before_the_earliest_start(self):
        from curiosity_rl.envs.rewards import RewardSchedule

        sched = RewardSchedule(self.CFG)
        # 1: mean 0.9, but the ramp may start at 3 at the earliest; None (no episode ended) is skipped
        for iteration, success in enumerate([0.9, 0.9, 0.0, 0.2, None, 0.7]):
            sched.end_iteration(iteration, success)
            assert sched.ramp_start is None, iteration
        sched.end_iteration(6, 0.4)  # window [0.7, 0.4]: mean 0.55
        assert sched.ramp_start == 7
        assert [sched.scale(i) for i in (0, 6, 7, 9, 11, 20)] == pytest.approx([0.1, 0.1, 0.1, 0.55, 1.0, 1.0])
        sched.end_iteration(7, 0.0)  # once open, it stays open
        assert sched.ramp_start == 7

    def test_earliest_start_and_replay_give_the_live_decision(self):
        from curiosity_rl.envs.rewards import RewardSchedule

        successes = [0.0, 0.6, 0.6, 0.6, 0.6]
        live = RewardSchedule(self.CFG)
        for iteration, success in enumerate(successes):
            live.end_iteration(iteration, success)
        assert live.ramp_start == 3  # window full and above at iteration 2, the earliest start is 3
        resumed = RewardSchedule(self.CFG)
        resumed.replay(dict(enumerate(successes)), 5)
        assert resumed.ramp_start == live.ramp_start
        with pytest.raises(ValueError, match=r"lacks iterations \[2\]"):
            resumed.replay({0: 0.0, 1: 0.6}, 3)

    def test_ungated_is_the_paper_schedule(self):
        from curiosity_rl.envs.rewards import RewardSchedule, schedule_scale

        cfg = {**self.CFG, "ramp_start_success": None}
        sched = RewardSchedule(cfg)
        assert not sched.gated and sched.ramp_start == 3
        assert [sched.scale(i) for i in range(9)] == [schedule_scale(i, cfg) for i in range(9)]

    @pytest.mark.parametrize("bad", [0.0, 1.5, "half", True])
    def test_bad_threshold_names_the_key(self, bad):
        from curiosity_rl.envs.rewards import RewardSchedule

        with pytest.raises(ValueError, match="schedule.ramp_start_success must be a number in"):
            RewardSchedule({**self.CFG, "ramp_start_success": bad})

    def test_env_opens_the_ramp_from_its_episodes(self):
        """Every step ends every episode successfully: the gate opens after iteration 1 (window 2)."""
        from curiosity_rl.envs import make
        from curiosity_rl.envs.registry import load_config

        cfg = load_config("package", overrides=[
            "train.num_steps_per_env=2", "schedule.discovery_iterations=1", "schedule.ramp_start_success=0.5",
            "schedule.ramp_start_window=2", "schedule.ramp_iterations=2"])
        env = make("package", 2, seed=0, cfg=cfg)
        env._task_success = lambda state: np.ones(env.num_envs, dtype=bool)
        env.max_episode_length = 1  # every step is an episode's last
        logs = [env.step(torch.zeros(2, 16))[3]["log"] for _ in range(8)]
        assert [log.get("Metrics/reward_ramp_start") for log in logs] == [None, -1.0, None, 2.0] + [None, 2.0] * 2
        assert env.reward_schedule.ramp_start == 2
        assert env.rewards.group_scale["standing"] == pytest.approx(1.0)  # iteration 4 = ramp start + 2
        resumed = make("package", 2, seed=0, cfg=cfg)
        resumed.set_learning_iteration(3, {0: 1.0, 1: 1.0, 2: 1.0})
        assert resumed.reward_schedule.ramp_start == 2
        assert resumed.rewards.group_scale["standing"] == pytest.approx(0.55)
        with pytest.raises(ValueError, match="needs the run's logged success"):
            resumed.set_learning_iteration(3)

    def test_training_resumes_a_gated_run(self, tmp_path):
        args = ["--task", "package", "--set", "schedule.ramp_start_success=0.5", "--set", "env.episode_length_s=0.1"]
        assert _run(tmp_path, *args, "--max-iterations", "2") == 0
        assert _run(tmp_path, *args, "--max-iterations", "3", "--resume") == 0
        rows = _rows(tmp_path / "package" / "curiosity_cw100_seed0")
        assert [r["Metrics/reward_ramp_start"] for r in rows] == ["-1.0"] * 3  # no package reaches the bin


class TestTorchrun:
    """curiosity_rl.distributed: what each torchrun rank does. The NCCL process group itself needs GPUs."""

    def test_rank_from_torchrun_variables(self):
        from curiosity_rl.distributed import Rank, current_rank

        assert current_rank({}) == Rank() and not Rank().distributed and Rank().writes
        r = current_rank({"WORLD_SIZE": "4", "RANK": "3", "LOCAL_RANK": "1", "LOCAL_WORLD_SIZE": "2"})
        assert (r.world_size, r.rank, r.local_rank, r.local_world_size) == (4, 3, 1, 2) and not r.writes
        with pytest.raises(ValueError, match="WORLD_SIZE='two' is not an integer"):
            current_rank({"WORLD_SIZE": "two"})
        with pytest.raises(ValueError, match="inconsistent torchrun variables"):
            current_rank({"WORLD_SIZE": "2", "RANK": "2", "LOCAL_RANK": "0"})

    def test_device_seed_and_threads_per_rank(self):
        from curiosity_rl.distributed import Rank, apply_to_config, rank_device

        one, second = Rank(), Rank(world_size=2, rank=1, local_rank=1, local_world_size=2)
        assert rank_device("cpu", one, False) == "cpu"
        with pytest.raises(ValueError, match="torch sees no GPU here"):
            rank_device("cuda", one, False)  # --profile gpu on a machine without one
        assert rank_device("cuda", second, True) == "cuda:1"
        with pytest.raises(ValueError, match="pass --profile gpu"):
            rank_device("cpu", second, True)
        with pytest.raises(ValueError, match="needs CUDA"):
            rank_device("cuda", second, False)
        cfg = {"env": {"seed": 5, "sim": {"nthread": 0}}}
        assert apply_to_config(cfg, one)["env"] == {"seed": 5, "sim": {"nthread": 0}}
        out = apply_to_config(cfg, second)["env"]
        assert out["seed"] == 6 and out["sim"]["nthread"] >= 1

    def test_torchrun_without_a_gpu_is_refused_before_anything_is_written(self, tmp_path, capsys, monkeypatch):
        monkeypatch.setenv("WORLD_SIZE", "2")
        monkeypatch.setenv("RANK", "0")
        monkeypatch.setenv("LOCAL_RANK", "0")
        assert _run(tmp_path, "--task", "push_door", "--max-iterations", "1") == 2
        assert "pass --profile gpu" in capsys.readouterr().err
        assert _run(tmp_path, "--task", "push_door", "--max-iterations", "1", "--device", "cuda") == 2
        assert "needs CUDA" in capsys.readouterr().err
        assert not (tmp_path / "push_door").exists()

    def test_only_rank_zero_touches_the_run_directory(self, tmp_path, monkeypatch):
        """Rank 1 of a (faked, single-process) launch trains but writes nothing; rank 0 then writes the run."""
        from rsl_rl.runners import OnPolicyRunner

        monkeypatch.setattr(T, "rank_device", lambda device, rank, cuda: "cpu")
        monkeypatch.setattr(OnPolicyRunner, "_configure_multi_gpu", _single_process_multi_gpu)
        monkeypatch.setenv("WORLD_SIZE", "2")
        monkeypatch.setenv("LOCAL_RANK", "1")
        monkeypatch.setenv("RANK", "1")
        assert _run(tmp_path, "--task", "push_door", "--seed", "3", "--max-iterations", "2") == 0
        assert not (tmp_path / "push_door").exists()
        monkeypatch.setenv("LOCAL_RANK", "0")
        monkeypatch.setenv("RANK", "0")
        assert _run(tmp_path, "--task", "push_door", "--seed", "3", "--max-iterations", "2") == 0
        run = tmp_path / "push_door" / "curiosity_cw100_seed3"  # named by the launch's seed, not seed + rank
        assert len(_rows(run)) == 2 and (run / "model_1.pt").exists()
        assert yaml.safe_load((run / "config.yaml").read_text())["env"]["seed"] == 3


def _single_process_multi_gpu(runner) -> None:
    runner.gpu_world_size, runner.is_distributed = 1, False
    runner.gpu_local_rank = runner.gpu_global_rank = 0
    runner.cfg["multi_gpu"] = None
