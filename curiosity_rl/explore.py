"""Pictures of where curiosity went, from runs' exploration snapshots (exploration.npz, exploration.py).

    python -m curiosity_rl.explore runs/push_door/curiosity_cw100_seed1
    python -m curiosity_rl.explore runs/push_door/* --out figs --pairs "hinge angle:handle angle"

Three pictures, one row per 2-D pair of dimensions (default: the task's `pairs`; --pairs "x:y,x2:y2"):

  <task>_<run>_visitation.png  Where the rollouts went: a 2-D histogram (log colour scale) of the snapshot
      samples over each pair's plotting ranges, one panel per training stage (default 4 equal shares of the
      snapshots; --stages N, or --stage-edges 0,250,500 for iteration edges). Each panel is titled with its
      iterations and the mean training success over them (metrics.csv) and says the share of its samples
      outside the ranges, which are not in the histogram.
  <task>_<run>_novelty.png  What RND found novel: its error ||target(s) - predictor(s)|| over a grid of
      each pair, the curiosity state's other dims held at the median of the samples visited up to that
      iteration, at a few iterations (default: up to 4 of the packed RND modules, evenly spread, the last
      always; --checkpoints 200,600 picks them, from the packed modules or else the run's model_<it>.pt),
      with those samples as dots. Only pairs of curiosity-state dims (context dims are no RND input); a run
      without RND (sparse, dense reward) has none.
  coverage_<task>.png  How much of each pair's ranges the run had reached: the share of a 20 x 20 grid
      over the ranges visited by the samples up to each snapshot, one line per run (all runs of a task in
      one figure); coverage_<task>.csv holds the same curves as numbers.

And numbers per training stage (the visitation panels' stages), one row per run, stage and dimension:
  stages_<task>.csv  iterations, mean training success, sample count, and each dimension's min, 10/50/90%
      quantiles and max over the stage's samples.
  shares_<task>.csv  with --share "dim<value,dim2>value": the share of each stage's samples meeting each
      condition (e.g. --share "camera-package distance<0.75": how much of a stage was spent at the package).

The PNGs go to --out (default <run>/explore/ for a single run; required for several); their paths are
printed. Bad input (a directory without snapshots, an unknown dim, a malformed option) writes nothing and
exits with status 2.
"""

from __future__ import annotations

import argparse
import csv
import pickle
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from curiosity_rl import exploration_maps as maps
from curiosity_rl.csv_logging import metrics_file, read_metrics
from curiosity_rl.exploration import ExplorationError, Snapshots, load, unpack_rnd
from curiosity_rl.figures import save_figure

DEFAULT_STAGES = 4
DEFAULT_NOVELTY_PANELS = 4


@dataclass
class Run:
    """A run directory, its snapshots and metrics, and what will be drawn of it."""

    path: Path
    snapshots: Snapshots
    rows: list[dict]
    stem: str = ""                                             # file name prefix, unique among the runs
    pairs: tuple[tuple[str, str], ...] = ()
    conditions: tuple[maps.Condition, ...] = ()               # --share's
    rnd_modules: list[tuple[int, str, object]] = field(default_factory=list)  # (iteration, source, module)
    notes: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.path.name

    def limits(self, name: str) -> tuple[float, float]:
        dim = self.snapshots.dims[self.snapshots.column(name)]
        return dim.lo, dim.hi

    def values(self, name: str) -> np.ndarray:
        """(S, M) samples of one dimension."""
        return self.snapshots.samples[:, :, self.snapshots.column(name)]


# ---------------------------------------------------------------------------------------------- planning
def load_run(path: str | Path) -> Run:
    """A run's snapshots and metrics rows (none where it has no metrics.csv)."""
    path = Path(path)
    if not path.is_dir():
        raise ExplorationError(f"{path}: not a run directory")
    snapshots = load(path)
    if len(snapshots.iterations) == 0:
        raise ExplorationError(f"{path}: its exploration file holds no snapshots yet")
    metrics = metrics_file(path)  # metrics.csv, or its archive (metrics.columns.xz)
    return Run(path, snapshots, read_metrics(metrics) if metrics is not None else [])


def checkpoint_rnd(run: Run, iteration: int):
    """The RND module of the run's model_<iteration>.pt."""
    path = run.path / f"model_{iteration}.pt"
    state = torch.load(path, map_location="cpu", weights_only=True).get("rnd_state_dict")
    if state is None:
        raise ExplorationError(f"{path} holds no RND module (rnd_state_dict)")
    flat = np.concatenate([v.detach().double().flatten().numpy() for v in state.values()])
    rnd = unpack_rnd(run.snapshots.rnd, flat)  # a module of the run's RND config ...
    rnd.load_state_dict(state)                 # ... holding the checkpoint's values by name
    rnd.eval()
    return rnd


def checkpoint_iterations(run_dir: Path) -> list[int]:
    found = [p.stem.split("_", 1)[1] for p in run_dir.glob("model_*.pt")]
    return sorted(int(v) for v in found if v.isdigit())


def plan_novelty(run: Run, requested: list[int] | None) -> None:
    """Fill run.rnd_modules with the RND modules of the novelty panels, or say in run.notes why none."""
    snap = run.snapshots
    if snap.rnd is None:
        run.notes.append(f"{run.path}: no RND in this run (sparse or dense reward): no novelty figure")
        return
    packed = [int(i) for i in snap.rnd_iterations]
    if requested is None:
        requested = maps.pick_iterations(snap.rnd_iterations, DEFAULT_NOVELTY_PANELS)
        if not requested:
            run.notes.append(f"{run.path}: no packed RND modules; pass --checkpoints for a novelty figure")
            return
    stored = checkpoint_iterations(run.path)
    for it in requested:
        if it in packed:
            run.rnd_modules.append((it, "packed", unpack_rnd(snap.rnd, snap.rnd_params[packed.index(it)])))
        elif it in stored:
            run.rnd_modules.append((it, f"model_{it}.pt", checkpoint_rnd(run, it)))
        else:
            raise ExplorationError(f"{run.path}: no RND module of iteration {it}; packed RND modules at "
                                   f"iterations {packed}, checkpoints model_<it>.pt at {stored}")


def plan(args: argparse.Namespace) -> tuple[list[Run], Path, list[int] | None]:
    """Every run loaded and every option checked, before anything is written."""
    if len(args.runs) > 1 and args.out is None:
        raise ExplorationError("--out is required with several runs")
    if args.stages is not None and args.stage_edges is not None:
        raise ExplorationError("give --stages or --stage-edges, not both")
    if args.stages is not None and args.stages < 1:
        raise ExplorationError(f"--stages must be >= 1, got {args.stages}")
    if args.bins < 2:
        raise ExplorationError(f"--bins must be >= 2, got {args.bins}")
    edges = None if args.stage_edges is None else maps.parse_int_list(args.stage_edges, "--stage-edges", 2)
    requested = None if args.checkpoints is None else maps.parse_int_list(args.checkpoints, "--checkpoints")
    runs = [load_run(p) for p in args.runs]
    for run in runs:
        names = [d.name for d in run.snapshots.dims]
        run.pairs = run.snapshots.pairs if args.pairs is None else maps.parse_pairs(args.pairs, names)
        if not run.pairs:
            raise ExplorationError(f"{run.path}: its task names no default pairs; pass --pairs (dims: {names})")
        if args.share is not None:
            run.conditions = maps.parse_conditions(args.share, names)
        plan_novelty(run, requested)
    for task_runs in by_task(runs).values():
        for run in task_runs[1:]:  # a coverage figure's panels: the first run's pairs, which all must have
            for a, b in task_runs[0].pairs:
                run.snapshots.column(a), run.snapshots.column(b)
    seen: dict[str, int] = defaultdict(int)
    for run in runs:
        stem = f"{run.snapshots.task}_{run.name}"
        seen[stem] += 1
        run.stem = stem if seen[stem] == 1 else f"{stem}_{seen[stem]}"  # same-named runs of other grids
    out = Path(args.out) if args.out is not None else runs[0].path / "explore"
    return runs, out, edges


def by_task(runs: list[Run]) -> dict[str, list[Run]]:
    groups: dict[str, list[Run]] = defaultdict(list)
    for run in runs:
        groups[run.snapshots.task].append(run)
    return groups


def stages_of(run: Run, count: int | None, edges: list[int] | None) -> list[maps.Stage]:
    if edges is not None:
        return maps.stages_by_edges(run.snapshots.iterations, edges)
    return maps.stages_by_count(run.snapshots.iterations, count or DEFAULT_STAGES)


# ---------------------------------------------------------------------------------------------- drawing
def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _grid(plt, rows: int, cols: int, title: str):
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols + 1.0, 3.0 * rows + 0.6), squeeze=False,
                             layout="constrained")
    fig.suptitle(title)
    return fig, axes


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, dpi=100)


def draw_visitation(run: Run, stages: list[maps.Stage], bins: int, path: Path) -> Path:
    """One row per pair, one panel per stage: visit counts on a log colour scale."""
    from matplotlib.colors import LogNorm

    plt = _pyplot()
    fig, axes = _grid(plt, len(run.pairs), len(stages),
                      f"{run.snapshots.task} {run.name}: visits per cell (log scale)")
    for row, (a, b) in enumerate(run.pairs):
        xlim, ylim = run.limits(a), run.limits(b)
        x, y = run.values(a), run.values(b)
        hists = [maps.histogram(x[s.snapshots].ravel(), y[s.snapshots].ravel(), xlim, ylim, bins) for s in stages]
        top = max([2.0] + [h.max() for h, _ in hists])  # LogNorm needs vmax > vmin even for an empty row
        norm = LogNorm(vmin=1.0, vmax=top)
        for ax, stage, (counts, outside) in zip(axes[row], stages, hists):
            mesh = ax.pcolormesh(np.linspace(*xlim, bins + 1), np.linspace(*ylim, bins + 1),
                                 np.ma.masked_equal(counts, 0), norm=norm, cmap="viridis")
            success = maps.mean_success(run.rows, stage.lo, stage.hi)
            ax.set_title(f"{stage.label()} | success {'n/a' if success is None else f'{success:.2f}'}",
                         fontsize=9)
            n = len(stage.snapshots) * x.shape[1]
            ax.text(0.02, 0.98, f"{maps.outside_text(outside)}\nn={n}", transform=ax.transAxes, va="top",
                    fontsize=8, bbox={"facecolor": "white", "alpha": 0.7, "lw": 0})
            ax.set_xlim(*xlim), ax.set_ylim(*ylim)
            ax.set_xlabel(run.snapshots.dims[run.snapshots.column(a)].label(), fontsize=8)
            ax.set_ylabel(run.snapshots.dims[run.snapshots.column(b)].label(), fontsize=8)
        fig.colorbar(mesh, ax=axes[row].tolist(), label="samples")
    return _save(fig, path)


def novelty_pairs(run: Run) -> list[tuple[str, str]]:
    """The pairs whose both dims are curiosity-state dims (RND sees no context)."""
    n = run.snapshots.n_state
    return [p for p in run.pairs if all(run.snapshots.column(d) < n for d in p)]


def draw_novelty(run: Run, pairs: list[tuple[str, str]], bins: int, path: Path) -> Path:
    """One row per pair, one panel per RND module: its error over the pair's grid, the samples so far as dots."""
    from matplotlib.colors import LogNorm

    plt = _pyplot()
    snap = run.snapshots
    fig, axes = _grid(plt, len(pairs), len(run.rnd_modules),
                      f"{snap.task} {run.name}: RND error (log scale)\nother dims at the median "
                      f"of the samples so far (dots)")
    fills = {it: maps.median_state(snap.samples, snap.iterations, it, snap.n_state) for it, _, _ in run.rnd_modules}
    for row, (a, b) in enumerate(pairs):
        ix, iy = snap.column(a), snap.column(b)
        xlim, ylim = run.limits(a), run.limits(b)
        grids = [maps.novelty_grid(rnd, fills[it], ix, iy, xlim, ylim, bins) for it, _, rnd in run.rnd_modules]
        # One log scale per row: errors fall by decades as RND learns, and a linear one would leave the
        # later panels black.
        positive = np.concatenate([g[g > 0] for g in grids])
        vmin = positive.min() if positive.size else 1e-6
        norm = LogNorm(vmin=vmin, vmax=max(positive.max() if positive.size else 0.0, 2.0 * vmin))
        for ax, (it, source, _), grid in zip(axes[row], run.rnd_modules, grids):
            mesh = ax.pcolormesh(np.linspace(*xlim, bins + 1), np.linspace(*ylim, bins + 1), grid,
                                 norm=norm, cmap="magma")
            upto = snap.iterations <= it
            ax.scatter(snap.samples[upto, :, ix].ravel(), snap.samples[upto, :, iy].ravel(), s=3,
                       c="cyan", alpha=0.4, lw=0)
            ax.set_title(f"it {it} ({source})", fontsize=9)
            ax.set_xlim(*xlim), ax.set_ylim(*ylim)
            ax.set_xlabel(snap.dims[ix].label(), fontsize=8)
            ax.set_ylabel(snap.dims[iy].label(), fontsize=8)
        fig.colorbar(mesh, ax=axes[row].tolist(), label="RND error")
    return _save(fig, path)


def draw_coverage(task: str, runs: list[Run], path: Path) -> Path:
    """One panel per pair, one line per run: share of the 20 x 20 grid visited so far, against iteration."""
    plt = _pyplot()
    pairs = runs[0].pairs
    fig, axes = _grid(plt, 1, len(pairs), f"{task}: share of a {maps.COVERAGE_GRID}x{maps.COVERAGE_GRID} "
                                          f"grid over the ranges visited so far")
    for ax, (a, b) in zip(axes[0], pairs):
        for run in runs:
            curve = maps.coverage_curve(run.values(a), run.values(b), run.limits(a), run.limits(b))
            ax.plot(run.snapshots.iterations, curve, label=run.name, marker="." if len(curve) < 30 else None)
        ax.set_title(f"{a} : {b}", fontsize=9)
        ax.set_xlabel("iteration")
        ax.set_ylabel("coverage")
        ax.set_ylim(0.0, None)
        ax.legend(fontsize=7)
    return _save(fig, path)


def draw(runs: list[Run], out: Path, stages: int | None, edges: list[int] | None, bins: int) -> list[Path]:
    """Every picture of the planned runs, each path printed once written (notes too); returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def emit(path: Path) -> None:
        print(path, flush=True)
        written.append(path)

    for run in runs:
        emit(draw_visitation(run, stages_of(run, stages, edges), bins, out / f"{run.stem}_visitation.png"))
        for note in run.notes:
            print(note)
        if run.rnd_modules:
            pairs = novelty_pairs(run)
            skipped = [p for p in run.pairs if p not in pairs]
            if skipped:
                print(f"{run.path}: no novelty map of {skipped}: context dims are not in the curiosity state")
            if pairs:
                emit(draw_novelty(run, pairs, bins, out / f"{run.stem}_novelty.png"))
    for task, task_runs in by_task(runs).items():
        emit(draw_coverage(task, task_runs, out / f"coverage_{task}.png"))
        emit(write_coverage(task_runs, out / f"coverage_{task}.csv"))
        staged = [(run, stages_of(run, stages, edges)) for run in task_runs]
        emit(write_stages(staged, out / f"stages_{task}.csv"))
        if task_runs[0].conditions:
            emit(write_shares(staged, out / f"shares_{task}.csv"))
    return written


def _stage_columns(run: Run, stage: maps.Stage) -> list:
    success = maps.mean_success(run.rows, stage.lo, stage.hi)
    return [run.name, stage.lo, stage.hi, "" if success is None else f"{success:.4f}",
            len(stage.snapshots) * run.snapshots.samples.shape[1]]


def write_stages(staged: list[tuple[Run, list[maps.Stage]]], path: Path) -> Path:
    """Per run, stage and dimension: the samples' min, 10/50/90% quantiles and max."""
    keys = maps.STAGE_KEYS
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "first iteration", "last iteration", "success", "samples", "dim", *keys])
        for run, stages in staged:
            for stage in stages:
                for column, dim in enumerate(run.snapshots.dims):
                    stats = maps.stage_statistics(run.snapshots.samples[:, :, column], stage)
                    # + 0.0 turns a -0.0 quantile into 0.0, which prints as "0", not "-0"
                    writer.writerow(_stage_columns(run, stage) + [dim.name] + [f"{stats[k] + 0.0:.4g}" for k in keys])
    return path


def write_shares(staged: list[tuple[Run, list[maps.Stage]]], path: Path) -> Path:
    """Per run, stage and --share condition: the share of the stage's samples meeting it."""
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "first iteration", "last iteration", "success", "samples", "condition", "share"])
        for run, stages in staged:
            for stage in stages:
                for condition in run.conditions:
                    share = maps.stage_share(run.values(condition.dim), stage, condition)
                    writer.writerow(_stage_columns(run, stage) + [condition.label(), f"{share:.4f}"])
    return path


def write_coverage(runs: list[Run], path: Path) -> Path:
    """The coverage curves as numbers: one row per run and snapshot, one column per pair."""
    pairs = runs[0].pairs
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "iteration"] + [f"{a} : {b}" for a, b in pairs])
        for run in runs:
            curves = [maps.coverage_curve(run.values(a), run.values(b), run.limits(a), run.limits(b))
                      for a, b in pairs]
            for row, iteration in enumerate(run.snapshots.iterations):
                writer.writerow([run.name, int(iteration)] + [f"{c[row]:.4f}" for c in curves])
    return path


# ---------------------------------------------------------------------------------------------- command
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.explore", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="run directories holding exploration.npz")
    parser.add_argument("--out", default=None, help="folder of the PNGs (default <run>/explore for one run)")
    parser.add_argument("--pairs", default=None, help='maps by dim name, "x:y,x2:y2" (default: the task\'s)')
    parser.add_argument("--stages", type=int, default=None,
                        help=f"equal shares of the snapshots (default {DEFAULT_STAGES})")
    parser.add_argument("--stage-edges", default=None, help="iteration edges of the stages instead, e.g. 0,250,500")
    parser.add_argument("--checkpoints", default=None, help="iterations of the novelty maps, e.g. 200,600,1000")
    parser.add_argument("--share", default=None,
                        help='conditions for shares_<task>.csv, e.g. "camera-package distance<0.75,package height<0.7"')
    parser.add_argument("--bins", type=int, default=40, help="cells per axis of the histograms and novelty grids")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        runs, out, edges = plan(args)
    except (ExplorationError, OSError, RuntimeError, pickle.UnpicklingError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    draw(runs, out, args.stages, edges, args.bins)
    return 0


if __name__ == "__main__":
    sys.exit(main())
