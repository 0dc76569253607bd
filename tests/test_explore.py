"""python -m curiosity_rl.explore: the map maths on hand-made samples, and the command on tiny real runs."""

import numpy as np
import pytest
import torch

from curiosity_rl import exploration_maps as maps
from curiosity_rl import explore as X
from curiosity_rl import train as T
from curiosity_rl.exploration import ExplorationError, rnd_error, unpack_rnd

TINY = ["--task", "push_door", "--num-envs", "4", "--max-iterations", "6", "--set", "train.num_steps_per_env=4",
        "--set", "train.actor.hidden_dims=[8]", "--set", "train.critic.hidden_dims=[8]",
        "--set", "run.exploration.every=1", "--set", "run.exploration.samples=8",
        "--set", "run.exploration.rnd_every=2", "--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]
PNG = b"\x89PNG"


@pytest.fixture(scope="session")
def runs(tmp_path_factory):
    """Two tiny push_door runs: curiosity (RND packed at 0, 2, 4; model_0.pt, model_5.pt) and sparse."""
    root = tmp_path_factory.mktemp("explore_runs")
    assert T.main(["--run-dir", str(root), *TINY]) == 0
    assert T.main(["--run-dir", str(root), *TINY, "--reward", "sparse"]) == 0
    return root / "push_door" / "curiosity_cw100_seed0", root / "push_door" / "sparse_seed0"


# ---------------------------------------------------------------------------------------------- maths
def test_histogram_counts_and_outside_share():
    x = np.array([0.1, 0.2, 0.6, 1.5, 0.3, np.nan, 1.0, 0.9])
    y = np.array([0.1, 0.3, 0.6, 0.5, -0.1, 0.2, 1.0, 0.9])
    counts, outside = maps.histogram(x, y, (0.0, 1.0), (0.0, 1.0), bins=2)
    # rows are y bins: the two low samples, then the three high ones (1.0 on the upper edge included)
    np.testing.assert_array_equal(counts, [[2, 0], [0, 3]])
    assert outside == pytest.approx(3 / 8)  # x = 1.5, y = -0.1 and the NaN
    assert counts.sum() / len(x) + outside == pytest.approx(1.0)
    assert maps.histogram(np.zeros(0), np.zeros(0), (0, 1), (0, 1), 2)[1] == 0.0


def test_edge_slop_counts_a_closed_door_in_the_edge_bin():
    # a closed door reads -4e-5 rad against a range from 0; 1% of the width beyond an end is the edge bin's
    x, y = np.array([-4e-5, -0.05, 2.4 + 0.02]), np.array([0.4, 0.4, 0.4])
    counts, outside = maps.histogram(x, y, (0.0, 2.4), (0.0, 0.8), bins=4)
    assert counts[:, 0].sum() == 1 and counts[:, -1].sum() == 1
    assert outside == pytest.approx(1 / 3)
    cover = maps.coverage_curve(x[None, :1], y[None, :1], (0.0, 2.4), (0.0, 0.8), grid=2)
    assert cover[-1] == pytest.approx(0.25)


def test_outside_text():
    assert maps.outside_text(0.03) == "3% outside"
    assert maps.outside_text(0.004) == "0.4% outside"
    assert maps.outside_text(0.0) == "0% outside"


def _quadrant(qx: int, qy: int) -> tuple[np.ndarray, np.ndarray]:
    """(100,) x and y at the centres of the 10 x 10 cells of one quadrant of the 20 x 20 grid over [0, 1]^2."""
    centres = (np.arange(10) + 0.5) / 20
    gx, gy = np.meshgrid(centres + 0.5 * qx, centres + 0.5 * qy)
    return gx.ravel(), gy.ravel()


def test_coverage_quarter_half_three_quarters():
    quads = [_quadrant(0, 0), _quadrant(1, 0), _quadrant(0, 0), _quadrant(1, 1)]  # the third revisits
    x = np.stack([q[0] for q in quads])
    y = np.stack([q[1] for q in quads])
    x[2, :5] = 3.0  # outside: never a cell
    np.testing.assert_allclose(maps.coverage_curve(x, y, (0.0, 1.0), (0.0, 1.0)), [0.25, 0.5, 0.5, 0.75])
    # the upper end of the range is in the last cell, not outside
    assert maps.coverage_curve(np.ones((1, 1)), np.ones((1, 1)), (0, 1), (0, 1))[0] == pytest.approx(1 / 400)


def test_stages_by_count_share_the_snapshots():
    iterations = np.arange(10) * 20
    stages = maps.stages_by_count(iterations, 4)
    assert [len(s.snapshots) for s in stages] == [3, 3, 2, 2]
    assert [s.label() for s in stages] == ["it 0-40", "it 60-100", "it 120-140", "it 160-180"]
    assert len(maps.stages_by_count(iterations[:3], 4)) == 3  # never an empty stage
    with pytest.raises(ExplorationError, match=">= 1"):
        maps.stages_by_count(iterations, 0)


def test_stages_by_edges_are_half_open_but_the_last():
    iterations = np.arange(10) * 20  # 0 .. 180
    stages = maps.stages_by_edges(iterations, [0, 100, 180])
    assert [(s.lo, s.hi) for s in stages] == [(0, 99), (100, 180)]
    assert [list(iterations[s.snapshots]) for s in stages] == [[0, 20, 40, 60, 80], [100, 120, 140, 160, 180]]
    assert len(maps.stages_by_edges(iterations, [500, 600])[0].snapshots) == 0


def test_mean_success_over_a_window():
    rows = [{"iteration": str(i), "Metrics/success_rate": v} for i, v in enumerate(["", "0.5", "1.0", "0.0"])]
    assert maps.mean_success(rows, 0, 2) == pytest.approx(0.75)
    assert maps.mean_success(rows, 0, 0) is None
    assert maps.mean_success([{"iteration": "0"}], 0, 5) is None  # no success column yet


@pytest.mark.parametrize("text", ["0,a", "5,2", "3,3", "-1,4", "", "0,,4"])
def test_malformed_int_lists(text):
    with pytest.raises(ExplorationError, match="--checkpoints"):
        maps.parse_int_list(text, "--checkpoints")


def test_parse_pairs():
    names = ["hinge angle", "handle angle", "camera-handle distance"]
    assert maps.parse_pairs("hinge angle:handle angle, camera-handle distance : hinge angle", names) == (
        ("hinge angle", "handle angle"), ("camera-handle distance", "hinge angle"))
    with pytest.raises(ExplorationError, match=r"unknown dimension 'door'; known: \['hinge angle'"):
        maps.parse_pairs("hinge angle:door", names)
    for bad in ("hinge angle", "a:b:c", ":hinge angle"):
        with pytest.raises(ExplorationError):
            maps.parse_pairs(bad, names)


def test_parse_conditions():
    names = ["hinge angle", "camera-package distance"]
    assert maps.parse_conditions("camera-package distance<0.75, hinge angle > 1.5", names) == (
        maps.Condition("camera-package distance", "<", 0.75), maps.Condition("hinge angle", ">", 1.5))
    assert maps.Condition("hinge angle", ">", 1.5).label() == "hinge angle > 1.5"
    with pytest.raises(ExplorationError, match=r"unknown dimension 'door'; known: \['hinge angle'"):
        maps.parse_conditions("door<1", names)
    with pytest.raises(ExplorationError, match="'x' in 'hinge angle<x' is not a number"):
        maps.parse_conditions("hinge angle<x", names)
    for bad in ("hinge angle", "hinge angle=1", "hinge angle<1>2", "<1", "hinge angle<nan"):
        with pytest.raises(ExplorationError, match="--share"):
            maps.parse_conditions(bad, names)


def test_stage_statistics_and_shares_of_hand_made_samples():
    values = np.arange(12, dtype=float).reshape(4, 3)  # 4 snapshots of 3 samples: 0..11
    first, second = maps.stages_by_edges(np.array([0, 10, 20, 30]), [0, 20, 30])
    assert maps.stage_statistics(values, first) == {"min": 0.0, "p10": pytest.approx(0.5), "p50": 2.5,
                                                    "p90": pytest.approx(4.5), "max": 5.0}
    assert maps.stage_statistics(values, second)["p50"] == 8.5
    below = maps.Condition("x", "<", 2.0)
    assert maps.stage_share(values, first, below) == pytest.approx(2 / 6)  # 0 and 1 of 0..5
    assert maps.stage_share(values, second, maps.Condition("x", ">", 10.0)) == pytest.approx(1 / 6)  # 11
    empty = maps.stages_by_edges(np.array([0, 10]), [50, 60])[0]
    assert np.isnan(maps.stage_share(values, empty, below))
    assert all(np.isnan(v) for v in maps.stage_statistics(values, empty).values())


def test_pick_iterations_spread_with_the_last():
    assert maps.pick_iterations(np.array([0, 2, 4])) == [0, 2, 4]
    picked = maps.pick_iterations(np.arange(20) * 100)
    assert len(picked) == 4 and picked[0] == 0 and picked[-1] == 1900
    assert maps.pick_iterations(np.zeros(0, np.int64)) == []


def test_median_state_of_the_samples_so_far():
    samples = np.zeros((3, 2, 3))
    samples[1] += 2.0
    samples[2] += 10.0
    samples[..., 2] = 99.0  # a context dim: not in the curiosity state
    np.testing.assert_allclose(maps.median_state(samples, np.array([0, 5, 10]), 5, n_state=2), [1.0, 1.0])
    np.testing.assert_allclose(maps.median_state(samples, np.array([3, 5, 10]), 0, n_state=2), [0.0, 0.0])


def test_novelty_cell_is_the_rnd_error_of_the_median_filled_state(runs):
    run = X.load_run(runs[0])
    snap = run.snapshots
    rnd = unpack_rnd(snap.rnd, snap.rnd_params[-1])
    fill = maps.median_state(snap.samples, snap.iterations, int(snap.rnd_iterations[-1]), snap.n_state)
    xlim, ylim = run.limits("hinge angle"), run.limits("camera-handle distance")
    grid = maps.novelty_grid(rnd, fill, 0, 4, xlim, ylim, bins=5)
    state = fill.copy()
    state[0], state[4] = maps.grid_centres(xlim, 5)[3], maps.grid_centres(ylim, 5)[1]
    expected = rnd_error(rnd, torch.as_tensor(state[None], dtype=torch.float32))[0]
    assert grid.shape == (5, 5)
    assert grid[1, 3] == pytest.approx(float(expected), rel=1e-5)


# ---------------------------------------------------------------------------------------------- command
def _pngs(folder):
    return sorted(p.name for p in folder.glob("*.png"))


def test_one_run_draws_three_pictures_into_its_explore_folder(runs, capsys):
    assert X.main([str(runs[0])]) == 0
    out = runs[0] / "explore"
    names = ["coverage_push_door.png", "push_door_curiosity_cw100_seed0_novelty.png",
             "push_door_curiosity_cw100_seed0_visitation.png"]
    assert _pngs(out) == names
    assert all((out / n).read_bytes()[:4] == PNG for n in names)
    printed = capsys.readouterr().out.split()
    assert sorted(printed) == sorted(str(out / n) for n in names + ["coverage_push_door.csv", "stages_push_door.csv"])


def test_several_runs_share_a_coverage_figure_and_sparse_has_no_novelty(runs, tmp_path, capsys):
    out = tmp_path / "figs"
    assert X.main([*map(str, runs), "--out", str(out), "--stage-edges", "0,3,6", "--bins", "10",
                   "--pairs", "hinge angle:handle velocity"]) == 0
    assert _pngs(out) == ["coverage_push_door.png", "push_door_curiosity_cw100_seed0_novelty.png",
                          "push_door_curiosity_cw100_seed0_visitation.png", "push_door_sparse_seed0_visitation.png"]
    assert f"{runs[1]}: no RND in this run" in capsys.readouterr().out
    import csv
    rows = list(csv.DictReader((out / "coverage_push_door.csv").open()))
    for path in runs:
        run = X.load_run(path)
        mine = [r for r in rows if r["run"] == run.name]
        assert [int(r["iteration"]) for r in mine] == list(run.snapshots.iterations)
        curve = maps.coverage_curve(run.values("hinge angle"), run.values("handle velocity"),
                                    run.limits("hinge angle"), run.limits("handle velocity"))
        np.testing.assert_allclose([float(r["hinge angle : handle velocity"]) for r in mine], curve, atol=1e-4)
    assert not (out / "shares_push_door.csv").exists()  # only with --share


def test_stages_and_shares_tables_follow_the_samples(runs, tmp_path):
    import csv
    out = tmp_path / "tables"
    assert X.main([*map(str, runs), "--out", str(out), "--stage-edges", "0,3,6",
                   "--share", "hinge angle>0.001,handle angle<0.1"]) == 0
    stages = list(csv.DictReader((out / "stages_push_door.csv").open()))
    shares = list(csv.DictReader((out / "shares_push_door.csv").open()))
    for path in runs:
        run = X.load_run(path)
        dims = [d.name for d in run.snapshots.dims]
        mine = [r for r in stages if r["run"] == run.name]
        assert len(mine) == 2 * len(dims) and [r["dim"] for r in mine[:len(dims)]] == dims
        row = next(r for r in mine if r["first iteration"] == "3" and r["dim"] == "hinge angle")
        late = run.values("hinge angle")[run.snapshots.iterations >= 3].ravel()
        assert (row["last iteration"], int(row["samples"])) == ("6", late.size)
        assert float(row["max"]) == pytest.approx(late.max(), rel=1e-3, abs=1e-6)
        assert float(row["p50"]) == pytest.approx(np.median(late), rel=1e-3, abs=1e-6)
        row = next(r for r in shares if r["run"] == run.name and r["first iteration"] == "0"
                   and r["condition"] == "handle angle < 0.1")
        early = run.values("handle angle")[run.snapshots.iterations < 3].ravel()
        assert float(row["share"]) == pytest.approx(np.mean(early < 0.1), abs=1e-4)


def test_checkpoints_take_packed_modules_else_model_files(runs):
    args = X.build_parser().parse_args([str(runs[0]), "--checkpoints", "0,4,5"])
    run = X.plan(args)[0][0]
    assert [(it, source) for it, source, _ in run.rnd_modules] == [(0, "packed"), (4, "packed"),
                                                                   (5, "model_5.pt")]
    # model_0.pt holds the same module as the packed one of iteration 0 (both after iteration 0's update)
    from_file, packed = X.checkpoint_rnd(run, 0).state_dict(), run.rnd_modules[0][2].state_dict()
    assert all(torch.allclose(from_file[k], packed[k]) for k in packed)


def test_a_directory_without_snapshots_is_refused(tmp_path, capsys):
    (tmp_path / "old_run").mkdir()
    (tmp_path / "old_run" / "metrics.csv").write_text("iteration\n0\n")
    assert X.main([str(tmp_path / "old_run"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "no exploration snapshots" in err and "runs made before that have none" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("options, message", [
    (["--pairs", "hinge angle:door"], "unknown dimension 'door'; known: ['hinge angle', 'handle angle'"),
    (["--stage-edges", "0,x"], "--stage-edges takes whole numbers"),
    (["--stage-edges", "6,2"], "--stage-edges takes at least 2 increasing"),
    (["--stage-edges", "10"], "--stage-edges takes at least 2 increasing"),
    (["--stages", "0"], "--stages must be >= 1"),
    (["--stages", "2", "--stage-edges", "0,3"], "not both"),
    (["--checkpoints", "2,a"], "--checkpoints takes whole numbers"),
    (["--checkpoints", "3"], "no RND module of iteration 3; packed RND modules at iterations [0, 2, 4], "
                             "checkpoints model_<it>.pt at [0, 5]"),
    (["--bins", "1"], "--bins must be >= 2"),
    (["--share", "door<1"], "--share: unknown dimension 'door'"),
    (["--share", "hinge angle=1"], "--share takes 'dim<value' or 'dim>value' items"),
])
def test_bad_options_are_refused_and_nothing_is_written(runs, tmp_path, capsys, options, message):
    assert X.main([str(runs[0]), "--out", str(tmp_path / "out"), *options]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_several_runs_need_out(runs, capsys):
    assert X.main([str(r) for r in runs]) == 2
    assert "--out is required with several runs" in capsys.readouterr().err
    assert not (runs[1] / "explore").exists()
