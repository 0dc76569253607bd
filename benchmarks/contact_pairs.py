"""Which pairs of robot bodies can ever touch each other: the evidence behind `constants.UNREACHABLE_BODY_PAIRS`.

    python benchmarks/contact_pairs.py --samples 1000000            # the list in constants.py (hooks included)

MuJoCo tests every pair of robot bodies that are not parent and child for self-collision. Whether two
bodies can touch depends on the joint angles only, so this samples joint configurations uniformly within
the joint ranges (wheel angles over a full turn, which moves the hooks), with the robot in free space, and
records every body pair whose geoms come within --margin of each other. Pairs that never did are printed
as the Python tuple that constants.py holds; excluding them (`sim.contact_excludes`) spares the
broad and narrow phase pairs that cannot collide. Leg-leg and leg-base pairs that can touch stay, so those
collisions still end episodes.
"""

from __future__ import annotations

import argparse
import itertools

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.scene import add_hooks, build_model


def robot_body_pairs(model: mujoco.MjModel) -> list[tuple[str, str]]:
    """Robot body pairs MuJoCo would test for self-collision: different bodies, not parent and child, not
    excluded in the MJCF."""
    robot = [b for b in range(model.nbody) if model.body_rootid[b] == model.body(C.BASE_BODY).id
             and any(model.geom_bodyid == b)]
    excluded = {(int(s) >> 16, int(s) & 0xFFFF) for s in model.exclude_signature}
    pairs = []
    for a, b in itertools.combinations(robot, 2):
        if model.body_parentid[a] == b or model.body_parentid[b] == a or (a, b) in excluded:
            continue
        pairs.append(tuple(sorted((model.body(a).name, model.body(b).name))))
    return sorted(pairs)


def touching_pairs(samples: int, margin: float, seed: int = 0) -> tuple[list[tuple[str, str]], dict]:
    """All candidate pairs of the hooked robot, and how often each came within `margin` in `samples` configs."""
    model = build_model(DoorEnv.scene_xml, edit=add_hooks)  # hooks are geoms of the front wheel bodies: the superset
    model.geom_margin[:] = margin
    data = mujoco.MjData(model)
    robot_geoms = np.flatnonzero(model.body_rootid[model.geom_bodyid] == model.body(C.BASE_BODY).id)
    # Only self-collision matters here: the scene's geoms are moved out of reach by disabling them.
    scene_geoms = np.setdiff1d(np.arange(model.ngeom), robot_geoms)
    model.geom_contype[scene_geoms] = 0
    model.geom_conaffinity[scene_geoms] = 0
    joints = [model.joint(j).id for j in C.ACTUATED_JOINTS]
    qadr = model.jnt_qposadr[joints]
    lo = np.where(model.jnt_limited[joints], model.jnt_range[joints, 0], -np.pi)
    hi = np.where(model.jnt_limited[joints], model.jnt_range[joints, 1], np.pi)
    rng = np.random.default_rng(seed)
    counts: dict[tuple[str, str], int] = {}
    body_name = [model.body(b).name for b in range(model.nbody)]
    for q in rng.uniform(lo, hi, (samples, len(joints))):
        data.qpos[:] = model.qpos0
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)
        for con in data.contact[: data.ncon]:
            pair = tuple(sorted((body_name[model.geom_bodyid[con.geom1]], body_name[model.geom_bodyid[con.geom2]])))
            counts[pair] = counts.get(pair, 0) + 1
    return robot_body_pairs(model), counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--margin", type=float, default=0.02, help="m: pairs closer than this count as touching")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    pairs, counts = touching_pairs(args.samples, args.margin, args.seed)
    never = [p for p in pairs if p not in counts]
    print(f"# {len(pairs)} robot body pairs tested by MuJoCo; {len(counts)} came within {args.margin} m "
          f"in {args.samples} uniform joint configurations; {len(never)} never did")
    for pair, n in sorted(counts.items(), key=lambda item: -item[1]):
        print(f"#   {n / args.samples:.2e}  {pair[0]} - {pair[1]}")
    print("UNREACHABLE_BODY_PAIRS = (")
    for a, b in never:
        print(f"    ({a!r}, {b!r}),")
    print(")")


if __name__ == "__main__":
    main()
