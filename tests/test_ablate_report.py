"""ablate.py (grid, skip, resume, retry, Ray) and report.py (counts and means on hand-made CSVs)."""

import csv
import sys

import numpy as np
import pytest
import yaml

from curiosity_rl import ablate as A
from curiosity_rl import report as R
from curiosity_rl import train as T
from tests.test_train import TINY

GRID_TINY = [item for pair in zip(TINY[2::2], TINY[3::2]) for item in pair]  # the --set pairs of TINY


def _grid(out, *extra):
    return ["--task", "push_door", "--num-envs", "4", "--max-iterations", "2", "--workers", "2", "--threads", "1",
            "--out", str(out), *GRID_TINY, *extra]


def _iterations(run_dir):
    with open(run_dir / "metrics.csv", newline="") as f:
        return [int(r["iteration"]) for r in csv.DictReader(f)]


def _status(out):
    with open(out / "ablation_status.csv", newline="") as f:
        return {(r["reward"], r["seed"]): r for r in csv.DictReader(f)}


class TestLocalGrid:
    def test_two_by_two_grid_then_rerun_skips(self, tmp_path, capsys):
        out = tmp_path / "grid"
        assert A.main(_grid(out, "--rewards", "curiosity,sparse", "--seeds", "1-2")) == 0
        status = _status(out)
        assert sorted(status) == [("curiosity", "1"), ("curiosity", "2"), ("sparse", "1"), ("sparse", "2")]
        assert all(r["status"] == "done" and r["iterations"] == "2" for r in status.values())
        assert {k: r["cw"] for k, r in status.items()} == {  # the resolved default weight, none for sparse
            ("curiosity", "1"): "100", ("curiosity", "2"): "100", ("sparse", "1"): "", ("sparse", "2"): ""}
        for name in ("curiosity_cw100_seed1", "curiosity_cw100_seed2", "sparse_seed1", "sparse_seed2"):
            assert _iterations(out / "push_door" / name) == [0, 1]
        err = capsys.readouterr().err
        assert "done 4 / running 0 / failed 0 / remaining 0" in err
        before = (out / "push_door" / "sparse_seed1" / "metrics.csv").stat().st_mtime_ns
        assert A.main(_grid(out, "--rewards", "curiosity,sparse", "--seeds", "1-2")) == 0
        assert "4 complete run(s) skipped" in capsys.readouterr().err
        assert (out / "push_door" / "sparse_seed1" / "metrics.csv").stat().st_mtime_ns == before

    def test_interrupted_run_resumes_from_its_checkpoint(self, tmp_path):
        out = tmp_path / "grid"
        # A run that stopped after one of two iterations: checkpoint model_0.pt, no final export.
        args = ["--run-dir", str(out), *TINY, "--task", "push_door", "--reward", "sparse", "--seed", "1",
                "--max-iterations", "1", "--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]
        assert T.main(args) == 0
        run_dir = out / "push_door" / "sparse_seed1"
        (run_dir / "policy.onnx").unlink()
        assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1")) == 0
        assert _iterations(run_dir) == [0, 1]  # continued, not restarted, and no row twice
        log = (out / "logs" / "push_door" / "sparse_seed1.log").read_text()
        assert "--resume" in log and "resuming" in log

    def test_failed_run_is_retried_once_then_reported(self, tmp_path, capsys):
        out = tmp_path / "grid"
        # num_envs 0 passes the config but fails when the env is built.
        assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1", "--set", "env.num_envs=0")) == 1
        err = capsys.readouterr().err
        assert "retrying" in err and "after 2 attempts" in err
        assert "num_envs must be >= 1" in err  # the log's tail
        assert _status(out)[("sparse", "1")]["status"] == "failed"


class TestGridErrors:
    @pytest.mark.parametrize("flags,message", [
        (["--rewards", "curiosity,bogus"], "unknown formulations ['bogus']"),
        (["--seeds", "1-x"], "--seeds"),
        (["--seeds", "3-1"], "--seeds"),
        (["--cw", "100,abc"], "--cw"),
        (["--set", "env.nope=1"], "unknown key"),
    ])
    def test_bad_grid(self, tmp_path, capsys, flags, message):
        assert A.main(["--task", "push_door", "--out", str(tmp_path), *flags]) == 2
        assert message in capsys.readouterr().err

    def test_ray_missing_names_the_install_command(self, tmp_path, capsys, monkeypatch):
        monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
        assert A.main(["--task", "push_door", "--rewards", "sparse", "--seeds", "1", "--backend", "ray",
                       "--out", str(tmp_path)]) == 2
        assert 'pip install -e ".[ray]"' in capsys.readouterr().err

    def test_seed_ranges(self):
        assert A.parse_int_list("1-3,7", "--seeds") == [1, 2, 3, 7]
        with pytest.raises(A.AblationError):
            A.parse_int_list("1,1", "--seeds")


@pytest.mark.ray
def test_ray_backend_on_a_local_two_cpu_ray(tmp_path):
    """Marked `ray`: needs `pip install -e ".[ray]"` (not in CI; run with `pytest -m ray`)."""
    ray = pytest.importorskip("ray")
    out = tmp_path / "grid"
    try:
        assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1-2", "--backend", "ray")) == 0
    finally:
        ray.shutdown()
    assert all(r["status"] == "done" for r in _status(out).values())
    assert _iterations(out / "push_door" / "sparse_seed2") == [0, 1]


def _write_run(root, task, name, success, intrinsic=None, task_reward=None):
    run_dir = root / task / name
    run_dir.mkdir(parents=True)
    with open(run_dir / "metrics.csv", "w", newline="") as f:
        writer = csv.writer(f)
        header = ["iteration", "wall_s", "Metrics/success_rate", "Episode_Reward/door_opened"]
        header += ["Rnd/mean_intrinsic_reward"] if intrinsic is not None else []
        writer.writerow(header)
        for i, s in enumerate(success):
            row = [i, float(i), s, task_reward[i] if task_reward else s]
            row += [intrinsic[i]] if intrinsic is not None else []
            writer.writerow(row)


class TestReport:
    def test_counts_and_means_equal_hand_computed_values(self, tmp_path):
        root = tmp_path / "grid"
        # Final success over the last 2 iterations: 0.9, 0.5, 0.1 (curiosity) and 0.0 (sparse).
        _write_run(root, "push_door", "curiosity_cw100_seed1", [0.0, 0.8, 1.0], intrinsic=[3.0, 2.0, 1.0])
        _write_run(root, "push_door", "curiosity_cw100_seed2", [0.0, 0.4, 0.6], intrinsic=[5.0, 2.0, 1.0])
        _write_run(root, "push_door", "curiosity_cw100_seed3", [0.0, 0.2, 0.0], intrinsic=[1.0, 1.0, 1.0])
        _write_run(root, "push_door", "sparse_seed1", [0.0, 0.0, 0.0])
        rows = {r["formulation"]: r for r in R.report(root, threshold=0.25, window=2)}
        cur, sparse = rows["curiosity_cw100"], rows["sparse"]
        assert (cur["runs"], cur["successful"]) == (3, 2)
        assert cur["success_mean_successful"] == pytest.approx(0.7)
        assert cur["success_std_successful"] == pytest.approx(0.2)
        assert cur["success_mean_all"] == pytest.approx(0.5)
        assert cur["best"] == pytest.approx(0.9)
        assert (sparse["runs"], sparse["successful"]) == (1, 0)
        assert np.isnan(sparse["success_mean_successful"])
        text = (root / "report.md").read_text()
        assert "| push_door | curiosity_cw100 | 3 | 2 / 3 | 70% ± 20% | 50% | 90% | best policy 99% |" in text
        assert "| push_door | sparse | 3 | 0 / 1 | - | 0% | 0% | not learned (stands still) |" in text
        for fig in ("fig4.png", "fig5.png", "fig8.png"):
            assert (root / fig).stat().st_size > 0

    def test_runs_short_of_their_budget_are_counted_in_flight_not_as_failures(self, tmp_path):
        root = tmp_path / "grid"
        _write_run(root, "push_door", "curiosity_cw100_seed1", [0.0, 0.8, 1.0])
        _write_run(root, "push_door", "curiosity_cw100_seed2", [0.0, 0.0, 0.0])
        _write_run(root, "push_door", "curiosity_cw100_seed3", [0.0, 0.0])  # 2 of its 3 iterations
        for seed, budget in ((1, 3), (2, 3), (3, 3)):
            (root / "push_door" / f"curiosity_cw100_seed{seed}" / "config.yaml").write_text(yaml.safe_dump(
                {"env": {"task": {"name": "push_door"}}, "run": {"max_iterations": budget}}))
        rows = R.report(root, threshold=0.25, window=2)
        assert (rows[0]["runs"], rows[0]["successful"], rows[0]["in_flight"]) == (2, 1, 1)
        assert rows[0]["success_mean_all"] == pytest.approx(0.45) and rows[0]["iterations"] == 3
        assert "| push_door | curiosity_cw100 | 3 | 1 / 2 (+1 in flight) | 90% ± 0% | 45% | 90% |" in (
            root / "report.md").read_text()

    def test_fig5_curves_average_only_successful_runs(self, tmp_path):
        root = tmp_path / "grid"
        _write_run(root, "push_door", "curiosity_cw100_seed1", [1.0, 1.0], intrinsic=[2.0, 4.0])
        _write_run(root, "push_door", "curiosity_cw100_seed2", [1.0, 1.0], intrinsic=[4.0, 8.0])
        _write_run(root, "push_door", "curiosity_cw100_seed3", [0.0, 0.0], intrinsic=[100.0, 100.0])
        runs = [r for r in R.find_runs(root) if r.final_success(2) > 0.25]
        _, mean, std = R._mean_std_curves(runs, "intrinsic", smooth=1)
        assert mean.tolist() == [3.0, 6.0] and std.tolist() == [1.0, 2.0]

    def test_final_policies_table_from_the_diagnoses(self, tmp_path):
        root = tmp_path / "grid"
        _write_run(root, "push_door", "sparse_seed1", [0.0, 0.0, 0.0])
        R.report(root, window=2)
        assert "## Final policies" not in (root / "report.md").read_text()  # no diagnose/ yet
        diag = root / "diagnose" / "push_door" / "sparse_seed1"
        diag.mkdir(parents=True)
        (diag / "summary.txt").write_text("# runs/fig4/push_door/sparse_seed1, model_2.pt; mean action; seed 7\n")
        with open(diag / "episodes.csv", "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["end", "success", "final_base_travel_m", "max_hinge_rad", "unlocked"])
            for end, success, travel, hinge, unlocked in [("time_out", True, 0.1, 1.6, True),
                                                          ("time_out", False, 0.2, 0.0, False),
                                                          ("collision", False, 0.3, 0.0, True),
                                                          ("base_low", False, 0.4, 0.0, False)]:
                writer.writerow([end, success, travel, hinge, unlocked])
        R.report(root, window=2)
        text = (root / "report.md").read_text()
        assert ("| push_door/sparse_seed1 | model_2.pt | 4 | 25.0% | 50.0% / 25.0% / 25.0% | 0.25 [0.13, 0.37] | "
                "door unlocked 50%, hinge >= 1.5 rad 25% |") in text

    def test_empty_directory_is_an_error(self, tmp_path, capsys):
        assert R.main([str(tmp_path)]) == 2
        assert "no runs" in capsys.readouterr().err


def test_milestones_use_the_trailing_mean_and_wall_clock(tmp_path):
    root = tmp_path / "grid"
    _write_run(root, "push_door", "curiosity_cw100_seed1", [0.0, 0.6, 1.0, 1.0])  # wall_s = iteration
    (run,) = R.find_runs(root)
    assert run.first_reached(0.5, smooth=1) == (1, pytest.approx(1 / 60))
    assert run.first_reached(0.5, smooth=2) == (2, pytest.approx(2 / 60))  # (0.6 + 1.0) / 2 at iteration 2
    assert run.first_reached(0.99, smooth=3) is None
    assert "| push_door/curiosity_cw100_seed1 | 4 |" in R.run_table([run], window=2)


def test_peak_success_tells_a_run_that_found_the_task_and_lost_it(tmp_path):
    root = tmp_path / "grid"
    _write_run(root, "package", "curiosity_cw50_seed3", [0.0, 0.2, 0.4, 0.3, 0.0, 0.0])
    (run,) = R.find_runs(root)
    assert run.peak(smooth=1) == (pytest.approx(0.4), 2)
    assert run.peak(smooth=2) == (pytest.approx(0.35), 3)  # (0.4 + 0.3) / 2 ends at iteration 3
    row = next(line for line in R.run_table([run], window=2).splitlines() if "cw50_seed3" in line)
    value, iteration = run.peak()
    assert row.split(" | ")[3:5] == ["0%", "22.5% at it 3"]
    assert (value, iteration) == (pytest.approx(0.225), 3)  # the first 4 iterations averaged: 0.9 / 4
    never = R.Run(task="package", formulation="sparse", seed=1, iteration=np.arange(3),
                success=np.full(3, np.nan), task_reward=np.zeros(3), intrinsic=None)
    assert never.peak() is None
    _write_run(root, "package", "sparse_seed1", [0.0, 0.0, 0.0])
    sparse = next(run for run in R.find_runs(root) if run.formulation == "sparse")
    assert "| 0% | none |" in R.run_table([sparse], window=2)
