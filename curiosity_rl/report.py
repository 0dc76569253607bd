"""The paper's grid figures from a directory of runs: `python -m curiosity_rl.report runs/ablation`.

Writes, into the directory (or --out):
  fig4.png   successful runs out of N per reward formulation and weight (Fig. 4)
  fig5.png   task and intrinsic reward over training, mean and std over successful runs (Fig. 5; each run
             smoothed over 10 iterations first)
  fig8.png   success rate mean and std of the successful runs (Fig. 8)
  rnd_ablations.png  when <dir>/rnd_ablations/<name>/ holds runs (the section 4.1 RND ablations,
             experiments/ablations/rnd_*.yaml, critic_policy_obs.yaml): their intrinsic reward against the
             push door cw 100 runs', mean over seeds (thick) and each seed (thin)
  report.md  the table, beside the paper's reported numbers (each task's env class holds them: paper_results),
             the runs, a verdict per paper claim (curiosity_rl/paper_claims.py), and last the final
             policies' diagnoses where <dir>/diagnose/ holds them (tools/diagnose_grid.py)

A run's final success rate is the mean of `Metrics/success_rate` over its last --window iterations; it
counts as successful when that exceeds --threshold (25%, the paper's 4.1). Standard deviations are over
runs (population std, ddof 0). Point it at one grid's --out: runs are grouped by task and run name; runs
under <dir>/rnd_ablations/ are kept out of the grid's table and figures.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from curiosity_rl.csv_logging import find_metrics, metrics_file, read_metrics
from curiosity_rl.diagnose import diagnoses_table
from curiosity_rl.envs.registry import REGISTRY, paper_result, task_reward_columns
from curiosity_rl.figures import save_figure
from curiosity_rl.run_dir import CONFIG_FILE

SUCCESS = "Metrics/success_rate"
INTRINSIC = "Rnd/mean_intrinsic_reward"
SMOOTH = 10  # iterations of trailing mean in fig5's curves


@dataclass
class Run:
    task: str
    formulation: str  # the run name without its seed, e.g. curiosity_cw100
    seed: int
    iteration: np.ndarray
    success: np.ndarray
    task_reward: np.ndarray
    intrinsic: np.ndarray | None
    wall_s: np.ndarray | None = None
    path: Path | None = None
    max_iterations: int | None = None  # run.max_iterations of its config.yaml (None without one)

    def final_success(self, window: int) -> float:
        values = self.success[~np.isnan(self.success)]
        return float(np.mean(values[-window:])) if values.size else float("nan")

    @property
    def finished(self) -> bool:
        """Run to its config's budget (a run without a config.yaml counts as finished)."""
        return self.max_iterations is None or int(self.iteration.max()) + 1 >= self.max_iterations

    @property
    def family(self) -> str:
        return self.formulation.split("_")[0]

    def first_reached(self, level: float, smooth: int = SMOOTH) -> tuple[int, float] | None:
        """(iteration, wall minutes) at which the success rate, as a trailing mean over `smooth` iterations,
        first reached `level`; None if it never did."""
        hits = np.flatnonzero(_smooth(self.success, smooth) >= level)
        if hits.size == 0:
            return None
        i = int(hits[0])
        minutes = float(self.wall_s[i]) / 60 if self.wall_s is not None else float("nan")
        return int(self.iteration[i]), minutes

    def peak(self, smooth: int = SMOOTH) -> tuple[float, int] | None:
        """(value, iteration) of the highest trailing `smooth`-iteration mean of the success rate, the first
        iteration where it is tied; None when no iteration logged one. Tells a run that found the task and lost
        it from one that never found it."""
        curve = _smooth(self.success, smooth)
        if not np.isfinite(curve).any():
            return None
        i = int(np.nanargmax(curve))
        return float(curve[i]), int(self.iteration[i])


def _column(rows: list[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) if r.get(key) not in (None, "") else np.nan for r in rows])


def load_run(run_dir: Path) -> Run | None:
    """A run directory's curves, or None when it has no metrics yet."""
    metrics = metrics_file(run_dir)
    rows = read_metrics(metrics) if metrics is not None else []
    if not rows:
        return None
    match = re.fullmatch(r"(.+)_seed(-?\d+)", run_dir.name)
    if match is None:
        raise ValueError(f"{run_dir}: run directory names end in _seed<N> (made by curiosity_rl.train)")
    cfg_path = run_dir / CONFIG_FILE
    task = run_dir.parent.name
    max_iterations = None
    if cfg_path.exists():
        from curiosity_rl.rollout import task_of

        cfg = yaml.safe_load(cfg_path.read_text())
        task = task_of(cfg)
        budget = (cfg.get("run") or {}).get("max_iterations")
        max_iterations = int(budget) if budget is not None else None
    # every task's columns for a run whose task is not registered (a directory named after its task)
    task_cols = [c for c in task_reward_columns(task if task in REGISTRY else None) if c in rows[0]]
    task_reward = np.full(len(rows), np.nan)
    if task_cols:
        stack = np.array([_column(rows, c) for c in task_cols])
        task_reward = np.where(np.isnan(stack).all(axis=0), np.nan, np.nansum(stack, axis=0))
    return Run(task, match.group(1), int(match.group(2)), _column(rows, "iteration"), _column(rows, SUCCESS),
               task_reward, _column(rows, INTRINSIC) if INTRINSIC in rows[0] else None,
               _column(rows, "wall_s") if "wall_s" in rows[0] else None, run_dir, max_iterations)


def find_runs(root: Path) -> list[Run]:
    if not root.is_dir():
        raise FileNotFoundError(f"{root} is not a directory of runs")
    runs = [run for path in find_metrics(root) if (run := load_run(path)) is not None]
    if not runs:
        raise FileNotFoundError(f"no runs (metrics.csv) under {root}")
    return runs


def _sort_key(formulation: str) -> tuple:
    family = formulation.split("_")[0]
    order = {"curiosity": 0, "dense": 1, "sparse": 2}.get(family, 3)
    cw = re.search(r"_cw([\d.e+-]+)", formulation)
    return order, float(cw.group(1)) if cw else 0.0, formulation


def summarise(runs: list[Run], threshold: float, window: int) -> list[dict]:
    """One row per (task, formulation): counts, means and stds of the final success over the finished
    runs; the runs still short of their budget are counted apart (in_flight)."""
    groups: dict[tuple[str, str], list[Run]] = {}
    for run in runs:
        groups.setdefault((run.task, run.formulation), []).append(run)
    rows = []
    for (task, formulation) in sorted(groups, key=lambda k: (k[0], _sort_key(k[1]))):
        every = groups[(task, formulation)]
        members = [r for r in every if r.finished]
        finals = np.array([r.final_success(window) for r in members])
        good = finals[finals > threshold]
        rows.append({
            "task": task, "formulation": formulation, "runs": len(members), "successful": int(good.size),
            "in_flight": len(every) - len(members), "seeds": sorted(r.seed for r in members),
            "success_mean_successful": float(good.mean()) if good.size else float("nan"),
            "success_std_successful": float(good.std()) if good.size else float("nan"),
            "success_mean_all": float(np.nanmean(finals)) if np.isfinite(finals).any() else float("nan"),
            "best": float(np.nanmax(finals)) if np.isfinite(finals).any() else float("nan"),
            "iterations": int(max(r.max_iterations or int(r.iteration.max()) + 1 for r in every)),
            "paper": paper_result(task, formulation.split("_")[0]),
        })
    return rows


def _pct(x: float) -> str:
    return "-" if math.isnan(x) else f"{100 * x:.0f}%"


def markdown(rows: list[dict], threshold: float, window: int, root: Path) -> str:
    lines = [f"# Ablation report: {root}", "",
             f"Final success = mean `{SUCCESS}` over a run's last {window} iterations; a run is successful when it "
             f"exceeds {100 * threshold:.0f}% (the paper's criterion, 4.1). Counts, means and figures are over the "
             "finished runs (run to their budget); a run still short of it is counted in flight.", "",
             "| task | formulation | iterations | successful runs | success of successful runs (mean ± std) | "
             "mean of all runs | best run | paper |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        spread = ("-" if r["successful"] == 0
                  else f"{_pct(r['success_mean_successful'])} ± {_pct(r['success_std_successful'])}")
        flight = f" (+{r['in_flight']} in flight)" if r["in_flight"] else ""
        lines.append(f"| {r['task']} | {r['formulation']} | {r['iterations']} | "
                     f"{r['successful']} / {r['runs']}{flight} | "
                     f"{spread} | {_pct(r['success_mean_all'])} | {_pct(r['best'])} | {r['paper']} |")
    if rows:
        lines += ["", "![fig4](fig4.png)", "", "![fig5](fig5.png)", "", "![fig8](fig8.png)", ""]
    else:
        lines += ["", "(no grid runs outside rnd_ablations/: fig4, fig5 and fig8 are not drawn)", ""]
    return "\n".join(lines)


def _milestone(run: Run, level: float) -> str:
    hit = run.first_reached(level)
    return "not reached" if hit is None else f"it {hit[0]} ({hit[1]:.1f} min)"


def _peak(run: Run) -> str:
    peak = run.peak()
    if peak is None:
        return "-"
    return "none" if peak[0] == 0 else f"{100 * peak[0]:.1f}% at it {peak[1]}"  # one decimal: small peaks matter


def run_table(runs: list[Run], window: int) -> str:
    """One line per run: budget, final success, its peak (the 10-iteration mean's highest, and where) and when
    that mean first reached 50 / 90%."""
    lines = ["| run | iterations | wall (min) | final success | peak success | success >= 0.5 first | >= 0.9 first |",
             "|---|---|---|---|---|---|---|"]
    for run in sorted(runs, key=lambda r: (r.task, _sort_key(r.formulation), r.seed)):
        wall = "-" if run.wall_s is None else f"{run.wall_s[-1] / 60:.1f}"
        lines.append(f"| {run.task}/{run.formulation}_seed{run.seed} | {int(run.iteration[-1]) + 1} | {wall} | "
                     f"{_pct(run.final_success(window))} | {_peak(run)} | {_milestone(run, 0.5)} | "
                     f"{_milestone(run, 0.9)} |")
    return "\n".join(lines)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _task_panels(rows: list[dict]):
    """A figure with one panel per task, and per panel (axis, task, the task's summary rows, bar positions)."""
    tasks = sorted({r["task"] for r in rows})
    fig, axes = _plt().subplots(1, len(tasks), figsize=(4.2 * len(tasks), 3.4), squeeze=False)
    panels = []
    for ax, task in zip(axes[0], tasks):
        mine = [r for r in rows if r["task"] == task]
        panels.append((ax, task, mine, np.arange(len(mine))))
    return fig, panels


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


def plot_fig4(rows: list[dict], path: Path) -> None:
    fig, panels = _task_panels(rows)
    for ax, task, mine, x in panels:
        ax.bar(x, [r["runs"] for r in mine], color="0.85", label="runs")
        ax.bar(x, [r["successful"] for r in mine], color="tab:blue", label="successful")
        for xi, r in zip(x, mine):
            flight = f"\n+{r['in_flight']} in flight" if r["in_flight"] else ""  # still training: not in the bars
            ax.text(xi, r["successful"] + 0.05, f"{r['successful']}/{r['runs']}{flight}", ha="center", va="bottom",
                    fontsize=8)
        ax.set_xticks(x, [r["formulation"] for r in mine], rotation=30, ha="right", fontsize=8)
        ax.set_ylabel("runs")
        ax.set_ylim(0, 1.25 * max(max(r["runs"] for r in mine), 1))  # room for the count labels and the legend
        ax.set_title(f"{task}: successful runs", fontsize=9)
        ax.legend(fontsize=7)
    _save(fig, path)


def _smooth(values: np.ndarray, k: int) -> np.ndarray:
    """Trailing mean over k iterations, ignoring NaN (iterations in which no episode ended)."""
    if k <= 1:
        return values
    finite = np.isfinite(values)
    sums = np.convolve(np.where(finite, values, 0.0), np.ones(k))[: values.size]
    counts = np.convolve(finite.astype(float), np.ones(k))[: values.size]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / counts, np.nan)


def _mean_std_curves(runs: list[Run], attr: str, smooth: int = SMOOTH) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and std over runs at each iteration any run reached (runs may differ in length), each run
    first smoothed over `smooth` iterations."""
    length = max(r.iteration.size for r in runs)
    stack = np.full((len(runs), length), np.nan)
    for i, r in enumerate(runs):
        values = _smooth(getattr(r, attr), smooth)
        stack[i, : values.size] = values
    with warnings.catch_warnings():  # iterations no run reached give all-NaN columns
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.arange(length), np.nanmean(stack, axis=0), np.nanstd(stack, axis=0)


def plot_fig5(runs: list[Run], rows: list[dict], threshold: float, window: int, path: Path) -> None:
    plt = _plt()
    tasks = sorted({r["task"] for r in rows})
    fig, axes = plt.subplots(2, len(tasks), figsize=(4.6 * len(tasks), 5.6), squeeze=False, sharex="col")
    for col, task in enumerate(tasks):
        for row in (r for r in rows if r["task"] == task):
            good = [r for r in runs if r.task == task and r.formulation == row["formulation"] and r.finished
                    and r.final_success(window) > threshold]
            if not good:
                continue
            label = f"{row['formulation']} ({len(good)})"
            for ax, attr in ((axes[0][col], "task_reward"), (axes[1][col], "intrinsic")):
                if attr == "intrinsic" and any(r.intrinsic is None for r in good):
                    continue
                x, mean, std = _mean_std_curves(good, attr)
                line, = ax.plot(x, mean, label=label, lw=1.2)
                ax.fill_between(x, mean - std, mean + std, color=line.get_color(), alpha=0.2)
        axes[0][col].set_title(f"{task}: successful runs", fontsize=9)
        axes[0][col].set_ylabel("task reward (per s of episode)")
        axes[1][col].set_ylabel("intrinsic reward (per step)")
        axes[1][col].set_xlabel("iteration")
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
    _save(fig, path)


def plot_fig8(runs: list[Run], rows: list[dict], threshold: float, window: int, path: Path) -> None:
    fig, panels = _task_panels(rows)
    for ax, task, mine, x in panels:
        means = [0.0 if r["successful"] == 0 else r["success_mean_successful"] for r in mine]
        stds = [0.0 if r["successful"] == 0 else r["success_std_successful"] for r in mine]
        ax.bar(x, means, yerr=stds, capsize=3, color="tab:blue", alpha=0.8)
        for xi, r in zip(x, mine):
            finals = [g.final_success(window) for g in runs
                      if g.task == task and g.formulation == r["formulation"] and g.finished]
            ax.scatter([xi] * len(finals), finals, s=10, color="k", zorder=3)
            if r["successful"] == 0:
                ax.text(xi, 0.02, "none", ha="center", fontsize=7)
        ax.axhline(threshold, color="0.5", lw=0.8, ls="--")
        ax.set_xticks(x, [r["formulation"] for r in mine], rotation=30, ha="right", fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("final success rate")
        ax.set_title(f"{task}: successful runs (bars), all runs (dots)", fontsize=9)
    _save(fig, path)


def _peak_scaled(values: np.ndarray) -> np.ndarray:
    peak = np.nanmax(values) if np.isfinite(values).any() else np.nan
    return values / peak if peak > 0 else np.full(values.shape, np.nan)


def plot_rnd_ablations(series: list[tuple[str, list[Run]]], path: Path) -> None:
    """Intrinsic reward over iterations per (label, runs): left as logged (log scale), right each seed's curve
    over its own peak (the decay the paper's 4.1 discusses); seeds thin, their mean thick."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0))
    for label, runs in series:
        curves = [_smooth(r.intrinsic, SMOOTH) for r in runs if r.intrinsic is not None]
        if not curves:
            continue
        color = None
        for ax, scale in ((axes[0], lambda c: c), (axes[1], _peak_scaled)):
            scaled = [scale(c) for c in curves]
            stack = np.full((len(scaled), max(c.size for c in scaled)), np.nan)
            for i, c in enumerate(scaled):
                stack[i, : c.size] = c
            with warnings.catch_warnings():  # iterations no run reached
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = np.nanmean(stack, axis=0)
            line, = ax.plot(np.arange(mean.size), mean, lw=1.6, color=color, label=f"{label} ({len(curves)})")
            color = line.get_color()
            for c in scaled:
                ax.plot(np.arange(c.size), c, lw=0.5, alpha=0.45, color=color)
    axes[0].set_yscale("log")
    axes[0].set_ylabel(f"intrinsic reward (per step, {SMOOTH}-it mean)")
    axes[1].set_ylabel("intrinsic reward / its peak")
    axes[0].set_title("RND ablations (4.1) vs push_door cw 100", fontsize=9)
    axes[1].set_title("each seed scaled by its peak: the decay", fontsize=9)
    for ax in axes:
        ax.set_xlabel("iteration")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    _save(fig, path)


def _claims_section(ev, out: Path) -> str:
    """The RND ablations' table and figure (when there are any) and, last, the paper claims' verdicts."""
    from curiosity_rl import paper_claims as PC

    text = ""
    if ev.ablations:
        series = [("default (push_door cw 100)", PC.default_runs(ev))]
        series += [(name, PC.ablation_runs(ev, name)) for name in sorted(ev.ablations)]
        plot_rnd_ablations(series, out / "rnd_ablations.png")
        text += ("\n## RND ablations (4.1)\n\nRuns under rnd_ablations/<name>/ (push_door cw 100 runs of an "
                 "experiments/ablations/ overlay) beside the grid's push_door cw 100 runs. Seed spread: the "
                 "across-seed std of the smoothed intrinsic reward, averaged over iterations, over its mean; "
                 f"final/peak: the mean intrinsic reward of the last {ev.plan.window} iterations over the peak "
                 f"of its {SMOOTH}-iteration mean, averaged over runs.\n\n"
                 + PC.ablation_table(ev) + "\n\n![rnd_ablations](rnd_ablations.png)\n")
    plan = ev.plan
    budgets = ", ".join(f"{task} {its}" for task, its in plan.iterations.items())
    text += ("\n## Paper claims\n\nA run is successful when its final success exceeds "
             f"{100 * plan.threshold:.0f}%, and complete when its last iteration is its config's "
             f"max_iterations - 1 with a budget of at least the plan's ({budgets} iterations). A claim is pending "
             f"until {plan.seeds} complete runs per formulation ({plan.default_seeds} at a task's default weight) "
             "are in, or until the runs still to come cannot change a count's verdict (then the row says so); "
             "pending rows count the runs so far.\n\n" + PC.claims_table(PC.evaluate(ev)) + "\n")
    return text


def report(root: Path, out: Path | None = None, threshold: float = 0.25, window: int = 10) -> list[dict]:
    from curiosity_rl import paper_claims as PC

    if not 0.0 <= threshold < 1.0:
        raise ValueError(f"--threshold must lie in [0, 1), got {threshold}")
    if window < 1:
        raise ValueError(f"--window must be >= 1, got {window}")
    ev = PC.evidence(find_runs(root), root, PC.Plan(threshold=threshold, window=window))
    runs = [run for members in ev.grid.values() for run in members]
    rows = summarise(runs, threshold, window)
    out = out or root
    out.mkdir(parents=True, exist_ok=True)
    if rows:
        plot_fig4(rows, out / "fig4.png")
        plot_fig5(runs, rows, threshold, window, out / "fig5.png")
        plot_fig8(runs, rows, threshold, window, out / "fig8.png")
    text = markdown(rows, threshold, window, root)
    text += (f"\n## Runs\n\nPeak success: the highest trailing {SMOOTH}-iteration mean of the success rate and the "
             "iteration it ends at (a run that found the task and lost it shows a peak above its final success). "
             "Milestones: first iteration (and wall-clock minutes since the run started, resumes "
             f"included) at which that mean reached the level.\n\n"
             + run_table(runs, window) + "\n")
    text += _claims_section(ev, out)
    final_policies = diagnoses_table(root)
    if final_policies:
        text += ("\n## Final policies\n\nEach finished run's final checkpoint, diagnosed with the mean action "
                 "(`tools/diagnose_grid.py`; its outputs under diagnose/<task>/<run>/): how episodes end, how far "
                 "the base is from where it stood after the first step, what happened to the door or package.\n\n"
                 + final_policies + "\n")
    (out / "report.md").write_text(text)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root", help="directory holding run directories (e.g. an ablate.py --out)")
    parser.add_argument("--out", default=None, help="where to write the figures and report.md (default: root)")
    parser.add_argument("--threshold", type=float, default=0.25, help="final success above which a run counts")
    parser.add_argument("--window", type=int, default=10, help="iterations averaged into the final success")
    args = parser.parse_args(argv)
    try:
        rows = report(Path(args.root), Path(args.out) if args.out else None, args.threshold, args.window)
    except (ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    out = Path(args.out or args.root)
    print((out / "report.md").read_text())
    figures = ["fig4.png", "fig5.png", "fig8.png"] if rows else []
    figures += ["rnd_ablations.png"] if (Path(args.root) / "rnd_ablations").is_dir() and \
        (out / "rnd_ablations.png").exists() else []
    print(f"written: {', '.join(str(out / f) for f in figures + ['report.md'])} "
          f"({sum(r['runs'] for r in rows)} grid runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
