"""How often the package task's curiosity-state distances reach their clip : the curiosity
state is [package velocity (3), min(d_PB, clip), min(d_CP, clip)] (paper 3.4, `observations.distance_clip`,
2 m); a clip that binds often would hide where the package or the robot went.

    python benchmarks/package_curiosity_clip.py                      # shipped policy and a random policy
    python benchmarks/package_curiosity_clip.py --num-envs 64 --steps 100 --threads 1

Each policy runs `--steps` policy steps on `--num-envs` envs (episodes reset as in training); the script prints,
per distance, its mean, its maximum and the fraction of env steps at the clip.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from curiosity_rl.rollout import open_rollout

SHIPPED = "docs/results/policies/package"


def clip_stats(run: str | None, checkpoint: str | None, num_envs: int, steps: int, seed: int, threads: int) -> dict:
    """Mean, max and at-clip fraction of d_PB and d_CP over a rollout (random policy when `run` is None)."""
    env, policy, cfg = open_rollout(run, None if run else "package", num_envs, seed, checkpoint=checkpoint,
                                    random=run is None, overrides=[f"env.sim.nthread={threads}"])
    clip = float(cfg["env"]["observations"]["distance_clip"])
    obs, dist = env.get_observations(), []
    with torch.inference_mode():
        for _ in range(steps):
            obs, _, _, _ = env.step(policy(obs))
            dist.append(obs["rnd_state"][:, 3:5].numpy().copy())
    dist = np.concatenate(dist)
    return {name: (float(d.mean()), float(d.max()), float(np.mean(d >= clip - 1e-6)))
            for name, d in (("d_PB", dist[:, 0]), ("d_CP", dist[:, 1]))} | {"clip": clip}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=400, help="policy steps (400: one full episode)")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--run", default=SHIPPED, help="trained run to roll out beside the random policy")
    parser.add_argument("--checkpoint", default="model_2500.pt")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    for name, run, ckpt in ((f"{args.run} {args.checkpoint}", args.run, args.checkpoint),
                            ("random policy", None, None)):
        stats = clip_stats(run, ckpt, args.num_envs, args.steps, args.seed, args.threads)
        print(f"{name} (clip {stats['clip']} m, {args.num_envs} envs x {args.steps} steps): " + "; ".join(
            f"{k} mean {m:.2f} m, max {x:.2f} m, at the clip in {100 * f:.2f}% of steps"
            for k, (m, x, f) in ((k, stats[k]) for k in ("d_PB", "d_CP"))))


if __name__ == "__main__":
    main()
