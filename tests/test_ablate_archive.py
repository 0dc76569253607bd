"""ablate's --archive (restore, save after each run) and --overlay, and its status table shared by
launchers side by side."""

from __future__ import annotations

import csv
import multiprocessing
from pathlib import Path

from curiosity_rl import ablate as A
from curiosity_rl.csv_logging import read_metrics
from tests.test_ablate_report import _grid


def _status_rows(out):
    with open(out / "ablation_status.csv", newline="") as f:
        return list(csv.DictReader(f))


class TestArchive:
    def test_runs_are_archived_and_a_fresh_clone_skips_them(self, tmp_path, capsys):
        out, archive = tmp_path / "runs", tmp_path / "archive"
        assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1-2", "--archive", str(archive))) == 0
        for seed in (1, 2):
            assert (archive / "push_door" / f"sparse_seed{seed}" / "metrics.columns.xz").is_file()
        fresh = tmp_path / "fresh"  # a fresh clone: only the archive is there
        capsys.readouterr()
        assert A.main(_grid(fresh, "--rewards", "sparse", "--seeds", "1-2", "--archive", str(archive))) == 0
        err = capsys.readouterr().err
        assert "archive: restored push_door/sparse_seed1" in err and "2 complete run(s) skipped" in err
        assert read_metrics(fresh / "push_door" / "sparse_seed1" / "metrics.csv") == \
            read_metrics(out / "push_door" / "sparse_seed1" / "metrics.csv")

    def test_an_archive_that_is_a_file_is_refused_before_anything_is_written(self, tmp_path, capsys):
        (tmp_path / "file").write_text("")
        assert A.main(_grid(tmp_path / "runs", "--rewards", "sparse", "--seeds", "1",
                            "--archive", str(tmp_path / "file"))) == 2
        assert "is a file" in capsys.readouterr().err and not (tmp_path / "runs").exists()


def test_overlay_reaches_every_run(tmp_path):
    overlay = tmp_path / "gamma.yaml"
    overlay.write_text("train:\n  algorithm:\n    gamma: 0.98\n")
    out = tmp_path / "runs"
    assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1", "--max-iterations", "1",
                        "--overlay", str(overlay))) == 0
    assert "gamma: 0.98" in (out / "push_door" / "sparse_seed1" / "config.yaml").read_text()


def _write_rows(args):
    out, task, n = args
    for i in range(n):
        run = A.GridRun(task, "sparse", None, i, [], Path(out) / task / f"sparse_seed{i}", 2)
        run.status = f"pass{i}"
        A.write_status([run], Path(out))


def test_launchers_side_by_side_keep_each_others_rows(tmp_path):
    tasks = ["push_door", "pull_door", "package", "t4", "t5", "t6"]
    with multiprocessing.get_context("fork").Pool(6) as pool:
        pool.map(_write_rows, [(str(tmp_path), task, 20) for task in tasks])
    rows = _status_rows(tmp_path)
    assert len(rows) == 6 * 20 and {r["task"] for r in rows} == set(tasks)
    assert not list(tmp_path.glob("*.tmp"))


def test_dry_run_lists_each_runs_state_and_writes_nothing(tmp_path, capsys):
    from curiosity_rl import train as T
    from tests.test_train import TINY

    out, archive = tmp_path / "runs", tmp_path / "archive"
    assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1", "--archive", str(archive))) == 0
    # seed 2 stopped after one of its two iterations (model_0.pt kept, no final export)
    assert T.main(["--run-dir", str(out), *TINY, "--task", "push_door", "--reward", "sparse", "--seed", "2",
                   "--max-iterations", "1", "--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]) == 0
    (out / "push_door" / "sparse_seed2" / "policy.onnx").unlink()
    before = sorted((p, p.stat().st_mtime_ns) for p in tmp_path.rglob("*"))
    capsys.readouterr()
    assert A.main(_grid(out, "--rewards", "sparse", "--seeds", "1-3", "--archive", str(archive), "--dry-run")) == 0
    text = capsys.readouterr().out
    assert "push_door/sparse_seed1" in text and "complete (2/2)" in text
    assert "1/2 logged, resumes from model_0.pt" in text and "new (0/2)" in text
    assert "1 complete, 1 to resume, 1 new; 3 iterations to go" in text
    assert "--seed 2" in text and "--resume" in text.split("--seed 2", 1)[1].split("\n", 1)[0]
    # a fresh clone: the archive's finished run counts as complete, nothing else is there yet
    assert A.main(_grid(tmp_path / "fresh", "--rewards", "sparse", "--seeds", "1-2", "--archive", str(archive),
                        "--dry-run")) == 0
    text = capsys.readouterr().out
    assert "complete (2/2)  [archive: 2, here: 0]" in text and "1 complete, 0 to resume, 1 new" in text
    assert sorted((p, p.stat().st_mtime_ns) for p in tmp_path.rglob("*")) == before  # nothing written
