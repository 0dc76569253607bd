"""Where a training iteration's time goes, for candidate cpu-profile settings (env count, network sizes,
threads): each setting is a short real training run (push door, curiosity), in its own process.

    python benchmarks/iteration_profile.py                       # the table of docs/benchmarks.md
    python benchmarks/iteration_profile.py --iterations 4        # quick look

Reported per setting, over the iterations after the first two (warm-up): seconds per iteration, its
collection part (env stepping, policy inference, storage) and learning part (PPO + RND update), env steps
per second end to end, and iterations (PPO updates) per minute. Throughput is one input of "learning per
wall-clock minute"; fewer envs give more updates per minute on fewer samples each. The last setting runs
two trainings at once with one thread each (what `ablate --workers 2 --threads 1` does): its seconds per
iteration are each run's, its env steps per second the two runs' sum.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

# name, num_envs, hidden dims (actor = critic), torch threads, MuJoCo threads, runs at once, extra --set
SETTINGS = [
    ("cpu profile", 512, "[128,64,32]", 2, 2, 1, []),
    ("previous defaults (1024 envs, 5 ms x 4)", 1024, "[128,64,32]", 2, 2, 1,
     ["env.sim.timestep=0.005", "env.sim.decimation=4"]),
    ("1024 envs", 1024, "[128,64,32]", 2, 2, 1, []),
    ("2048 envs", 2048, "[128,64,32]", 2, 2, 1, []),
    ("256 envs", 256, "[128,64,32]", 2, 2, 1, []),
    ("48 steps", 512, "[128,64,32]", 2, 2, 1, ["train.num_steps_per_env=48"]),
    ("ppo 3 epochs 2 minibatches", 512, "[128,64,32]", 2, 2, 1,
     ["train.algorithm.num_learning_epochs=3", "train.algorithm.num_mini_batches=2"]),
    ("networks [256,128,64]", 512, "[256,128,64]", 2, 2, 1, []),
    ("paper networks", 512, "[512,256,128]", 2, 2, 1, []),
    ("torch 1, mujoco 2 threads", 512, "[128,64,32]", 1, 2, 1, []),
    ("torch 2, mujoco 1 thread", 512, "[128,64,32]", 2, 1, 1, []),
    ("1 thread", 512, "[128,64,32]", 1, 1, 1, []),
    ("2 runs x 1 thread", 512, "[128,64,32]", 1, 1, 2, []),
]
WARMUP = 2


def profile(name: str, num_envs: int, hidden: str, threads: int, mujoco_threads: int, copies: int,
            extra: list[str], iterations: int, root: Path) -> dict:
    run_root = root / name.replace(" ", "_")
    procs = []
    for seed in range(copies):  # started together, so the copies share the CPUs for the whole measurement
        cmd = [sys.executable, "-m", "curiosity_rl.train", "--task", "push_door", "--run-dir", str(run_root),
               "--seed", str(seed), "--max-iterations", str(iterations), "--num-envs", str(num_envs),
               "--set", f"train.actor.hidden_dims={hidden}", "--set", f"train.critic.hidden_dims={hidden}",
               "--set", f"run.torch_threads={threads}", "--set", f"env.sim.nthread={mujoco_threads}",
               "--set", f"train.save_interval={10 * iterations}"]
        for item in extra:
            cmd += ["--set", item]
        procs.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                      env=dict(os.environ, OMP_NUM_THREADS=str(threads))))
    for proc in procs:
        _, stderr = proc.communicate()
        if proc.returncode != 0:
            raise RuntimeError(f"{name}: training failed:\n{stderr[-2000:]}")
    rows = []
    for metrics in sorted(run_root.glob("*/*/metrics.csv")):
        with metrics.open(newline="") as f:
            rows += list(csv.DictReader(f))[WARMUP:]
    collect = sum(float(r["Perf/collection_time"]) for r in rows) / len(rows)
    learn = sum(float(r["Perf/learning_time"]) for r in rows) / len(rows)
    env_ms = sum(float(r["Perf/env_step_ms"]) for r in rows) / len(rows)
    steps_per_env = next((int(x.split("=")[1]) for x in extra if x.startswith("train.num_steps_per_env=")), 24)
    steps = num_envs * steps_per_env * copies
    total = collect + learn
    return {"name": name, "num_envs": num_envs, "hidden": hidden, "threads": f"{threads}/{mujoco_threads}",
            "s_per_it": total,
            "collect_s": collect, "env_s": env_ms * steps_per_env / 1e3, "learn_s": learn, "steps_per_s": steps / total,
            "it_per_min": 60 * copies / total}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME",
                        help="settings to run (the cpu profile, the baseline, is always run)")
    args = parser.parse_args()
    names = [s[0] for s in SETTINGS]
    unknown = sorted(set(args.only or []) - set(names))
    if unknown:
        parser.error(f"unknown setting(s) {unknown}; known: {names}")
    settings = [s for s in SETTINGS if args.only is None or s[0] in args.only or s is SETTINGS[0]]
    if args.iterations <= WARMUP:
        parser.error(f"--iterations must exceed the {WARMUP} warm-up iterations")
    with tempfile.TemporaryDirectory() as tmp:
        results = [profile(*setting, args.iterations, Path(tmp)) for setting in settings]
    base = results[0]
    print(f"push door, curiosity, 24 steps per env and iteration unless set, {args.iterations - WARMUP} iterations "
          f"after {WARMUP} warm-up, {os.cpu_count()} CPUs")
    print("| setting | envs | networks | threads (torch/MuJoCo) | s / iteration | collect (env.step) | learn | "
          "env steps/s | vs cpu profile | iterations / min (all runs) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r['name']} | {r['num_envs']} | {r['hidden']} | {r['threads']} | {r['s_per_it']:.2f} | "
              f"{r['collect_s']:.2f} ({r['env_s']:.2f}) | {r['learn_s']:.2f} | {r['steps_per_s']:,.0f} | "
              f"{r['steps_per_s'] / base['steps_per_s']:.2f}x | {r['it_per_min']:.1f} |")


if __name__ == "__main__":
    main()
