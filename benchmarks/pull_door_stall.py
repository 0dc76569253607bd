"""Where a pull-door policy is when its door stops opening: `python benchmarks/pull_door_stall.py --run <run>`.

Runs one deterministic episode per env with the run's policy and prints, as medians over the episodes whose
door opened past --min-angle:
  - at the step of each episode's largest hinge angle: the base's and each front wheel's distance from the
    hinge axis and their angle around it (the angle at which the door panel would reach them; the panel's
    free edge swings on a 0.92 m circle);
  - while doors open (hinge velocity above 0.05 rad/s): the base's horizontal velocity and the front
    wheels' spin.
A diagnostic for the pull door's stall analysis (docs/results/pull_door.md, section 4), not a test.
"""

from __future__ import annotations

import argparse

import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.rollout import open_rollout


def around_hinge(xy: np.ndarray, hinge_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from the hinge axis and the door angle whose panel line passes through each point."""
    rel = xy - hinge_xy
    # At door angle a the panel points along (-sin a, cos a) from the hinge (the pull door opens towards -x).
    return np.linalg.norm(rel, axis=-1), np.arctan2(-rel[..., 0], rel[..., 1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", required=True)
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--min-angle", type=float, default=0.2, help="rad; episodes whose door opened at least this")
    args = parser.parse_args()
    env, policy, _ = open_rollout(args.run, None, args.episodes, args.seed, args.checkpoint,
                                  overrides=["run.torch_threads=1", "env.sim.nthread=1"])
    m = env.model
    hinge_xy = env.xpos[0, m.body(C.DOOR_BODY).id, :2].copy()
    wheel_dofs = np.array([m.jnt_dofadr[m.joint(j).id] for j in C.FRONT_WHEEL_JOINTS])
    n = env.num_envs
    best = np.zeros(n)
    base_at, wheels_at = np.zeros((n, 2)), np.zeros((n, 2, 2))
    alive = np.ones(n, dtype=bool)
    base_vel, spin = [], []
    obs = env.reset()
    for _ in range(env.max_episode_length):
        obs, _, dones, _ = env.step(policy(obs))
        hinge = env.qpos[:, env.door_qadr[0]]
        higher = alive & (hinge > best)
        best[higher] = hinge[higher]
        base_at[higher] = env.xpos[higher, env.base_id, :2]
        wheels_at[higher] = env.xpos[higher][:, env.front_wheel_ids, :2]
        opening = alive & (env.qvel[:, env.door_dadr[0]] > 0.05)
        base_vel.append(env.qvel[opening, 0:2])
        spin.append(env.qvel[opening][:, wheel_dofs])
        alive &= ~dones.cpu().numpy().astype(bool)
    sel = best > args.min_angle
    print(f"largest hinge angle per episode: median {np.median(best):.2f} rad, max {best.max():.2f}; "
          f"{sel.sum()} of {n} episodes past {args.min_angle} rad")
    if not sel.any():
        return
    r, a = around_hinge(base_at[sel], hinge_xy)
    print(f"at the largest angle: base {np.median(r):.3f} m from the hinge, at {np.median(a):.2f} rad around it")
    for k, leg in enumerate(C.FRONT_LEGS):
        r, a = around_hinge(wheels_at[sel, k], hinge_xy)
        print(f"  {leg} wheel {np.median(r):.3f} m from the hinge, at {np.median(a):.2f} rad")
    base_vel, spin = np.concatenate(base_vel), np.concatenate(spin)
    print(f"while opening ({len(base_vel)} env steps): base velocity x, y median "
          f"{np.median(base_vel, 0).round(3)} m/s; "
          f"front wheel spin |median| {np.median(np.abs(spin), 0).round(2)} rad/s")


if __name__ == "__main__":
    main()
