"""The grid archive (curiosity_rl/grid_archive.py): a grid saved compactly, restored on a "fresh clone",
continued from there."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import pytest
import torch
import yaml

from curiosity_rl import grid_archive as G
from curiosity_rl import train as T
from curiosity_rl.csv_logging import CsvLogWriter, read_metrics
from curiosity_rl.slim_checkpoint import MOMENTS_DROPPED
from tests.test_train import TINY

ONE_THREAD = ["--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]


def _train(root, *args):
    return T.main(["--run-dir", str(root), *TINY, *ONE_THREAD, "--task", "push_door",
                   "--set", "run.exploration.every=1", "--set", "run.exploration.samples=4", *args])


def _iterations(run):
    return [int(r["iteration"]) for r in read_metrics(run / "metrics.csv")]


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    """Two finished sparse seeds and one curiosity run stopped after 2 of 4 iterations (its model_1 kept)."""
    root = tmp_path_factory.mktemp("grid") / "runs"
    for seed in ("1", "2"):
        assert _train(root, "--reward", "sparse", "--seed", seed, "--max-iterations", "2") == 0
    assert _train(root, "--seed", "1", "--max-iterations", "4") == 0
    stopped = root / "push_door" / "curiosity_cw100_seed1"
    for name in ("model_2.pt", "model_3.pt", "policy.onnx", "policy.onnx.data"):
        (stopped / name).unlink()
    CsvLogWriter(str(stopped)).truncate_after(1)
    return root


class TestSave:
    def test_compact_layout_and_which_checkpoints_stay(self, grid, tmp_path):
        archive = tmp_path / "archive"
        lines = G.save(grid, archive)
        assert len(lines) == 3
        sparse1, sparse2 = (archive / "push_door" / f"sparse_seed{s}" for s in (1, 2))
        stopped = archive / "push_door" / "curiosity_cw100_seed1"
        for run in (sparse1, sparse2, stopped):
            assert {p.name for p in run.iterdir()} >= {"config.yaml", "metrics.columns.xz", "exploration.npz",
                                                       "archive.yaml"}
            assert not (run / "metrics.csv").exists()
        # the unfinished run keeps its last checkpoint; of the finished sparse seeds only the best keeps one
        assert [p.name for p in stopped.glob("model_*.pt")] == ["model_1.pt"]
        assert len(list(sparse1.glob("model_*.pt"))) + len(list(sparse2.glob("model_*.pt"))) == 1
        # the finished run's checkpoint is slim: networks, RND and learning rate kept, Adam's moments dropped;
        # the unfinished run's is whole, for train --resume
        (kept,) = [*sparse1.glob("model_*.pt"), *sparse2.glob("model_*.pt")]
        source = grid / "push_door" / kept.parent.name / kept.name
        slim, whole = (torch.load(str(f), weights_only=False) for f in (kept, source))
        assert slim[MOMENTS_DROPPED] and MOMENTS_DROPPED not in whole
        assert slim["optimizer_state_dict"]["state"] == {} and whole["optimizer_state_dict"]["state"]
        assert slim["optimizer_state_dict"]["param_groups"] == whole["optimizer_state_dict"]["param_groups"]
        for key in ("actor_state_dict", "critic_state_dict", "rnd_state_dict")[:3 if "rnd_state_dict" in whole else 2]:
            assert all(torch.equal(slim[key][k], whole[key][k]) for k in whole[key]), key
        assert slim["iter"] == whole["iter"] and kept.stat().st_size < source.stat().st_size
        assert (stopped / "model_1.pt").read_bytes() == (grid / "push_door" / stopped.name / "model_1.pt").read_bytes()
        progress = (archive / "progress.md").read_text()
        assert "push_door/curiosity_cw100_seed1 | 2 / 4 (unfinished)" in progress and "| 1 / 1 |" in progress
        assert read_metrics(stopped / "metrics.columns.xz") == read_metrics(
            grid / "push_door" / "curiosity_cw100_seed1" / "metrics.csv")

    def test_a_run_that_loses_its_place_as_the_best_gives_up_its_checkpoint_in_its_record_too(self, grid, tmp_path):
        runs, archive = tmp_path / "runs", tmp_path / "archive"
        shutil.copytree(grid, runs)
        seed1, seed2 = (f"push_door/sparse_seed{s}" for s in (1, 2))
        G.save(runs, archive, only={Path(seed1)})
        assert len(list((archive / seed1).glob("model_*.pt"))) == 1  # alone, it is the best
        rows = read_metrics(runs / seed2 / "metrics.csv")  # seed 2 now ends successful
        for row in rows:
            row["Metrics/success_rate"] = "1.0"
        with (runs / seed2 / "metrics.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        G.save(runs, archive, only={Path(seed2)})
        assert not list((archive / seed1).glob("model_*.pt"))
        assert len(list((archive / seed2).glob("model_*.pt"))) == 1
        assert yaml.safe_load((archive / seed1 / "archive.yaml").read_text())["checkpoint"] is None
        progress = (archive / "progress.md").read_text()
        assert f"| {seed1} | 2 / 2 | 0.0% | 1 / 1 | - |" in progress
        assert f"| {seed2} | 2 / 2 | 100.0% | 1 / 1 | model_" in progress

    def test_refusals(self, grid, tmp_path):
        (tmp_path / "file").write_text("")
        with pytest.raises(G.ArchiveError, match="is a file"):
            G.save(grid, tmp_path / "file")
        with pytest.raises(G.ArchiveError, match="not a directory of runs"):
            G.save(tmp_path / "nothing", tmp_path / "archive")
        assert G.main(["restore", "--runs", str(tmp_path / "r"), "--archive", str(tmp_path / "none")]) == 2


class TestRestore:
    def test_a_fresh_clone_gets_every_run_back_and_continues_the_unfinished_one(self, grid, tmp_path, capsys):
        archive = tmp_path / "archive"
        G.save(grid, archive)
        fresh = tmp_path / "fresh"
        assert len(G.restore(archive, fresh)) == 3
        stopped = fresh / "push_door" / "curiosity_cw100_seed1"
        assert _iterations(stopped) == [0, 1]
        before = read_metrics(stopped / "metrics.csv")
        assert _train(fresh, "--seed", "1", "--max-iterations", "4", "--resume") == 0
        after = read_metrics(stopped / "metrics.csv")
        assert [int(r["iteration"]) for r in after] == [0, 1, 2, 3] and after[:2] == before
        # a finished run without its checkpoint is marked, and train will not start it again from scratch
        bare = [run for run in (fresh / "push_door").glob("sparse_seed*") if not list(run.glob("model_*.pt"))]
        assert len(bare) == 1 and all((run / G.FINISHED_MARKER).exists()
                                      for run in (fresh / "push_door").glob("sparse_*"))
        assert not (stopped / G.FINISHED_MARKER).exists()
        seed = bare[0].name.rsplit("seed", 1)[1]
        assert _train(fresh, "--reward", "sparse", "--seed", seed, "--max-iterations", "2", "--resume") == 2
        assert "kept no checkpoint" in capsys.readouterr().err
        # the finished run with a (slim) checkpoint trains on from it, saying its moments start from zero
        (kept,) = [run for run in (fresh / "push_door").glob("sparse_seed*") if list(run.glob("model_*.pt"))]
        seed = kept.name.rsplit("seed", 1)[1]
        assert _train(fresh, "--reward", "sparse", "--seed", seed, "--max-iterations", "3", "--resume") == 0
        assert "kept without Adam's moments" in capsys.readouterr().out
        assert _iterations(kept) == [0, 1, 2]

    def test_a_run_further_along_here_is_left_alone(self, grid, tmp_path):
        archive = tmp_path / "archive"
        G.save(grid, archive)
        here = tmp_path / "here"
        G.restore(archive, here)
        run = here / "push_door" / "curiosity_cw100_seed1"
        assert _train(here, "--seed", "1", "--max-iterations", "3", "--resume") == 0
        rows = (run / "metrics.csv").read_bytes()
        lines = G.restore(archive, here)
        assert not any("curiosity_cw100_seed1" in line for line in lines)
        assert (run / "metrics.csv").read_bytes() == rows
        # and saving it again moves the archive on, keeping only its newest checkpoint
        G.save(here, archive)
        archived = archive / "push_door" / "curiosity_cw100_seed1"
        assert len(read_metrics(archived / "metrics.columns.xz")) == 3
        assert [p.name for p in archived.glob("model_*.pt")] == ["model_2.pt"]


def test_archive_record_has_threads_and_progress(grid, tmp_path):
    import yaml

    G.save(grid, tmp_path / "a")
    record = yaml.safe_load((tmp_path / "a" / "push_door" / "curiosity_cw100_seed1" / "archive.yaml").read_text())
    assert record["torch_threads"] == 1 and record["mujoco_threads"] == 1 and record["finished"] is False
    with open(tmp_path / "a" / "progress.md") as f:
        assert sum(1 for line in f if line.startswith("| push_door/")) == 3



def test_a_slim_checkpoint_acts_and_rewards_curiosity_like_the_whole_one(grid, tmp_path):
    """The curiosity run's model_1.pt without its moments: the same actions and the same intrinsic reward."""
    from curiosity_rl.rollout import open_rollout
    from curiosity_rl.slim_checkpoint import moments_dropped, write_without_moments

    run = grid / "push_door" / "curiosity_cw100_seed1"
    slim = tmp_path / "model_1.pt"
    size = write_without_moments(run / "model_1.pt", slim)
    assert moments_dropped(slim) and not moments_dropped(run / "model_1.pt")
    assert size < 0.75 * (run / "model_1.pt").stat().st_size
    outputs = []
    for checkpoint in (run / "model_1.pt", slim):
        env, policy, _ = open_rollout(run, None, num_envs=2, seed=5, checkpoint=str(checkpoint))
        obs = env.get_observations()
        outputs.append((policy(obs), policy.intrinsic_reward(obs)))
    (whole_actions, whole_reward), (slim_actions, slim_reward) = outputs
    assert torch.equal(whole_actions, slim_actions) and torch.equal(whole_reward, slim_reward)


def test_slim_checkpoint_command_rewrites_in_place_once_and_refuses_non_checkpoints(grid, tmp_path, capsys):
    import shutil

    from curiosity_rl import slim_checkpoint as S

    ckpt = tmp_path / "model_1.pt"
    shutil.copy2(grid / "push_door" / "curiosity_cw100_seed1" / "model_1.pt", ckpt)
    (tmp_path / "notes.txt").write_text("")
    assert S.main([str(ckpt), str(tmp_path / "notes.txt")]) == 2
    assert "not checkpoint files" in capsys.readouterr().err and not S.moments_dropped(ckpt)  # nothing rewritten
    assert S.main([str(ckpt)]) == 0 and S.moments_dropped(ckpt)
    assert " -> " in capsys.readouterr().out
    assert S.main([str(ckpt)]) == 0 and "already without moments" in capsys.readouterr().out
