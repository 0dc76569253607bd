"""Success rate of a trained policy over many randomised episodes, and the out-of-distribution sweeps of
the paper's Fig. 9: `python -m curiosity_rl.evaluate --run <run dir> [--episodes 1000] [--ood pose]`.

Every env runs exactly one episode (A.3.3: "1000 differently randomized environments for one episode").
An episode succeeds when the task's success condition holds at its end (time-out or termination), the
same rule as the training log's `Metrics/success_rate`; its time to success is the first moment the
condition held. Rates come with a 95% Wilson score interval. Each episode also records its time to stand (the
first step in the biped stance of Metrics/standing_fraction; NaN if never): `stood_rate` and the median time to
stand say how often and how fast a four-wheel spawn gets up.

Sweeps (`--ood`), each a list of levels (`--levels` overrides the defaults); each task's env class names
the sweeps it accepts (`ood_sweeps`, envs/ood.py):
  pose           the initial position and yaw ranges of Table 3 multiplied by 1, 2, 3, 4 (every task)
  handle_height  the handle height drawn uniformly over a range of width 0 ... 0.4 m around 1.0 m (doors)
  package_bin    package and bin positions drawn uniformly over ranges of 0 ... 0.4 m in x and y (package)
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from curiosity_rl.envs.ood import Sweep
from curiosity_rl.envs.registry import REGISTRY, ood_sweeps, tasks_accepting
from curiosity_rl.figures import save_figure

Z_95 = 1.959964


# The names of the sweeps some registered task accepts (each task's env class defines its own: envs/ood.py).
SWEEP_NAMES = sorted({name for task in REGISTRY for name in ood_sweeps(task)})

RESULT_COLUMNS = ("condition", "level", "episodes", "successes", "success_rate", "ci95_low", "ci95_high",
                  "mean_time_to_success_s", "stood_rate", "median_time_to_stand_s")


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion."""
    if n <= 0:
        raise ValueError(f"need at least one episode, got n={n}")
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def run_episodes(env, policy, episodes: int) -> dict[str, np.ndarray]:
    """Run `episodes` episodes, one per env and batch after batch; per-episode results and parameters."""
    n = env.num_envs
    records: dict[str, list[np.ndarray]] = {}
    remaining = episodes
    while remaining > 0:
        obs = env.reset()
        params = env.episode_parameters()
        finished = np.zeros(n, dtype=bool)
        success = np.zeros(n, dtype=bool)
        first_success = np.full(n, np.nan)
        first_standing = np.full(n, np.nan)
        length = np.zeros(n)
        for step in range(env.max_episode_length):
            obs, _, dones, _ = env.step(policy(obs))  # Policy runs under inference_mode
            dones = dones.cpu().numpy().astype(bool)
            live = ~finished
            newly_successful = live & env.step_success & np.isnan(first_success)
            first_success[newly_successful] = (step + 1) * env.step_dt
            first_standing[live & env.step_standing & np.isnan(first_standing)] = (step + 1) * env.step_dt
            ending = live & dones
            success[ending] = env.step_success[ending]
            length[ending] = (step + 1) * env.step_dt
            finished |= dones
            if finished.all():
                break
        if not finished.all():  # cannot happen with time-outs on; guards a config without them
            raise RuntimeError(f"{int((~finished).sum())} envs did not finish an episode in "
                               f"{env.max_episode_length} steps")
        take = min(n, remaining)
        batch = {"success": success, "time_to_success_s": np.where(success, first_success, np.nan),
                 "episode_length_s": length, "time_to_stand_s": first_standing, **params}
        for key, value in batch.items():
            records.setdefault(key, []).append(np.asarray(value)[:take])
        remaining -= take
    return {key: np.concatenate(parts) for key, parts in records.items()}


def summarise(condition: str, level: float | str, episodes: dict[str, np.ndarray]) -> dict:
    n = int(episodes["success"].size)
    k = int(episodes["success"].sum())
    low, high = wilson_interval(k, n)
    times = episodes["time_to_success_s"][episodes["success"]]
    stand = episodes["time_to_stand_s"]
    stood = np.isfinite(stand)
    return {"condition": condition, "level": level, "episodes": n, "successes": k, "success_rate": k / n,
            "ci95_low": low, "ci95_high": high,
            "mean_time_to_success_s": float(np.mean(times)) if times.size else float("nan"),
            # the biped stance reached at any step (from a four-wheel spawn: the stand-up; from a standing one: ~0 s)
            "stood_rate": float(np.mean(stood)), "median_time_to_stand_s": float(np.median(stand[stood])) if stood.any()
            else float("nan")}


def write_csv(path: Path, rows: list[dict], columns: list[str] | tuple[str, ...]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(columns))
        writer.writeheader()
        for row in rows:
            writer.writerow({c: (f"{row[c]:.6g}" if isinstance(row[c], float) else row[c]) for c in columns})
    tmp.replace(path)  # a finished table is replaced whole, never left half-written


def format_table(rows: list[dict]) -> str:
    head = f"{'condition':<16} {'level':>7} {'episodes':>8} {'success':>8} {'95% CI':>15} {'t_success':>10}"
    lines = [head, "-" * len(head)]
    for r in rows:
        t = r["mean_time_to_success_s"]
        lines.append(f"{r['condition']:<16} {str(r['level']):>7} {r['episodes']:>8} {r['success_rate']:>8.3f} "
                     f"{'[' + format(r['ci95_low'], '.3f') + ', ' + format(r['ci95_high'], '.3f') + ']':>15} "
                     f"{'-' if math.isnan(t) else format(t, '.2f') + ' s':>10}")
    return "\n".join(lines)


def plot_sweep(path: Path, sweep: Sweep, rows: list[dict], title: str) -> None:
    """Fig. 9-style panel: success rate with its 95% interval against the sweep's level."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    levels = np.array([float(r["level"]) for r in rows])
    rate = np.array([r["success_rate"] for r in rows])
    low = rate - np.array([r["ci95_low"] for r in rows])
    high = np.array([r["ci95_high"] for r in rows]) - rate
    fig, ax = plt.subplots(figsize=(4.2, 3.2))
    ax.errorbar(levels, rate, yerr=[low, high], marker="o", capsize=3)
    ax.set_xlabel(sweep.xlabel)
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


def evaluate(args: argparse.Namespace) -> list[dict]:
    from curiosity_rl.rollout import RunError, find_checkpoint, load_run_config, open_rollout, task_of

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    cfg = load_run_config(args.run)
    task = task_of(cfg)
    checkpoint = find_checkpoint(args.run, args.checkpoint)
    num_envs = min(args.episodes, args.num_envs)
    out = Path(args.out) if args.out else Path(args.run) / "eval"
    label = f"{Path(args.run).name} {checkpoint.stem}"
    if args.ood is None:
        if args.levels:
            raise ValueError("--levels applies to an --ood sweep only")
        conditions = [("in_distribution", "-", [])]
    else:
        sweep = ood_sweeps(task).get(args.ood)
        if sweep is None:
            raise RunError(f"--ood {args.ood} applies to {tasks_accepting(args.ood)}, not to this run's task {task}")
        levels = args.levels or list(sweep.default_levels)
        if any(level < 0 for level in levels):
            raise ValueError(f"--levels must be >= 0, got {levels}")
        conditions = [(args.ood, level, sweep.overrides(cfg, level)) for level in levels]

    rows, episode_rows = [], []
    for condition, level, overrides in conditions:
        start = time.perf_counter()
        env, policy, _ = open_rollout(args.run, None, num_envs, args.seed, str(checkpoint),
                                      overrides=list(args.set) + overrides)
        episodes = run_episodes(env, policy, args.episodes)
        row = summarise(condition, level, episodes)
        rows.append(row)
        for i in range(args.episodes):
            episode_rows.append({"condition": condition, "level": level, "episode": i,
                                 **{k: (bool(v[i]) if v.dtype == bool else float(v[i])) for k, v in episodes.items()}})
        print(f"{condition} {level}: success {row['success_rate']:.3f} over {row['episodes']} episodes "
              f"({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    name = "eval" if args.ood is None else f"ood_{args.ood}"
    write_csv(out / f"{name}.csv", rows, RESULT_COLUMNS)
    write_csv(out / f"{name}_episodes.csv", episode_rows, list(episode_rows[0]))
    if args.ood is not None:
        plot_sweep(out / f"{name}.png", sweep, rows, f"{task}, {label}")
    print(f"{task}, {label}, seed {args.seed}")
    print(format_table(rows))
    print(f"written: {out / (name + '.csv')}" + (f", {out / (name + '.png')}" if args.ood else ""))
    return rows


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.evaluate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", required=True, help="training run directory")
    parser.add_argument("--checkpoint", default=None, help="checkpoint in the run (default: the latest)")
    parser.add_argument("--episodes", type=int, default=1000, help="episodes per condition (one per env)")
    parser.add_argument("--num-envs", type=int, default=1000, help="envs stepped at once (at most --episodes)")
    parser.add_argument("--seed", type=int, default=12345, help="seed of the evaluation's randomisation")
    parser.add_argument("--ood", default=None, choices=SWEEP_NAMES, help="an out-of-distribution sweep")
    parser.add_argument("--levels", type=float, nargs="+", default=None, help="the sweep's levels")
    parser.add_argument("--out", default=None, help="output directory (default: <run>/eval)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="dotted override of the run's config")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        evaluate(args)
    except (ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
