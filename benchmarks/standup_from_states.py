"""Does a trained policy stand up, and from where? Runs a run's policy (mean action) from the paper's
four-wheel spawn and from states of its stand-up demos (env.spawn.standup_demos) taken at fixed points of the
recorded motion, and counts per start the spawns that stood (the training metric's condition on one step of
the first episode) and those still standing at the horizon.

    python benchmarks/standup_from_states.py --run runs/x/push_door/curiosity_cw100_seed1 --checkpoint model_400.pt

A start "demo f" is each demo's state at fraction f of its way from the spawn (0) to the stood-up state (1).
The training curve's standing fraction weighs every step of every env alike, so long upright episodes from late
demo states can hide that the early starts never stand: this table separates them.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import torch

from curiosity_rl.rollout import open_rollout


def stand_counts(env, policy, horizon_s: float, demo_fraction: float | None) -> dict:
    alive = np.ones(env.num_envs, dtype=bool)
    stood = np.zeros(env.num_envs, dtype=bool)
    standing_now = np.zeros(env.num_envs, dtype=bool)

    def observe(env, state, terminations, time_outs, done_ids):
        nonlocal standing_now
        standing_now = env._standing(state)
        stood[alive & standing_now] = True
        alive[done_ids] = False

    obs = env.reset()
    if demo_fraction is not None:
        ids = np.arange(env.num_envs)
        env._spawn_from_demos(ids, 1.0 - demo_fraction, exact=True)
        env.sim.forward(ids)
        obs = env._compute_observations()
    env.step_observers.append(observe)
    try:
        for _ in range(int(round(horizon_s / env.step_dt))):
            obs, _, _, _ = env.step(policy(obs))
    finally:
        env.step_observers.remove(observe)
    return {"stood": float(stood.mean()), "standing_at_horizon": float((alive & standing_now).mean()),
            "first_episode_ended": float((~alive).mean())}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--run", required=True)
    p.add_argument("--checkpoint")
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--horizon", type=float, default=3.0, help="s per start")
    p.add_argument("--fractions", type=float, nargs="+", default=[0.0, 0.25, 0.5, 0.75, 0.9, 1.0])
    p.add_argument("--seed", type=int, default=12345)
    p.add_argument("--set", action="append", default=[], help="dotted override of the run's config")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    env, policy, cfg = open_rollout(args.run, None, args.envs, args.seed, args.checkpoint,
                                    overrides=["env.sim.nthread=1", *args.set])
    rows = {"paper spawn": stand_counts(env, policy, args.horizon, None)}
    if env.standup_demos is not None:
        for f in args.fractions:
            rows[f"demo {f:g}"] = stand_counts(env, policy, args.horizon, f)
    print(json.dumps({"checkpoint": str(policy.checkpoint), "envs": args.envs, "horizon_s": args.horizon,
                      "starts": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
