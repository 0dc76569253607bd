"""Bad input gets a clear error before anything is written: non-finite numbers, corrupt checkpoints, a
resume over a metrics.csv with a gap, and stop signals that must not split a checkpoint from its row."""

from __future__ import annotations

import csv
import signal

import pytest

from curiosity_rl import evaluate as EV
from curiosity_rl import run_dir as R
from curiosity_rl import train as T
from tests.test_train import TINY

ONE_THREAD = ["--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]
RUN = ("push_door", "curiosity_cw100_seed0")


def _train(root, *args):
    return T.main(["--run-dir", str(root), *TINY, *ONE_THREAD, "--task", "push_door", *args])


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    assert _train(root, "--max-iterations", "3") == 0
    return root / RUN[0] / RUN[1]


class TestNonFiniteNumbers:
    @pytest.mark.parametrize("override, key", [
        ("env.rewards.weights.door_opened=nan", "'env.rewards.weights.door_opened' expects a finite number"),
        ("rnd.weight=.inf", "'rnd.weight' expects a finite number"),
        ("env.randomization.friction=[.nan,1.0]", "'env.randomization.friction[0]' expects a finite number"),
    ])
    def test_refused_before_a_run_directory_exists(self, tmp_path, capsys, override, key):
        assert _train(tmp_path, "--max-iterations", "1", "--set", override) == 2
        err = capsys.readouterr().err
        assert key in err and "accepted: finite numbers (not NaN or infinity)" in err
        assert not (tmp_path / "push_door").exists()


class TestCorruptCheckpoint:
    def _truncated_copy(self, trained, tmp_path):
        run = tmp_path / RUN[0] / RUN[1]
        run.mkdir(parents=True)
        for name in ("config.yaml", "metrics.csv"):
            (run / name).write_bytes((trained / name).read_bytes())
        data = (trained / "model_2.pt").read_bytes()
        (run / "model_2.pt").write_bytes(data[: len(data) // 2])
        return run

    def test_resume_names_the_file_as_corrupt(self, trained, tmp_path, capsys):
        run = self._truncated_copy(trained, tmp_path)
        rows = (run / "metrics.csv").read_bytes()
        assert _train(tmp_path, "--max-iterations", "4", "--resume") == 2
        err = capsys.readouterr().err
        assert "model_2.pt is corrupt or unreadable" in err and "partly written" in err
        assert "does not fit" not in err
        assert (run / "metrics.csv").read_bytes() == rows

    def test_fork_from_a_corrupt_checkpoint(self, trained, tmp_path, capsys):
        run = self._truncated_copy(trained, tmp_path / "src")
        assert _train(tmp_path / "fork", "--max-iterations", "4", "--fork-from", str(run / "model_2.pt")) == 2
        assert "corrupt or unreadable" in capsys.readouterr().err
        assert not (tmp_path / "fork" / "push_door").exists()

    def test_evaluate_names_the_file_as_corrupt(self, trained, tmp_path, capsys):
        run = self._truncated_copy(trained, tmp_path)
        assert EV.main(["--run", str(run), "--checkpoint", "model_2.pt", "--episodes", "2", "--num-envs", "2"]) == 2
        assert "corrupt or unreadable" in capsys.readouterr().err


class TestResumeOverAGap:
    def test_missing_rows_before_the_checkpoint_are_named_and_nothing_changes(self, trained, tmp_path, capsys):
        run = tmp_path / RUN[0] / RUN[1]
        run.mkdir(parents=True)
        (run / "config.yaml").write_bytes((trained / "config.yaml").read_bytes())
        (run / "model_2.pt").write_bytes((trained / "model_2.pt").read_bytes())
        rows = _rows(trained / "metrics.csv")
        with open(run / "metrics.csv", "w", newline="") as f:  # row 1 lost
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows([rows[0], rows[2]])
        before = (run / "metrics.csv").read_bytes()
        assert _train(tmp_path, "--max-iterations", "4", "--resume") == 2
        err = capsys.readouterr().err
        assert "lacks the rows of iterations 1, before the checkpoint model_2.pt" in err
        assert (run / "metrics.csv").read_bytes() == before and not (run / "model_3.pt").exists()

    def test_ranges_are_compact(self):
        from curiosity_rl.csv_logging import _ranges
        assert _ranges([2, 3, 4, 9, 11, 12]) == "2-4, 9, 11-12"


class TestStopSignals:
    def test_a_signal_while_a_row_is_written_waits_for_the_row(self):
        stop = R.StopSignals()
        written = []
        with pytest.raises(KeyboardInterrupt):
            with stop.held():
                stop(signal.SIGTERM, None)  # arrives mid-row
                written.append("row")
        assert written == ["row"] and stop.pending is None

    def test_a_signal_outside_a_row_stops_at_once(self):
        with pytest.raises(KeyboardInterrupt):
            R.StopSignals()(signal.SIGTERM, None)

    def test_interrupt_in_the_first_iteration_saves_no_checkpoint_without_its_row(self, tmp_path, monkeypatch):
        from rsl_rl.runners import OnPolicyRunner

        def interrupted(self, *args, **kwargs):
            raise KeyboardInterrupt("signal 15")
        monkeypatch.setattr(OnPolicyRunner, "learn", interrupted)
        assert _train(tmp_path, "--max-iterations", "3") == 130
        run = tmp_path / RUN[0] / RUN[1]
        assert not list(run.glob("model_*.pt"))
        monkeypatch.undo()
        assert _train(tmp_path, "--max-iterations", "3", "--resume") == 0
        assert [int(r["iteration"]) for r in _rows(run / "metrics.csv")] == [0, 1, 2]

    def test_a_kill_mid_save_leaves_the_previous_checkpoint_as_the_latest(self, tmp_path, monkeypatch):
        """A periodic checkpoint is written aside and renamed: a write cut short leaves no model_<it>.pt."""
        assert _train(tmp_path, "--max-iterations", "2", "--set", "train.save_interval=1") == 0
        run = tmp_path / RUN[0] / RUN[1]
        assert [p.name for _, p in R.checkpoints(run)] == ["model_0.pt", "model_1.pt"]
        assert not list(run.glob("*.tmp"))
        import torch

        real_save = torch.save

        def cut_short(obj, path, *args, **kwargs):
            if str(path).endswith("model_2.pt.tmp"):
                with open(path, "wb") as f:
                    f.write(b"PK\x03\x04 half a checkpoint")
                raise KeyboardInterrupt("killed mid-write")
            return real_save(obj, path, *args, **kwargs)
        monkeypatch.setattr(torch, "save", cut_short)
        assert _train(tmp_path, "--max-iterations", "4", "--set", "train.save_interval=1", "--resume") == 130
        monkeypatch.undo()
        assert R.latest_checkpoint(run).name == "model_1.pt"  # the half-written file kept its .tmp name
        assert _train(tmp_path, "--max-iterations", "4", "--set", "train.save_interval=1", "--resume") == 0
        assert [int(r["iteration"]) for r in _rows(run / "metrics.csv")] == [0, 1, 2, 3]
