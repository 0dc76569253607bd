"""The standing fraction of a trained policy with its mean action and with actions sampled as in training, and
why stood-up steps fail the stance test (training's Metrics/standing_fraction uses sampled actions).

    python benchmarks/standing_noise.py --run docs/results/runs/standup_recipe_2048envs_scaled_seed1_reramp1000 \
        --checkpoint model_2000.pt
    python benchmarks/standing_noise.py --run <run> --checkpoint <model> --num-envs 64 --steps 100   # quick look

Each rollout starts from a reset (the run's spawn, evaluation seed) and runs `--steps` policy steps on
`--num-envs` envs with resets as in training. Printed per action mode: the mean standing fraction over the steps,
and of the env steps after an env's episode has stood up, the fractions tilted beyond the stance angle, below its
height, and with a non-wheel part touching.
"""

from __future__ import annotations

import argparse

import numpy as np

from curiosity_rl.rollout import open_rollout


def standing_stats(run: str, checkpoint: str, stochastic: bool, num_envs: int, steps: int, seed: int) -> dict:
    env, policy, _ = open_rollout(run, None, num_envs, seed, checkpoint=checkpoint, stochastic=stochastic)
    obs = env.get_observations()
    fraction, stood, tilted, low, touching = [], 0, 0, 0, 0
    for _ in range(steps):
        obs, _, _, extras = env.step(policy(obs))
        fraction.append(extras["log"]["Metrics/standing_fraction"])
        state, has_stood = env._step_state(), np.asarray(env.has_stood)
        stood += int(has_stood.sum())
        tilted += int((has_stood & ~(state["base_x_up"] > env._standing_cos)).sum())
        low += int((has_stood & ~(state["base_height"] > env._standing_height)).sum())
        touching += int((has_stood & np.any(state["robot_contacts"], axis=1)).sum())
    per_stood = (lambda n: n / stood) if stood else (lambda n: float("nan"))
    return {"standing_fraction": float(np.mean(fraction)), "tilted": per_stood(tilted), "low": per_stood(low),
            "touching": per_stood(touching)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True)
    parser.add_argument("--checkpoint", default=None, help="default: the run's latest model_<it>.pt")
    parser.add_argument("--num-envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=400, help="policy steps (400: one episode)")
    parser.add_argument("--seed", type=int, default=12345)
    args = parser.parse_args()
    for stochastic in (False, True):
        stats = standing_stats(args.run, args.checkpoint, stochastic, args.num_envs, args.steps, args.seed)
        print(f"{'sampled' if stochastic else 'mean'} actions: standing fraction {stats['standing_fraction']:.3f}; "
              f"of stood-up env steps: tilted {100 * stats['tilted']:.1f}%, low {100 * stats['low']:.1f}%, "
              f"part touching {100 * stats['touching']:.1f}%")


if __name__ == "__main__":
    main()
