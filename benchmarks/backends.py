"""Physics backends side by side : push-door env steps per second at several env counts,
and seconds per training iteration, for every backend in `curiosity_rl.envs.sim.BACKENDS`.

    python benchmarks/backends.py                                   # 1024-16384 envs, all backends
    python benchmarks/backends.py --num-envs 512 1024 --steps 20 --iterations 3 --threads 1   # quick look
    python benchmarks/backends.py --out docs/benchmark_backends.txt

Each env-step measurement draws actions from U(-1, 1)^16 (a fixed torch generator), warms up 5 steps and
times `--steps` policy steps of the full env (physics, rewards, observations, resets); the best of
`--repeats` is kept. An iteration is timed through `python -m curiosity_rl.train` itself (512 envs by
default, the cpu profile) as the mean wall time of its iterations after the first. The machine, thread
count and versions are printed first: numbers from different machines or thread counts do not compare.
`batch` runs the numpy namespace on the CPU; `warp` runs the torch namespace on `--device` (CUDA when torch
sees a GPU, else Warp's cpu device), with PPO on the same device for the training iterations.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import torch

from curiosity_rl.csv_logging import read_metrics
from curiosity_rl.envs import make
from curiosity_rl.envs.sim import BACKENDS

TASK = "push_door"


def _placement(backend: str, device: str) -> tuple[str, str]:
    """(namespace, torch device) a backend runs on here."""
    return ("torch", device) if backend == "warp" else ("numpy", "cpu")


def _sync(device: str) -> None:
    if str(device).startswith("cuda"):
        torch.cuda.synchronize()


def env_steps_per_s(backend: str, num_envs: int, steps: int, threads: int, repeats: int, device: str,
                    seed: int = 0) -> float:
    namespace, env_device = _placement(backend, device)
    env = make(TASK, num_envs, seed=seed, device=env_device,
               sim={"backend": backend, "nthread": threads, "namespace": namespace})
    gen = torch.Generator().manual_seed(seed)
    best = 0.0
    for _ in range(repeats):
        actions = [(torch.rand(num_envs, 16, generator=gen) * 2 - 1).to(env_device) for _ in range(steps + 5)]
        for a in actions[:5]:
            env.step(a)
        _sync(env_device)
        start = time.perf_counter()
        for a in actions[5:]:
            env.step(a)
        _sync(env_device)
        best = max(best, steps * num_envs / (time.perf_counter() - start))
    return best


def seconds_per_iteration(backend: str, num_envs: int, iterations: int, threads: int, device: str) -> float:
    """Mean wall seconds of a training iteration (after the first), measured by train.py's own metrics."""
    namespace, env_device = _placement(backend, device)
    with tempfile.TemporaryDirectory() as root:
        cmd = [sys.executable, "-m", "curiosity_rl.train", "--task", TASK, "--num-envs", str(num_envs),
               "--max-iterations", str(iterations), "--run-dir", root, "--set", f"env.sim.backend={backend}",
               "--set", f"env.sim.namespace={namespace}", "--device", env_device,
               "--set", f"env.sim.nthread={threads}", "--set", f"run.torch_threads={threads}"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}")
        rows = read_metrics(next(Path(root).rglob("metrics.csv")))
    wall = [float(r["wall_s"]) for r in rows]
    return (wall[-1] - wall[0]) / (len(wall) - 1)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--backends", nargs="+", default=sorted(BACKENDS), choices=sorted(BACKENDS))
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1024, 4096, 16384])
    parser.add_argument("--steps", type=int, default=30, help="timed policy steps per measurement")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--iteration-envs", type=int, default=512, help="envs of the timed training run")
    parser.add_argument("--iterations", type=int, default=4, help="training iterations to time (0: skip)")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1, help="physics and torch threads")
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu",
                        help="where warp and its PPO run (default: cuda when torch sees a GPU)")
    parser.add_argument("--out", type=Path, default=None, help="also write the table here")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    lines = [f"# {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, {args.threads} threads; "
             f"mujoco {mujoco.__version__}, torch {torch.__version__}; "
             f"cuda: {torch.cuda.get_device_name(0) if torch.cuda.is_available() else 'none (not measured on a GPU)'}",
             f"warp on: {args.device}", "| backend | envs | env steps/s |", "|---|---|---|"]
    print("\n".join(lines), flush=True)
    for backend in args.backends:
        for n in args.num_envs:
            rate = env_steps_per_s(backend, n, args.steps, args.threads, args.repeats, args.device)
            lines.append(f"| {backend} | {n} | {rate:,.0f} |")
            print(lines[-1], flush=True)
    if args.iterations >= 2:
        lines += ["", f"| backend | envs | s per training iteration ({args.iterations} iterations) |", "|---|---|---|"]
        print("\n".join(lines[-3:]), flush=True)
        for backend in args.backends:
            s = seconds_per_iteration(backend, args.iteration_envs, args.iterations, args.threads, args.device)
            lines.append(f"| {backend} | {args.iteration_envs} | {s:.2f} |")
            print(lines[-1], flush=True)
    if args.out:
        args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
