"""Learning curves in the shape of the paper's Fig. 5 from runs' metrics.csv.

    python -m curiosity_rl.plots runs/push_door/curiosity_cw100_seed1 runs/push_door/sparse_seed1 --out fig.png

Panels against iteration: task reward (per second of episode), intrinsic reward (episode sum), biped
standing fraction, success rate. With several runs of one label the mean and std are drawn.
"""

from __future__ import annotations

import argparse
import warnings
from collections import defaultdict
from pathlib import Path

import numpy as np

from curiosity_rl.csv_logging import METRICS_ARCHIVE, METRICS_FILE, metrics_file, read_metrics
from curiosity_rl.envs.registry import task_reward_columns
from curiosity_rl.figures import save_figure

# A run's task reward: the first of the registered tasks' task-group reward terms its metrics hold.
TASK_REWARD_COLUMNS = task_reward_columns()
PANELS = (
    ("task reward (1/s)", TASK_REWARD_COLUMNS),
    ("intrinsic reward (episode sum)", ("Rnd/mean_intrinsic_reward",)),
    ("standing fraction", ("Metrics/standing_fraction",)),
    ("success rate", ("Metrics/success_rate",)),
)


def load_curve(run_dir: Path, columns: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(iterations, values) of the first column present in a run's metrics; empty cells are NaN."""
    path = metrics_file(run_dir)
    if path is None:
        raise FileNotFoundError(f"no {METRICS_FILE} (or its archive {METRICS_ARCHIVE}) in {run_dir}")
    rows = read_metrics(path)
    column = next((c for c in columns if rows and c in rows[0]), None)
    iterations = np.array([int(float(r["iteration"])) for r in rows])
    if column is None:
        return iterations, np.full(len(rows), np.nan)
    return iterations, np.array([float(r[column]) if r[column] != "" else np.nan for r in rows])


def label_of(run_dir: Path) -> str:
    """Runs that differ only in their seed share a label: curiosity_cw100_seed3 -> curiosity_cw100."""
    name = Path(run_dir).name
    return name.rsplit("_seed", 1)[0] if "_seed" in name else name


def plot_runs(run_dirs: list[Path], out: Path, title: str = "") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups: dict[str, list[Path]] = defaultdict(list)
    for run_dir in run_dirs:
        groups[label_of(run_dir)].append(Path(run_dir))
    fig, axes = plt.subplots(1, len(PANELS), figsize=(4.2 * len(PANELS), 3.4))
    for ax, (ylabel, columns) in zip(axes, PANELS):
        for label, dirs in groups.items():
            curves = [load_curve(d, columns) for d in dirs]
            length = min(len(it) for it, _ in curves)
            if length == 0:
                continue
            iterations = curves[0][0][:length]
            values = np.stack([v[:length] for _, v in curves])
            with warnings.catch_warnings():  # an iteration where no run logged the column stays NaN (a gap)
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(values, axis=0)
                std = np.nanstd(values, axis=0)
            line, = ax.plot(iterations, mean, label=f"{label} (n={len(dirs)})")
            if len(dirs) > 1:
                ax.fill_between(iterations, mean - std, mean + std, color=line.get_color(), alpha=0.2)
        ax.set_xlabel("iteration")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, out, dpi=120)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.plots", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", type=Path, help="run directories holding metrics.csv")
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    parser.add_argument("--title", default="")
    args = parser.parse_args(argv)
    print(plot_runs(args.runs, args.out, args.title))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
