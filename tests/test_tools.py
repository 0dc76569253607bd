"""The repository's own checks: the tracked tree's budget (tools/tree_size.py), the paths docs name
(tools/doc_paths.py), and the archived metrics that share rows with another run's
(tools/share_metrics_rows.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))

import doc_paths  # noqa: E402
import share_metrics_rows  # noqa: E402
import tree_size  # noqa: E402


def _repo(tmp_path, files: dict[str, int]) -> Path:
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    for name, size in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"x" * size)
    subprocess.run(["git", "-C", str(tmp_path), "add", "."], check=True)
    (tmp_path / "untracked.bin").write_bytes(b"x" * 5_000_000)  # not tracked: not counted
    return tmp_path


class TestTreeSize:
    def test_sums_tracked_files_only(self, tmp_path):
        repo = _repo(tmp_path, {"a/b/c.bin": 300_000, "d.txt": 1000})
        assert sum(tree_size.tracked_sizes(repo).values()) == 301_000
        assert tree_size.largest_folders(tree_size.tracked_sizes(repo))[0] == ("a/b", 300_000)

    def test_fails_above_the_budget_and_says_by_how_much(self, tmp_path, capsys):
        repo = _repo(tmp_path, {"big.bin": 2 * 1024 * 1024})
        assert tree_size.main(["--repo", str(repo), "--budget-mib", "3"]) == 0
        assert tree_size.main(["--repo", str(repo), "--budget-mib", "1.5"]) == 1
        captured = capsys.readouterr()
        assert "tracked tree: 2.00 MiB" in captured.out and "0.50 MiB over its budget" in captured.err

    def test_this_repository_is_within_its_budget(self):
        assert tree_size.main(["--budget-mib", "60"]) == 0


class TestDocPaths:
    def test_missing_paths_and_links_are_found_and_outputs_are_not(self, tmp_path, monkeypatch):
        monkeypatch.setattr(doc_paths, "ROOT", tmp_path)
        (tmp_path / "docs").mkdir()
        (tmp_path / "docs" / "there.png").write_bytes(b"")
        (tmp_path / "tools").mkdir()
        (tmp_path / "tools" / "frame_strip.py").write_text("")
        doc = tmp_path / "docs" / "a.md"
        doc.write_text("see `docs/there.png` and docs/gone.csv, ![x](there.png), [y](nope.md);\n"
                       "`play --video docs/new.mp4` then `tools/frame_strip.py docs/new.mp4`;\n"
                       "`docs/{there,lost}.png`\n")
        assert doc_paths.missing_paths(doc) == [(1, "docs/gone.csv"), (3, "docs/lost.png"), (1, "nope.md")]

    def test_every_path_the_docs_name_exists(self, capsys):
        assert doc_paths.main() == 0, capsys.readouterr().out


class TestShareMetricsRows:
    """tools/share_metrics_rows.py on a parent, a fork of it, an extension of the fork and an unrelated run."""

    @staticmethod
    def _runs(root: Path) -> dict[str, str]:
        import numpy as np

        from curiosity_rl import csv_logging as L

        rng = np.random.default_rng(0)
        header = "iteration,env_steps,Metrics/success_rate\r\n"

        def rows(first: int, last: int) -> list[str]:  # float32 values written as Python floats, as logged
            return [f"{i},{100 * i},{float(np.float32(rng.random()))!r}\r\n" for i in range(first, last)]

        parent = rows(0, 300)
        fork = parent[:200] + rows(200, 350)
        texts = {"parent": parent, "fork": fork, "fork_to500": fork + rows(350, 500), "other": rows(0, 300)}
        texts = {name: header + "".join(rows) for name, rows in texts.items()}
        for name, text in texts.items():
            L.write_metrics_archive(text, (root / name).mkdir(parents=True) or root / name)
        return texts

    def test_forks_refer_to_their_parents_and_read_back_the_same(self, tmp_path, capsys):
        from curiosity_rl import csv_logging as L
        from curiosity_rl import metrics_columns as M

        texts = self._runs(tmp_path)
        sizes = {p: p.stat().st_size for p in tmp_path.rglob(L.METRICS_ARCHIVE)}
        assert share_metrics_rows.main([str(tmp_path), "--dry-run"]) == 0
        assert "2 would be rewritten" in capsys.readouterr().out
        assert {p: p.stat().st_size for p in tmp_path.rglob(L.METRICS_ARCHIVE)} == sizes  # dry run: nothing written
        assert share_metrics_rows.main([str(tmp_path)]) == 0
        out = capsys.readouterr().out
        assert "fork: first 200 rows from ../parent/metrics.csv" in out
        assert "fork_to500: first 350 rows from ../fork/metrics.csv" in out
        bases = {name: M.base_reference((tmp_path / name / L.METRICS_ARCHIVE).read_bytes()) for name in texts}
        assert bases == {"parent": None, "other": None,
                         "fork": "../parent/metrics.csv", "fork_to500": "../fork/metrics.csv"}
        assert {name: L.metrics_text(tmp_path / name / L.METRICS_FILE) for name in texts} == texts
        assert share_metrics_rows.main([str(tmp_path)]) == 0  # a second pass has nothing left to share
        assert "0 were rewritten" in capsys.readouterr().out

    def test_bad_input(self, tmp_path, capsys):
        with pytest.raises(SystemExit):
            share_metrics_rows.main([str(tmp_path / "none")])
        assert "not a folder" in capsys.readouterr().err
        with pytest.raises(SystemExit):
            share_metrics_rows.main([str(tmp_path), "--min-rows", "0"])
        assert "--min-rows must be >= 1" in capsys.readouterr().err

    def test_every_archive_in_this_repository_that_shares_rows_reads_back(self):
        from curiosity_rl import csv_logging as L
        from curiosity_rl import metrics_columns as M

        root = Path(__file__).resolve().parent.parent / "docs"
        shared = [p for p in root.rglob(L.METRICS_ARCHIVE) if M.base_reference(p.read_bytes()) is not None]
        for path in shared:
            assert len(L.read_metrics(path)) > 0, path


class TestDiagnoseGrid:
    """tools/diagnose_grid.py on a tiny real grid: one finished run, one whose final checkpoint is gone."""

    def test_diagnoses_finished_runs_once_and_names_what_it_left_out(self, tmp_path, capsys):
        import shutil

        import diagnose_grid
        from curiosity_rl import train as T

        runs, out = tmp_path / "runs", tmp_path / "diagnose"
        tiny = ["--task", "push_door", "--num-envs", "4", "--max-iterations", "3", "--set", "train.num_steps_per_env=4",
                "--set", "train.actor.hidden_dims=[8]", "--set", "train.critic.hidden_dims=[8]",
                "--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]
        assert T.main(["--run-dir", str(runs), *tiny, "--reward", "sparse"]) == 0
        finished = runs / "push_door" / "sparse_seed0"
        shutil.copytree(finished, runs / "push_door" / "sparse_seed1")
        (runs / "push_door" / "sparse_seed1" / "model_2.pt").unlink()  # finished, final checkpoint gone
        argv = ["--runs", str(runs), "--out", str(out), "--episodes", "4", "--seed", "5"]
        assert diagnose_grid.main(argv) == 0
        err = capsys.readouterr().err
        assert "diagnosed push_door/sparse_seed0 at model_2.pt" in err
        assert "skipped push_door/sparse_seed1: finished, but its final checkpoint is not here" in err
        summary = (out / "push_door" / "sparse_seed0" / "summary.txt").read_text()
        assert summary.startswith(f"# {finished}, model_2.pt; mean action; seed 5\n4 episodes:")
        assert not (out / "push_door" / "sparse_seed1").exists()
        assert diagnose_grid.main(argv) == 0
        assert "up to date push_door/sparse_seed0" in capsys.readouterr().err
        assert diagnose_grid.main([*argv[:-2], "--seed", "6"]) == 0  # another seed: diagnosed again
        assert "diagnosed push_door/sparse_seed0" in capsys.readouterr().err
        (out / "push_door" / "sparse_seed0" / "strip.png").write_bytes(b"png")
        assert diagnose_grid.main([*argv[:-2], "--seed", "6", "--force"]) == 0  # up to date, diagnosed again
        assert "diagnosed push_door/sparse_seed0" in capsys.readouterr().err
        assert (out / "push_door" / "sparse_seed0" / "strip.png").read_bytes() == b"png"

    def test_strip_drawn_once_and_a_short_video_named(self, tmp_path, capsys, monkeypatch):
        from PIL import Image

        import diagnose_grid
        from curiosity_rl import train as T

        runs, out = tmp_path / "runs", tmp_path / "diagnose"
        tiny = ["--task", "push_door", "--num-envs", "4", "--max-iterations", "2", "--set", "train.num_steps_per_env=4",
                "--set", "train.actor.hidden_dims=[8]", "--set", "train.critic.hidden_dims=[8]",
                "--set", "run.torch_threads=1", "--set", "env.sim.nthread=1", "--reward", "sparse"]
        assert T.main(["--run-dir", str(runs), *tiny]) == 0
        monkeypatch.setattr(diagnose_grid, "STRIP_MAX_STEPS", 25)  # 2 episodes of 0.5 s
        monkeypatch.setattr(diagnose_grid, "STRIP_TIMES_S", (0.1, 0.4, 0.7))
        argv = ["--runs", str(runs), "--out", str(out), "--episodes", "2", "--strip"]
        assert diagnose_grid.main(argv) == 0
        strip = out / "push_door" / "sparse_seed0" / "strip.png"
        assert f"drew {strip}" in capsys.readouterr().err
        assert Image.open(strip).size[0] == 3 * 320
        strip.write_bytes(b"png")  # a strip already there is kept, also with --force
        assert diagnose_grid.main([*argv, "--force"]) == 0
        assert strip.read_bytes() == b"png" and "drew" not in capsys.readouterr().err
        strip.unlink()
        monkeypatch.setattr(diagnose_grid, "STRIP_TIMES_S", (0.1, 5.0))  # past the 1 s video's end
        assert diagnose_grid.main(argv) == 1
        assert "FAILED strip of" in capsys.readouterr().err and not strip.exists()

    def test_bad_input(self, tmp_path, capsys):
        import diagnose_grid

        assert diagnose_grid.main(["--runs", str(tmp_path / "none"), "--out", str(tmp_path / "o")]) == 2
        assert "is not a directory of runs" in capsys.readouterr().err
        assert diagnose_grid.main(["--runs", str(tmp_path), "--out", str(tmp_path / "o"), "--episodes", "0"]) == 2
        assert not (tmp_path / "o").exists()


class TestPhaseMeans:
    """tools/phase_means.py: block means of logged columns per run."""

    @staticmethod
    def _run(root: Path, name: str, values: list[str]) -> Path:
        run = root / name
        run.mkdir(parents=True)
        lines = ["iteration,Metrics/success_rate,late"]
        lines += [f"{i},{v},{'' if i < 2 else 1.0}" for i, v in enumerate(values)]
        (run / "metrics.csv").write_text("\n".join(lines) + "\n")
        return run

    def test_means_per_block_skip_empty_cells(self, tmp_path, capsys):
        import phase_means

        a = self._run(tmp_path, "a_seed1", ["0.0", "1.0", "0.5", "", "1.0"])
        b = self._run(tmp_path, "b_seed1", ["0.2", "0.2"])
        assert phase_means.main([str(a), str(b), "--columns", "Metrics/success_rate,late", "--edges", "0,2,5"]) == 0
        out = capsys.readouterr().out
        assert "blocks of iterations: 0-1 | 2-4" in out
        assert f"| {a} | 0.50 0.75 | - 1.00 |" in out  # iteration 3's empty cell left out of 2-4
        assert f"| {b} | 0.20 - | - - |" in out  # no rows in 2-4; late never filled

    def test_bad_input_is_refused_before_anything_is_printed(self, tmp_path, capsys):
        import phase_means

        a = self._run(tmp_path, "a_seed1", ["0.0"])
        for argv, message in (([str(a), "--columns", "Metrics/sucess_rate"], "no run logs Metrics/sucess_rate"),
                              ([str(a), "--columns", "late", "--edges", "5,1"], "increasing iterations"),
                              ([str(a), "--columns", "late", "--edges", "0,x"], "separated by commas"),
                              ([str(tmp_path / "none"), "--columns", "late"], "no metrics")):
            with pytest.raises(SystemExit):
                phase_means.main(argv)
            captured = capsys.readouterr()
            assert message in captured.err and captured.out == ""


class TestEpisodeSplit:
    """tools/episode_split.py: an outcome's share among the episodes that meet a condition and the others."""

    @staticmethod
    def _episodes(path: Path, pairs: list[tuple[float, float]]) -> Path:
        path.parent.mkdir(parents=True)
        lines = ["final_base_dy_m,max_hinge_rad,end"] + [f"{dy},{h},time_out" for dy, h in pairs]
        path.write_text("\n".join(lines) + "\n")
        return path

    def test_shares_per_file_and_pooled(self, tmp_path, capsys):
        import episode_split

        a = self._episodes(tmp_path / "run_a" / "episodes.csv", [(-1.0, 1.7), (-0.9, 0.2), (0.1, 0.3), (0.2, 1.6)])
        b = self._episodes(tmp_path / "run_b" / "episodes.csv", [(0.0, 0.1), (0.3, 0.0)])
        argv = [str(a), str(b), "--split", "final_base_dy_m<-0.5", "--outcome", "max_hinge_rad>1.5"]
        assert episode_split.main(argv) == 0
        out = capsys.readouterr().out
        assert "| final_base_dy_m < -0.5 | max_hinge_rad > 1.5 among them | among the others |" in out
        assert "| run_a | 4 | 0.50 (2) | 0.50 | 0.50 |" in out
        assert "| run_b | 2 | 0.00 (0) | - | 0.00 |" in out
        assert "| all | 6 | 0.33 (2) | 0.50 | 0.25 |" in out
        argv = [str(a), "--split", "final_base_dy_m<-0.5,max_hinge_rad<1.0", "--outcome", "final_base_dy_m<-0.95"]
        assert episode_split.main(argv) == 0  # both split conditions must hold: only (-0.9, 0.2)
        assert "| run_a | 4 | 0.25 (1) | 0.00 | 0.33 |" in capsys.readouterr().out

    def test_bad_input(self, tmp_path, capsys):
        import episode_split

        a = self._episodes(tmp_path / "run_a" / "episodes.csv", [(-1.0, 1.7)])
        for argv, message in (([str(a), "--split", "dy<0", "--outcome", "max_hinge_rad>1"], "unknown dimension 'dy'"),
                              ([str(a), "--split", "end<0", "--outcome", "max_hinge_rad>1"], "'end' is not numeric"),
                              ([str(a), "--split", "max_hinge_rad<0", "--outcome", "max_hinge_rad>1,final_base_dy_m<0"],
                               "--outcome takes one condition"),
                              ([str(tmp_path / "none.csv"), "--split", "a<0", "--outcome", "b>0"], "not a file")):
            with pytest.raises(SystemExit):
                episode_split.main(argv)
            captured = capsys.readouterr()
            assert message in captured.err and captured.out == ""
