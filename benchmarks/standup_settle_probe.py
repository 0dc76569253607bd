"""Does a learned stand-up fail because it starts before the spawn's joint deviation has settled?

Runs a run's policy (mean action) from the paper's four-wheel spawn as evaluate.py does (one episode per env),
but for the first `settle` seconds of every episode the legs get the four-wheel crouch as targets
(env.spawn.quadruped_joint_pos) and the wheels zero velocity; then the policy takes over. The stand-up script
(benchmarks/standup_probe.py) settles 0.6 s in that pose before it rises and stands up from 73% of the paper's
spawns; this probe asks whether the policy, handed the same settled start, does better than from the raw spawn.

    python benchmarks/standup_settle_probe.py --run docs/results/runs/standup_recipe_seed2 --checkpoint model_1999.pt

Prints, per settle time: door (task) success with its 95% interval, the share of episodes that stood, and the
median time to stand (from the spawn, settle included).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
import torch

from curiosity_rl.envs import constants as C
from curiosity_rl.evaluate import run_episodes, summarise
from curiosity_rl.rollout import open_rollout


def settling_policy(env, policy, settle_s: float):
    """The policy, with the crouch's targets for the first `settle_s` of each episode."""
    steps = int(round(settle_s / env.step_dt))
    crouch = np.clip((env.quadruped_joint_pos - env.default_joint_pos) / env.leg_action_scale,
                     -env.action_clip, env.action_clip)
    crouch[C.NUM_LEG_JOINTS:] = 0.0  # wheels: zero velocity
    crouch = torch.as_tensor(crouch, dtype=torch.float32)

    def act(obs):
        actions = policy(obs).clone()
        holding = env.episode_length_buf < steps
        actions[holding] = crouch
        return actions

    return act


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", required=True)
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--settle-s", type=float, nargs="+", default=[0.0, 0.2, 0.4, 0.6])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--num-envs", type=int, default=500)
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--json", default=None, help="also write the table here")
    args = parser.parse_args(argv)
    if any(s < 0 for s in args.settle_s):
        parser.error(f"--settle-s must be >= 0, got {args.settle_s}")
    rows = []
    for settle in args.settle_s:
        env, policy, _ = open_rollout(args.run, None, min(args.num_envs, args.episodes), args.seed, args.checkpoint,
                                      overrides=list(args.set))
        if env.biped_fraction > 0:
            print(f"error: the run spawns {env.biped_fraction:.0%} of its robots standing; this probe is for "
                  f"four-wheel spawns (spawn.biped_fraction 0)", file=sys.stderr)
            return 2
        row = summarise("settle", settle, run_episodes(env, settling_policy(env, policy, settle), args.episodes))
        rows.append(row)
        print(f"settle {settle:.2f} s: success {row['success_rate']:.3f} "
              f"[{row['ci95_low']:.3f}, {row['ci95_high']:.3f}]"
              f", stood {row['stood_rate']:.3f}, median time to stand {row['median_time_to_stand_s']:.2f} s",
              flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
