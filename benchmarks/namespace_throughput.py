"""Env steps/s of the push door on the batch backend, numpy or torch namespace (docs/benchmarks.md).

    python benchmarks/namespace_throughput.py [--namespace numpy|torch] [--num-envs 1024]

One thread for torch and the batch, 5 warm-up and 40 timed policy steps of U(-1, 1) actions; prints one
number. To compare two commits, run it from a `git worktree` of each with PYTHONPATH, alternated, on an
otherwise idle machine (beside a training the same pairs vary by +-20%).
"""

import argparse
import time

import numpy as np
import torch

from curiosity_rl.envs import make


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", choices=("numpy", "torch"), default=None,
                        help="env.sim.namespace (default: the YAML's); omit to run on commits that predate it")
    parser.add_argument("--num-envs", type=int, default=1024)
    args = parser.parse_args()
    torch.set_num_threads(1)
    sim = {"nthread": 1, **({"namespace": args.namespace} if args.namespace else {})}
    env = make("push_door", args.num_envs, seed=0, sim=sim)
    rng = np.random.default_rng(0)
    actions = [torch.as_tensor(rng.uniform(-1, 1, (args.num_envs, 16)), dtype=torch.float32) for _ in range(45)]
    for action in actions[:5]:
        env.step(action)
    start = time.perf_counter()
    for action in actions[5:]:
        env.step(action)
    print(f"{40 * args.num_envs / (time.perf_counter() - start):.0f}")


if __name__ == "__main__":
    main()
