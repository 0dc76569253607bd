"""Fig. 5-style learning curves from metrics.csv files."""

import numpy as np
import pytest

from curiosity_rl.csv_logging import CsvLogWriter
from curiosity_rl.plots import label_of, load_curve, plot_runs


def _fake_run(path, values):
    writer = CsvLogWriter(str(path))
    for it, v in enumerate(values):
        writer.add_scalar("Episode_Reward/door_opened", v, it)
        writer.add_scalar("Metrics/standing_fraction", v / 2, it)
        writer.end_iteration(it, (it + 1) * 10, float(it))


def test_load_curve_and_missing_column(tmp_path):
    _fake_run(tmp_path, [0.0, 0.5, 1.0])
    iterations, values = load_curve(tmp_path, ("Episode_Reward/package_delivered", "Episode_Reward/door_opened"))
    assert iterations.tolist() == [0, 1, 2] and values.tolist() == [0.0, 0.5, 1.0]
    _, missing = load_curve(tmp_path, ("Rnd/mean_intrinsic_reward",))
    assert np.isnan(missing).all()


def test_plot_writes_png(tmp_path):
    for seed, scale in ((1, 1.0), (2, 0.5)):
        _fake_run(tmp_path / f"curiosity_cw100_seed{seed}", [0.0, 0.5 * scale, scale])
    out = plot_runs([tmp_path / "curiosity_cw100_seed1", tmp_path / "curiosity_cw100_seed2"], tmp_path / "fig.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_labels_group_seeds():
    assert label_of("runs/push_door/curiosity_cw100_seed3") == "curiosity_cw100"
    assert label_of("runs/push_door/sparse_seed10") == "sparse"


def test_missing_run(tmp_path):
    with pytest.raises(FileNotFoundError, match="no metrics.csv"):
        load_curve(tmp_path / "nope", ("a",))
