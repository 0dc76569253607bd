"""What the exploration snapshots cost (curiosity_rl/exploration.py): the recorder's own time per snapshot
iteration against the iteration's time, and the file's size.

    python benchmarks/exploration_cost.py                  # push door, 512 envs, 1 thread, 30 iterations
    python benchmarks/exploration_cost.py --task package

Trains with a snapshot at every iteration (run.exploration.every=1) and times the recorder's calls (its
on_step after every env step, its end_iteration with the atomic file write) inside the same process, so the
share is a ratio within one run. The default logs every 20th iteration: its cost is that share / 20.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from curiosity_rl import exploration as E  # noqa: E402
from curiosity_rl import train as T  # noqa: E402
from curiosity_rl.csv_logging import read_metrics  # noqa: E402


def timed(cls, name: str, spent: list[float]) -> None:
    original = getattr(cls, name)

    def wrapper(self, *args, **kwargs):
        start = time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            spent.append(time.perf_counter() - start)
    setattr(cls, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="push_door")
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--num-envs", type=int, default=512)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    spent: list[float] = []
    timed(E.ExplorationRecorder, "on_step", spent)
    timed(E.ExplorationRecorder, "end_iteration", spent)
    with tempfile.TemporaryDirectory() as root:
        code = T.main(["--task", args.task, "--run-dir", root, "--num-envs", str(args.num_envs),
                       "--max-iterations", str(args.iterations), "--set", "run.exploration.every=1",
                       "--set", f"run.torch_threads={args.threads}", "--set", f"env.sim.nthread={args.threads}",
                       "--set", "train.save_interval=100000"])
        assert code == 0, code
        run = next(Path(root).glob(f"{args.task}/*"))
        rows = read_metrics(run / "metrics.csv")
        size = (run / E.EXPLORATION_FILE).stat().st_size
    wall = [float(r["wall_s"]) for r in rows]
    per_iteration = (wall[-1] - wall[0]) / (len(wall) - 1)  # from the first row's end: start-up left out
    recorder = sum(spent) / len(rows)  # every call of every iteration, the first file write included
    snapshots = args.iterations
    print(f"{args.task}, {args.num_envs} envs, {args.threads} thread(s), {args.iterations} iterations, a snapshot "
          f"in each: {per_iteration:.3f} s per iteration, recorder {recorder * 1000:.1f} ms per snapshot iteration "
          f"= {100 * recorder / per_iteration:.2f}% of it; at every 20: {100 * recorder / per_iteration / 20:.3f}%")
    print(f"file: {size / 1024:.1f} KB for {snapshots} snapshots ({size / snapshots / 1024:.2f} KB each; "
          f"projected 2000 iterations at every 20, 100 snapshots: {100 * size / snapshots / 1024:.0f} KB)")


if __name__ == "__main__":
    main()
