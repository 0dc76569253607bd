"""Exploration snapshots (curiosity_rl/exploration.py): what is logged, and that logging changes nothing."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch

from curiosity_rl import exploration as E
from curiosity_rl import train as T
from curiosity_rl.envs import make
from curiosity_rl.envs.registry import load_config
from tests.test_train import TINY

ONE_THREAD = ["--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]


def _train(root, *args):
    return T.main(["--run-dir", str(root), *TINY, *ONE_THREAD, *args])


def _rows(run_dir):
    with open(run_dir / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


def _every(n, samples=8, rnd_every=2):
    return ["--set", f"run.exploration.every={n}", "--set", f"run.exploration.samples={samples}",
            "--set", f"run.exploration.rnd_every={rnd_every}"]


class TestLogging:
    def test_snapshot_iterations_sizes_and_packed_rnd(self, tmp_path):
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "7", *_every(3, 8, 2)) == 0
        s = E.load(tmp_path / "push_door" / "curiosity_cw100_seed0")
        np.testing.assert_array_equal(s.iterations, [0, 3, 6])
        assert s.samples.shape == (3, 8, 5) and s.rnd_error.shape == (3, 8)
        assert np.isfinite(s.samples).all() and (s.rnd_error > 0).all()
        np.testing.assert_array_equal(s.rnd_iterations, [0, 6])  # every 2nd snapshot
        assert [d.name for d in s.dims][:2] == ["hinge angle", "handle angle"]
        # the packed modules rebuild RND: at the last iteration they give the final checkpoint's errors
        rnd = E.unpack_rnd(s.rnd, s.rnd_params[-1])
        saved = torch.load(tmp_path / "push_door" / "curiosity_cw100_seed0" / "model_6.pt", weights_only=False)
        for key, value in saved["rnd_state_dict"].items():
            torch.testing.assert_close(rnd.state_dict()[key].to(value.dtype), value)

    def test_samples_capped_at_the_rollout_and_distinct(self):
        steps, envs = E.draw_pairs(seed=3, iteration=40, num_steps=4, num_envs=4, samples=100)
        assert len(steps) == 16 and len(set(zip(steps, envs))) == 16
        a = E.draw_pairs(1, 20, 24, 512, 128)
        b = E.draw_pairs(1, 20, 24, 512, 128)
        c = E.draw_pairs(1, 40, 24, 512, 128)
        np.testing.assert_array_equal(a[0], b[0])
        assert not np.array_equal(a[1], c[1])
        assert len(set(zip(*a))) == 128 and a[0].min() >= 0 and a[0].max() < 24

    def test_training_unchanged_by_logging(self, tmp_path):
        for flag in ("true", "false"):
            assert _train(tmp_path / flag, "--task", "package", "--max-iterations", "3", *_every(1),
                          "--set", f"run.exploration.enabled={flag}") == 0
        on, off = (_rows(tmp_path / f / "package" / "curiosity_cw100_seed0") for f in ("true", "false"))
        assert len(on) == len(off) == 3
        for a, b in zip(on, off):
            assert {k: v for k, v in a.items() if k != "wall_s" and not k.startswith("Perf")} == \
                   {k: v for k, v in b.items() if k != "wall_s" and not k.startswith("Perf")}
        assert (tmp_path / "true" / "package" / "curiosity_cw100_seed0" / E.EXPLORATION_FILE).is_file()
        assert not (tmp_path / "false" / "package" / "curiosity_cw100_seed0" / E.EXPLORATION_FILE).exists()

    def test_rnd_error_is_the_intrinsic_reward_before_its_weight(self):
        cfg = load_config("push_door", overrides=["env.num_envs=4", "env.sim.nthread=1"])
        env = make("push_door", cfg=cfg)
        from rsl_rl.extensions import RandomNetworkDistillation
        rnd = RandomNetworkDistillation(num_states=5, obs_groups={"rnd_state": ["rnd_state"]}, num_outputs=1,
                                        predictor_hidden_dims=[5, 5], target_hidden_dims=[5],
                                        state_normalization=True, weight=100.0)
        rnd.update_normalization(env.get_observations())
        obs = env.get_observations()
        reward = rnd.get_intrinsic_reward(obs)
        torch.testing.assert_close(E.rnd_error(rnd, obs["rnd_state"]) * 100.0, reward)

    def test_package_context_is_displacement_towards_the_bin_and_height(self):
        cfg = load_config("package", overrides=["env.num_envs=2", "env.sim.nthread=1"])
        env = make("package", cfg=cfg)
        ids = np.arange(2)
        start = env.exploration_context(ids)
        np.testing.assert_allclose(start[:, 0], 0.0, atol=1e-6)  # at its start
        bin_xy = np.asarray(env.body_pos[ids, env.bin_id, :2])
        towards = (bin_xy - env.package_start) / np.linalg.norm(bin_xy - env.package_start, axis=1, keepdims=True)
        env.qpos[:, env.package_qadr: env.package_qadr + 2] = env.package_start + 0.3 * towards
        env.qpos[:, env.package_qadr + 2] = 0.5
        np.testing.assert_allclose(env.exploration_context(ids), [[0.3, 0.5], [0.3, 0.5]], atol=1e-6)
        assert [d.name for d in env.exploration_spec().context] == ["package displacement towards the bin",
                                                                     "package height"]

    def test_sparse_run_logs_states_without_rnd_error(self, tmp_path):
        assert _train(tmp_path, "--task", "push_door", "--reward", "sparse", "--max-iterations", "2", *_every(1)) == 0
        s = E.load(tmp_path / "push_door" / "sparse_seed0")
        assert s.samples.shape == (2, 8, 5) and np.isnan(s.rnd_error).all() and s.rnd is None
        assert len(s.rnd_iterations) == 0


class TestContinuation:
    def test_resume_drops_snapshots_after_the_checkpoint_and_appends(self, tmp_path):
        run = tmp_path / "push_door" / "curiosity_cw100_seed0"
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "6", *_every(1),
                      "--set", "train.save_interval=3") == 0
        straight = E.load(run)
        for p in run.glob("model_*.pt"):
            if p.name not in ("model_0.pt", "model_3.pt"):
                p.unlink()  # as if the run had stopped after iteration 4, its last checkpoint model_3
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "6", *_every(1),
                      "--set", "train.save_interval=3", "--resume") == 0
        resumed = E.load(run)
        np.testing.assert_array_equal(resumed.iterations, np.arange(6))
        # the resumed iterations drew the same pairs as the straight run did
        np.testing.assert_array_equal(resumed.envs, straight.envs)
        np.testing.assert_array_equal(resumed.samples[:4], straight.samples[:4])

    def test_resume_over_snapshots_whose_pairs_source_is_unknown(self, tmp_path):
        """A format 1 file rewritten before the pairs' source was kept (archived grid runs): a resume gives
        its snapshots the run's source and goes on."""
        import json
        run = tmp_path / "push_door" / "curiosity_cw100_seed0"
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "4", *_every(1),
                      "--set", "train.save_interval=2") == 0
        straight = E.load(run)
        with np.load(run / E.EXPLORATION_FILE) as data:
            arrays = {k: data[k] for k in data.files if k != "pair_source"}
        meta = json.loads(str(arrays["meta"]))
        arrays["meta"] = np.array(json.dumps({**meta, "seed": None, "num_steps": None, "num_envs": None}))
        np.savez_compressed(run / E.EXPLORATION_FILE, **arrays)
        assert (E.load(run).steps == -1).all()
        for p in run.glob("model_*.pt"):
            if p.name != "model_2.pt":
                p.unlink()
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "4", *_every(1),
                      "--set", "train.save_interval=2", "--resume") == 0
        resumed = E.load(run)
        np.testing.assert_array_equal(resumed.iterations, np.arange(4))
        np.testing.assert_array_equal(resumed.steps, straight.steps)
        np.testing.assert_array_equal(resumed.envs, straight.envs)

    def test_fork_copies_the_snapshots_up_to_its_iteration(self, tmp_path):
        src = tmp_path / "push_door" / "curiosity_cw100_seed0"
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "4", *_every(1)) == 0
        assert _train(tmp_path / "fork", "--task", "push_door", "--max-iterations", "4", *_every(1),
                      "--fork-from", str(src / "model_1.pt"), "--set", "train.algorithm.entropy_coef=0.0") == 0
        forked = E.load(tmp_path / "fork" / "push_door" / "curiosity_cw100_seed0")
        np.testing.assert_array_equal(forked.iterations, [0, 1, 2, 3])
        np.testing.assert_array_equal(forked.samples[:2], E.load(src).samples[:2])

    def test_resume_with_another_sample_count_is_refused_before_writing(self, tmp_path, capsys):
        run = tmp_path / "push_door" / "curiosity_cw100_seed0"
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "2", *_every(1)) == 0
        before = (run / E.EXPLORATION_FILE).read_bytes()
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "3", *_every(1, samples=4), "--resume") == 2
        assert "run.exploration.samples" in capsys.readouterr().err
        assert (run / E.EXPLORATION_FILE).read_bytes() == before
        assert len(_rows(run)) == 2


class TestFileAndSettings:
    @pytest.mark.parametrize("override, message", [
        ("run.exploration.every=0", "run.exploration.every must be a whole number >= 1"),
        ("run.exploration.samples=-3", "run.exploration.samples must be a whole number >= 1"),
    ])
    def test_bad_settings_are_refused_before_anything_is_written(self, tmp_path, capsys, override, message):
        assert _train(tmp_path, "--task", "push_door", "--max-iterations", "1", "--set", override) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "push_door").exists()

    def test_format_1_files_are_read_and_format_2_regenerates_the_pairs(self, tmp_path):
        import json
        dims = [["a", "m", 0.0, 1.0], ["b", "m", 0.0, 1.0]]
        meta = {"format": 1, "task": "t", "n_state": 2, "dims": dims, "pairs": [["a", "b"]], "every": 20,
                "samples": 3, "rnd": None}
        np.savez_compressed(tmp_path / "v1.npz", meta=np.array(json.dumps(meta)), iterations=np.array([0]),
                            samples=np.full((1, 3, 2), 0.123456789, np.float32), steps=np.zeros((1, 3), np.int32),
                            envs=np.arange(3, dtype=np.int32)[None], rnd_error=np.full((1, 3), np.nan, np.float32),
                            rnd_iterations=np.zeros(0, np.int64), rnd_params=np.zeros((0, 0)))
        old = E.load(tmp_path / "v1.npz")
        assert old.samples.dtype == np.float32 and old.samples[0, 0, 0] == np.float32(0.123456789)
        steps, envs = E.draw_pairs(7, 40, 4, 2, 3)
        old.append(40, np.full((3, 2), 0.123456789), steps, envs, np.full(3, 0.5), None, source=(7, 4, 2))
        back = E.load(old.save(tmp_path / "v2.npz"))  # one snapshot of format 1, one recorded now
        np.testing.assert_array_equal(back.envs, [[0, 1, 2], envs])
        np.testing.assert_array_equal(back.steps, [[0, 0, 0], steps])
        np.testing.assert_array_equal(back.pair_source, [[-1, -1, -1], [7, 4, 2]])
        assert abs(back.samples[1, 0, 0] - 0.123456789) < 1e-4  # float16 on disk: 3 significant digits
        only_drawn = E.load(back.save(tmp_path / "v2b.npz"))
        only_drawn.keep_before(40)
        assert only_drawn.fill_sources((7, 4, 2)) == 1
        only_drawn.append(40, np.zeros((3, 2)), steps, envs, np.zeros(3), None, source=(7, 4, 2))
        with np.load(only_drawn.save(tmp_path / "v2c.npz")) as data:
            assert "steps" not in data.files  # every source known: the pairs are not stored
        np.testing.assert_array_equal(E.load(tmp_path / "v2c.npz").steps[0], E.draw_pairs(7, 0, 4, 2, 3)[0])

    def test_round_trip_and_refusals(self, tmp_path):
        spec_dims = make("push_door",
                         cfg=load_config("push_door", overrides=["env.num_envs=2"])).exploration_spec().dims
        s = E.Snapshots(task="push_door", dims=spec_dims, n_state=5, pairs=(("hinge angle", "handle angle"),),
                        every=20, samples_per_snapshot=3, rnd=None)
        s.append(0, np.ones((3, 5)), np.zeros(3), np.arange(3), np.full(3, np.nan), None)
        back = E.load(s.save(tmp_path / E.EXPLORATION_FILE))
        np.testing.assert_array_equal(back.samples, s.samples)
        assert back.dims == s.dims and back.pairs == s.pairs and back.column("handle angle") == 1
        with pytest.raises(E.ExplorationError, match="no exploration snapshots"):
            E.load(tmp_path / "nothing")
        (tmp_path / "bad.npz").write_bytes(b"not a zip")
        with pytest.raises(E.ExplorationError, match="not a readable exploration file"):
            E.load(tmp_path / "bad.npz")
        with pytest.raises(E.ExplorationError, match="known:"):
            back.column("door colour")
