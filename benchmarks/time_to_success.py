"""Learning per wall-clock minute: iterations and minutes until a task's success rate first reaches 50% and
90% (10-iteration trailing mean), for named training settings over seeds.

    python benchmarks/time_to_success.py --out runs/tts --seeds 1-3 --workers 2 --threads 1
    python benchmarks/time_to_success.py --out runs/tts --only "512 envs" --seeds 1-3
    python benchmarks/time_to_success.py --out runs/tts --summary-only      # the table of what has run

Every (setting, seed) is one `python -m curiosity_rl.train` run under `<out>/<setting>/`, with the
default config plus the setting's `--set` overrides. A run is stopped (SIGTERM: it saves a checkpoint)
once its trailing success mean reaches --stop-at, or at --max-iterations; rerunning the command resumes
unfinished runs and skips finished ones. With --workers 2 --threads 1 two runs share the machine, so their
wall minutes are not those of a run alone: the table gives iterations (independent of the thread count
up to seed-level noise), the minutes observed, and the seconds per iteration observed, so that minutes
alone can be estimated with benchmarks/iteration_profile.py's seconds per iteration.
"""

from __future__ import annotations

import argparse
import csv
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

from curiosity_rl.ablate import parse_int_list
from curiosity_rl.csv_logging import metrics_file, read_metrics

SMOOTH = 10  # trailing-mean window of the success rate, as in curiosity_rl.report
LEVELS = (0.5, 0.9)

# name -> extra train.py arguments on top of the defaults (the cpu profile and experiments/common.yaml)
E512 = ["--num-envs", "512"]
SETTINGS: dict[str, list[str]] = {
    "defaults": [],
    "physics 5ms x4": ["--overlay", "experiments/ablations/physics_5ms.yaml"],
    "256 envs": ["--num-envs", "256"],
    "1024 envs": ["--num-envs", "1024"],  # the cpu profile's earlier env count
    "512 envs": E512,
    "2048 envs": ["--num-envs", "2048"],
    "48 steps": ["--set", "train.num_steps_per_env=48"],
    "512 envs, 48 steps": E512 + ["--set", "train.num_steps_per_env=48"],
    "512 envs, 12 steps": E512 + ["--set", "train.num_steps_per_env=12"],
    "512 envs, ppo 3 epochs 2 minibatches": E512 + ["--set", "train.algorithm.num_learning_epochs=3",
                                                    "--set", "train.algorithm.num_mini_batches=2"],
    "512 envs, ppo 5 epochs 2 minibatches": E512 + ["--set", "train.algorithm.num_mini_batches=2"],
    "512 envs, networks [256,128,64]": E512 + ["--set", "train.actor.hidden_dims=[256,128,64]",
                                               "--set", "train.critic.hidden_dims=[256,128,64]"],
    "512 envs, networks [64,64]": E512 + ["--set", "train.actor.hidden_dims=[64,64]",
                                          "--set", "train.critic.hidden_dims=[64,64]"],
    "512 envs, init std 0.5": E512 + ["--set", "train.actor.distribution_cfg.init_std=0.5"],
}


def slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


def trailing_mean(values: list[float], k: int = SMOOTH) -> list[float]:
    out, window = [], []
    for v in values:
        window.append(v)
        window = window[-k:]
        out.append(sum(window) / len(window))
    return out


def milestones(metrics: Path) -> dict:
    """Iterations logged, seconds per iteration, and (iteration, minutes) of each level's first reach."""
    found = metrics_file(metrics.parent)  # plain, or archived (metrics.columns.xz, metrics.csv.xz)
    rows = read_metrics(found) if found is not None else []
    result = {"iterations": len(rows), "s_per_it": float("nan"), "wall_min": float("nan")}
    if not rows:
        return result | {level: None for level in LEVELS}
    success = [float(r["Metrics/success_rate"]) if r.get("Metrics/success_rate") else 0.0 for r in rows]
    smooth = trailing_mean(success)
    wall = [float(r["wall_s"]) for r in rows]
    result["wall_min"] = wall[-1] / 60
    result["s_per_it"] = wall[-1] / len(rows)
    result["final_success"] = sum(success[-SMOOTH:]) / len(success[-SMOOTH:])
    for level in LEVELS:
        hit = next((i for i, s in enumerate(smooth) if s >= level), None)
        result[level] = None if hit is None else (int(rows[hit]["iteration"]), wall[hit] / 60)
    return result


class Job:
    def __init__(self, name: str, seed: int, args: argparse.Namespace):
        self.name, self.seed = name, seed
        self.root = Path(args.out) / slug(name)
        self.run_dir = self.root / args.task / f"curiosity_cw100_seed{seed}"
        self.done_flag = self.run_dir / "time_to_success.done"
        self.cmd = [sys.executable, "-m", "curiosity_rl.train", "--task", args.task, "--seed", str(seed),
                    "--run-dir", str(self.root), "--max-iterations", str(args.max_iterations),
                    "--set", f"run.torch_threads={args.threads}", "--set", f"env.sim.nthread={args.threads}",
                    *SETTINGS[name]]
        self.proc: subprocess.Popen | None = None

    def start(self, threads: int) -> None:
        cmd = self.cmd + (["--resume"] if (self.run_dir / "config.yaml").exists() else [])
        self.root.mkdir(parents=True, exist_ok=True)
        log = (self.root / f"seed{self.seed}.log").open("a")
        self.proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                     env=dict(os.environ, OMP_NUM_THREADS=str(threads)))

    def reached(self, level: float) -> bool:
        return milestones(self.run_dir / "metrics.csv")[level] is not None


def _interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def run_jobs(jobs: list[Job], args: argparse.Namespace) -> None:
    pending = list(jobs)
    running: list[Job] = []
    signal.signal(signal.SIGTERM, _interrupt)  # a background launcher ignores SIGINT: stop it with SIGTERM
    try:
        while pending or running:
            while pending and len(running) < args.workers:
                job = pending.pop(0)
                if job.done_flag.exists():  # finished, possibly by another launcher meanwhile
                    continue
                job.start(args.threads)
                running.append(job)
                print(f"[tts] started {job.name} seed {job.seed}", flush=True)
            time.sleep(5)
            for job in list(running):
                if job.proc.poll() is None and job.reached(args.stop_at):
                    job.proc.send_signal(signal.SIGTERM)  # train.py saves a checkpoint and exits
                    job.proc.wait(timeout=300)
                if job.proc.poll() is not None:
                    running.remove(job)
                    if job.proc.returncode in (0, 130) and (job.reached(args.stop_at) or job.proc.returncode == 0):
                        job.done_flag.write_text("done\n")
                    print(f"[tts] {job.name} seed {job.seed} exited {job.proc.returncode}", flush=True)
    except KeyboardInterrupt:
        for job in running:
            job.proc.send_signal(signal.SIGTERM)
        for job in running:
            job.proc.wait(timeout=300)
        raise


def summary(jobs: list[Job], out: Path) -> str:
    lines = ["| setting | seed | iterations | s / iteration | final success | 50%: iteration (min) | "
             "90%: iteration (min) |", "|---|---|---|---|---|---|---|"]
    rows = []
    by_setting: dict[str, list[dict]] = {}
    for job in jobs:
        m = milestones(job.run_dir / "metrics.csv")
        if not m["iterations"]:
            continue
        by_setting.setdefault(job.name, []).append(m)
        cells = [f"{m[lv][0]} ({m[lv][1]:.1f})" if m[lv] else "not reached" for lv in LEVELS]
        lines.append(f"| {job.name} | {job.seed} | {m['iterations']} | {m['s_per_it']:.2f} | "
                     f"{m.get('final_success', float('nan')):.2f} | {cells[0]} | {cells[1]} |")
        rows.append({"setting": job.name, "seed": job.seed, "iterations": m["iterations"],
                     "s_per_it": m["s_per_it"], "final_success": m.get("final_success"),
                     **{f"it_{int(lv * 100)}": m[lv][0] if m[lv] else "" for lv in LEVELS},
                     **{f"min_{int(lv * 100)}": round(m[lv][1], 2) if m[lv] else "" for lv in LEVELS}})
    lines += ["", "| setting | seeds | reached 90% | median iterations to 50% / 90% (a run that has not reached "
              "a level counts as its iterations so far, >) | median s / iteration |", "|---|---|---|---|---|"]
    for name, ms in by_setting.items():
        med = []
        for lv in LEVELS:
            its = sorted((m[lv][0], "") if m[lv] else (m["iterations"], ">") for m in ms)
            mid = its[(len(its) - 1) // 2] if len(its) % 2 else max(its[len(its) // 2 - 1: len(its) // 2 + 1])
            med.append(f"{mid[1]}{mid[0]}")
        lines.append(f"| {name} | {len(ms)} | {sum(m[0.9] is not None for m in ms)}/{len(ms)} | "
                     f"{med[0]} / {med[1]} | {statistics.median(m['s_per_it'] for m in ms):.2f} |")
    if rows:
        with (out / "time_to_success.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="push_door")
    parser.add_argument("--out", required=True)
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME", help=f"settings out of {list(SETTINGS)}")
    parser.add_argument("--seeds", default="1-3")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--stop-at", type=float, default=0.9, help="stop a run when its trailing success mean "
                                                                   "reaches this level")
    parser.add_argument("--max-iterations", type=int, default=800)
    parser.add_argument("--summary-only", action="store_true")
    args = parser.parse_args()
    unknown = sorted(set(args.only or []) - set(SETTINGS))
    if unknown:
        parser.error(f"unknown setting(s) {unknown}; known: {list(SETTINGS)}")
    if args.stop_at not in LEVELS:
        parser.error(f"--stop-at must be one of {LEVELS}, got {args.stop_at}")
    names = args.only or list(SETTINGS)
    jobs = [Job(name, seed, args) for name in names for seed in parse_int_list(args.seeds, "--seeds")]
    if not args.summary_only:
        run_jobs(jobs, args)
    print(summary(jobs, Path(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
