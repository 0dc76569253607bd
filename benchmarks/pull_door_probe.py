"""Physical feasibility of the pull door: a scripted, not learned, motion of the right
front leg presses the handle, hooks the lever from behind, pulls the door past 1.5 rad and holds it there.

    python benchmarks/pull_door_probe.py                       # Table 3 means; prints phase by phase
    python benchmarks/pull_door_probe.py --video docs/results/pull_door_probe.mp4
    python benchmarks/pull_door_probe.py --trials 20 --seed 0  # door parameters drawn from Table 3
    python benchmarks/pull_door_probe.py --hold-base           # the same pull, the base held where it starts

The model is the pull-door task's (same MJCF, hooks, actuators, gains, torque limits, joint limits and
physics settings as training); the door gets eq. (4)'s constant torque, spring and damping as the env
applies them, and the latch opens once the handle passes `task.door.unlock_threshold`. What is scripted:
- The base is held upright (biped pose) by a weld to a mocap body, 5 mm higher than standing so that the
  hind wheels do not drag; during the pull the mocap body drives backwards along an arc around the hinge
  at <= 0.2 m/s, turning to face the lever, as a wheeled biped can (the push-door policies drive and turn
  like this). Balancing and driving are the policy's job; this probe asks whether the leg, hook, handle and
  door allow the pull at all.
- The right front leg's joint targets come from inverse kinematics of a point of the hook (damped least
  squares on the leg's three joints, restarted near the current solution when it stalls at a joint
  limit), rate-limited, with a task-space integral that removes the PD's sag; the wheel's velocity target
  turns the hook to a commanded direction. Every target goes through the same PD actuators as the
  policy's (position targets for the legs, velocity targets for the wheels).
With --hold-base the base stays where the pull starts, in front of the door's free half (the learned
policies that stall end there: docs/results/fig4/README.md), to see whether the door's swing meets the robot.
The left front leg is folded out of the way. Success: the hinge ends inside eq. (2)'s window [1.5, 2.1]
after the hold and no contact of a terminating body (constants.COLLISION_BODIES) happened on the way.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass, field

import mujoco
import numpy as np

from curiosity_rl.config import load_task_config
from curiosity_rl.envs import constants as C
from curiosity_rl.envs.motor import MotorParams, configure_actuators
from curiosity_rl.envs.registry import task_model
from curiosity_rl.envs.scene import BIPED_QUAT, weld_base_to_mocap

START_BASE = np.array([1.05, 0.50, 1.075])  # m; standing height is 1.07
FOLDED = {"HFE": 1.6, "KFE": -2.0}  # front-leg fold that keeps wheels clear of door and wall
BEND = np.array([0.0, -0.035, 0.15])  # right wheel frame: the hook's bend (end of its radial bar)
HOOK_PITCH = np.radians(10.0)  # radial bar 10 deg above the door normal: keeps the wheel off the lever
BEHIND_LEVER = 0.037  # m from the lever's axis towards the door face: the gap's middle (46 mm gap)
BELOW_LEVER = 0.04  # m, bend below the lever's axis: the hook's 5 cm tip stands up behind the lever
PULL_LEAD = 0.06  # m the hook target runs ahead of the lever, towards the robot
HOOK_SIDE = -0.025  # m along the lever from its centre towards its free end
BASE_SPEED = 0.2  # m/s of the scripted base path
BASE_OFFSET = (0.42, 0.235)  # m, lever in the robot's frame during the pull: forward, right
ANGLE_LEAD = 0.2  # rad, the base drives to where the door will be
POLICY_DT = 0.02  # s, the policy rate the targets are sent at


@dataclass
class DoorParams:
    """eq. (4) of the hinge and handle, Table 3."""
    hinge_torque: float = 10.0
    hinge_damping: float = 25.0
    handle_stiffness: float = 5.0
    handle_damping: float = 1.0

    @classmethod
    def draw(cls, rng: np.random.Generator, rand: dict) -> "DoorParams":
        def u(key, joint):
            mean, width = rand[key][0][joint], rand[key][1][joint]
            return float(rng.uniform(mean - width / 2, mean + width / 2))
        return cls(u("door_tau_const", 0), u("door_damping", 0), u("door_stiffness", 1), u("door_damping", 1))


@dataclass
class Result:
    hinge: float = 0.0
    max_hinge: float = 0.0
    unlocked_at: float | None = None
    collisions: dict = field(default_factory=dict)
    phases: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return 1.5 < self.hinge < 2.1 and not self.collisions


class PullProbe:
    def __init__(self, door: DoorParams, render: bool = False, hold_base: bool = False):
        self.hold_base = hold_base  # keep the base where the pull starts instead of driving it round the hinge
        cfg = load_task_config("pull_door")["env"]
        self.unlock_threshold = float(cfg["task"]["door"]["unlock_threshold"])

        def add_anchor(spec):
            weld_base_to_mocap(spec, START_BASE)

        m = self.m = task_model("pull_door", edit=add_anchor)  # the env's pull-door model, base welded
        configure_actuators(m, cfg["control"]["actuator"],
                            MotorParams.from_config(cfg["control"], C.NUM_LEG_JOINTS, len(C.WHEEL_JOINTS)),
                            C.NUM_LEG_JOINTS)
        d = self.d = mujoco.MjData(m)
        self.substeps = int(round(POLICY_DT / m.opt.timestep))
        hinge, handle = m.joint(C.DOOR_HINGE), m.joint(C.DOOR_HANDLE)
        self.hinge_q, self.handle_q = m.jnt_qposadr[hinge.id], m.jnt_qposadr[handle.id]
        m.dof_damping[hinge.dofadr[0]] = door.hinge_damping
        m.dof_damping[handle.dofadr[0]] = door.handle_damping
        m.jnt_stiffness[hinge.id] = 0.0
        m.jnt_stiffness[handle.id] = door.handle_stiffness
        d.qfrc_applied[hinge.dofadr[0]] = -door.hinge_torque  # opposes opening, as DoorEnv applies it
        self.latch = m.equality(C.DOOR_LATCH).id

        base_q = m.jnt_qposadr[m.joint(C.BASE_FREE_JOINT).id]
        d.qpos[base_q: base_q + 3], d.qpos[base_q + 3: base_q + 7] = START_BASE, BIPED_QUAT
        pose = dict(cfg["control"]["default_joint_pos"])
        for leg in C.FRONT_LEGS:
            for kind, value in FOLDED.items():
                pose[f"{leg}_{kind}"] = value
        targets = np.array([pose[j] for j in C.LEG_JOINTS])
        for j, value in zip(C.LEG_JOINTS, targets):
            d.qpos[m.jnt_qposadr[m.joint(j).id]] = value
        d.ctrl[: C.NUM_LEG_JOINTS] = targets
        mujoco.mj_forward(m, d)

        joints = [m.joint(f"RF_{kind}") for kind in C.LEG_JOINT_KINDS]
        self.leg_dof = np.array([j.dofadr[0] for j in joints])
        self.leg_qadr = np.array([m.jnt_qposadr[j.id] for j in joints])
        self.leg_range = np.array([j.range for j in joints])
        self.leg_ctrl = np.array([C.ACTUATED_JOINTS.index(f"RF_{kind}") for kind in C.LEG_JOINT_KINDS])
        self.wheel_ctrl = C.ACTUATED_JOINTS.index("RF_WHEEL_joint")
        self.wheel = m.body("RF_WHEEL").id
        self.door_body = m.body("door").id
        self.lever = m.geom("handle_lever").id
        self.collision_bodies = {m.body(b).id for b in C.COLLISION_BODIES}
        self.q_target = d.qpos[self.leg_qadr].copy()
        self.integral = np.zeros(3)
        self._kin = mujoco.MjData(m)
        self._rng = np.random.default_rng(0)
        self.result = Result()
        self.frames: list[np.ndarray] = []
        self.renderer = mujoco.Renderer(m, 368, 480) if render else None
        self.cameras = []
        for azimuth, elevation, distance, lookat in ((52, -27, 2.8, (0.9, -0.1, 0.8)),
                                                     (90, -10, 0.6, (1.36, 0.25, 1.0))):
            cam = mujoco.MjvCamera()
            cam.azimuth, cam.elevation, cam.distance, cam.lookat[:] = azimuth, elevation, distance, lookat
            self.cameras.append(cam)

    # ---------------------------------------------------------------- kinematics
    def hook_point(self, data=None) -> np.ndarray:
        data = self.d if data is None else data
        return data.xpos[self.wheel] + data.xmat[self.wheel].reshape(3, 3) @ BEND

    def _solve(self, q: np.ndarray, target: np.ndarray, iterations: int) -> tuple[np.ndarray, float]:
        kin, m = self._kin, self.m
        err = np.zeros(3)
        for _ in range(iterations):
            kin.qpos[self.leg_qadr] = q
            mujoco.mj_kinematics(m, kin)
            mujoco.mj_comPos(m, kin)
            p = self.hook_point(kin)
            err = target - p
            if np.linalg.norm(err) < 1e-4:
                break
            jac = np.zeros((3, m.nv))
            mujoco.mj_jac(m, kin, jac, None, p, self.wheel)
            J = jac[:, self.leg_dof]
            dq = J.T @ np.linalg.solve(J @ J.T + 2e-3 * np.eye(3), err)
            q = np.clip(q + np.clip(dq, -0.2, 0.2), self.leg_range[:, 0], self.leg_range[:, 1])
        return q, float(np.linalg.norm(err))

    def inverse_kinematics(self, target: np.ndarray) -> np.ndarray:
        """Leg joints that put the hook's bend at `target` at the current wheel angle; restarts near the
        current targets when the solve stalls at a joint limit, preferring solutions close to them."""
        self._kin.qpos[:] = self.d.qpos
        best = self._solve(self.q_target.copy(), target, 20)

        def cost(sol):
            return sol[1] + 0.02 * np.linalg.norm(sol[0] - self.q_target)

        for _ in range(12):
            if best[1] < 5e-3:
                break
            start = np.clip(self.q_target + self._rng.normal(0.0, 0.6, 3), self.leg_range[:, 0], self.leg_range[:, 1])
            candidate = self._solve(start, target, 40)
            if cost(candidate) < cost(best):
                best = candidate
        return best[0]

    # ---------------------------------------------------------------- control
    def _control(self, target: np.ndarray, radial: np.ndarray) -> None:
        d = self.d
        self.integral = np.clip(self.integral + 0.08 * (target - self.hook_point()), -0.06, 0.06)
        q = self.inverse_kinematics(target + self.integral)
        self.q_target += np.clip(q - self.q_target, -0.06, 0.06)  # rad per policy step
        d.ctrl[self.leg_ctrl] = self.q_target
        # Turn the wheel (velocity target) until the hook's radial bar points along `radial`.
        R = d.xmat[self.wheel].reshape(3, 3)
        axle, bar = R[:, 1], R[:, 2]
        want = radial - axle * (axle @ radial)
        want /= np.linalg.norm(want)
        angle = np.arctan2(axle @ np.cross(bar, want), bar @ want)
        d.ctrl[self.wheel_ctrl] = np.clip(8.0 * angle, -10.0, 10.0)

    def _physics(self) -> None:
        d, m, res = self.d, self.m, self.result
        for _ in range(self.substeps):
            mujoco.mj_step(m, d)
            if d.eq_active[self.latch] and d.qpos[self.handle_q] > self.unlock_threshold:
                d.eq_active[self.latch] = 0
                res.unlocked_at = round(float(d.time), 2)
            for i in range(d.ncon):
                c = d.contact[i]
                for g, other in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                    body = int(m.geom_bodyid[g])
                    if body in self.collision_bodies:
                        key = (m.body(body).name, m.geom(other).name)
                        res.collisions[key] = res.collisions.get(key, 0) + 1
        res.max_hinge = max(res.max_hinge, float(d.qpos[self.hinge_q]))

    def phase(self, name: str, seconds: float, target_fn, radial_fn, base_fn=None) -> None:
        self.integral[:] = 0.0  # each phase starts from the IK's own targets
        for k in range(int(round(seconds / POLICY_DT))):
            if base_fn is not None:
                base_fn()
            self._control(target_fn(), radial_fn())
            self._physics()
            if self.renderer is not None and k % 3 == 0:
                views = []
                for cam in self.cameras:
                    self.renderer.update_scene(self.d, cam)
                    views.append(self.renderer.render())
                self.frames.append(np.concatenate(views, axis=1))
        self.result.hinge = float(self.d.qpos[self.hinge_q])
        self.result.phases.append((name, round(float(self.d.time), 2), round(self.result.hinge, 3),
                                   round(float(self.d.qpos[self.handle_q]), 3)))

    # ---------------------------------------------------------------- the script
    def door_frame(self) -> np.ndarray:
        return self.d.xmat[self.door_body].reshape(3, 3)

    def behind_lever(self, towards_robot: float = 0.0) -> np.ndarray:
        """The hook target in the gap behind the lever, moved `towards_robot` along the door normal."""
        return self.d.geom_xpos[self.lever] + self.door_frame() @ np.array(
            [BEHIND_LEVER - towards_robot, HOOK_SIDE, -BELOW_LEVER])

    def _base_for(self, angle: float) -> np.ndarray:
        """Where the base stands when the door is at `angle`: the lever ahead-right of it, facing it."""
        hinge = self.d.xpos[self.door_body][:2]
        c, s = np.cos(angle), np.sin(angle)
        lever = hinge + np.array([[c, -s], [s, c]]) @ self._lever_in_door
        forward, right = np.array([c, s]), np.array([s, -c])
        return lever - BASE_OFFSET[0] * forward - BASE_OFFSET[1] * right + self._base_bias

    def _drive(self, lead: float = ANGLE_LEAD) -> None:
        """Move the weld's mocap body one policy step along the arc, turning it to face the lever."""
        d = self.d
        angle = float(d.qpos[self.hinge_q])
        step = self._base_for(angle + lead) - d.mocap_pos[0, :2]
        max_step = BASE_SPEED * POLICY_DT
        if np.linalg.norm(step) > max_step:
            step *= max_step / np.linalg.norm(step)
        d.mocap_pos[0, :2] += step
        yaw = 2.0 * np.arctan2(d.mocap_quat[0, 3], d.mocap_quat[0, 0])
        yaw += np.clip(angle + 0.5 * lead - yaw, -2.5 * max_step, 2.5 * max_step)
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]), BIPED_QUAT)
        d.mocap_quat[0] = quat

    def run(self) -> Result:
        d = self.d
        lever = d.geom_xpos[self.lever].copy()
        hinge = d.xpos[self.door_body][:2].copy()
        self._lever_in_door = self.door_frame()[:2, :2].T @ (lever[:2] - hinge)
        self._base_bias = np.zeros(2)
        self._base_bias = d.mocap_pos[0, :2] - self._base_for(0.0)
        forward = np.array([np.cos(HOOK_PITCH), 0.0, np.sin(HOOK_PITCH)])

        def fixed(p):
            return lambda: np.asarray(p, dtype=float)

        def radial():
            return forward

        x, y, z = lever[0], lever[1] + HOOK_SIDE, lever[2]
        self.phase("settle", 0.5, fixed(self.hook_point()), radial)
        self.phase("above lever", 1.5, fixed([x + 0.01, y, z + 0.05]), radial)
        self.phase("press handle", 2.0, fixed([x + 0.01, y, z - 0.08]), radial)
        self.phase("back off", 0.8, fixed([x - 0.07, y, z + 0.04]), radial)
        self.phase("below lever", 0.8, fixed([x - 0.07, y, z - 0.09]), radial)
        self.phase("under the gap", 0.8, fixed([x + BEHIND_LEVER, y, z - 0.09]), radial)
        self.phase("up behind lever", 0.8, fixed([x + BEHIND_LEVER, y, z - BELOW_LEVER]), radial)

        def along_door():
            return self.door_frame() @ forward

        pull_base = None if self.hold_base else self._drive
        hold_base = None if self.hold_base else (lambda: self._drive(0.0))
        for second in range(7):  # the integral restarts every second: a slipped hook does not wind it up
            self.phase(f"pull {second + 1} s", 1.0, lambda: self.behind_lever(PULL_LEAD), along_door, pull_base)
        for second in range(3):
            self.phase(f"hold {second + 1} s", 1.0, lambda: self.behind_lever(PULL_LEAD), along_door, hold_base)
        return self.result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--video", help="write the probe's video (wide view | close-up of the hook) here")
    parser.add_argument("--trials", type=int, default=0, help="also run this many Table 3 door draws")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hold-base", action="store_true", help="keep the base where the pull starts (in front "
                        "of the door) instead of driving it round the hinge")
    args = parser.parse_args()
    if args.trials < 0:
        parser.error(f"--trials must be >= 0, got {args.trials}")
    if args.video:
        os.environ.setdefault("MUJOCO_GL", "egl")
    probe = PullProbe(DoorParams(), render=bool(args.video), hold_base=args.hold_base)
    result = probe.run()
    for name, t, hinge, handle in result.phases:
        print(f"{name:16s} t={t:5.2f} s  hinge {hinge:6.3f} rad  handle {handle:6.3f} rad")
    print(f"Table 3 means: unlocked at {result.unlocked_at} s, hinge {result.hinge:.3f} rad at the end "
          f"(max {result.max_hinge:.3f}), terminating contacts {result.collisions or 'none'}: "
          f"{'success' if result.success else 'failure'}")
    if args.video:
        import imageio
        imageio.mimsave(args.video, probe.frames, fps=int(round(1 / (3 * POLICY_DT))), macro_block_size=8)
        print(f"video: {args.video}")
    if args.trials:
        rand = load_task_config("pull_door")["env"]["randomization"]
        rng = np.random.default_rng(args.seed)
        wins = 0
        for trial in range(args.trials):
            door = DoorParams.draw(rng, rand)
            res = PullProbe(door, hold_base=args.hold_base).run()
            wins += res.success
            print(f"trial {trial}: {door} -> hinge {res.hinge:.3f}, contacts {res.collisions or 'none'}")
        print(f"{wins}/{args.trials} Table 3 draws opened and held (seed {args.seed})")
    return 0 if result.success else 1


if __name__ == "__main__":
    sys.exit(main())
