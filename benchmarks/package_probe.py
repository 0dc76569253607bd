"""Physical feasibility of the package task: a scripted, not learned, motion of both front
legs squeezes the package between the front wheels, lifts it off the table, carries it and drops it in the bin.

    python benchmarks/package_probe.py                       # Table 3 means; prints phase by phase
    python benchmarks/package_probe.py --video docs/results/package_probe.mp4
    python benchmarks/package_probe.py --trials 20 --seed 0  # friction, package mass, placements from Table 3
    python benchmarks/package_probe.py --trace 0.1          # the grip's state every 0.1 s
    python benchmarks/package_probe.py --old-package --trials 20 --seed 0   # the earlier, narrower package model
    python benchmarks/package_probe.py --package-size 0.1 0.15 0.1 --impratio 10   # what-ifs

The model is the package task's (same MJCF, actuators, gains, torque limits, joint limits and physics settings
as training), with Table 3 applied as PackageEnv applies it: one friction coefficient for every geom, the
package mass, the package's offset on the table and the bin's offset (the last two have zero range in
training, A.3.3). The what-if flags change the model for an experiment only: the package's half-sizes, the
solver's impratio, and `--old-package`, the earlier package model (a 0.3 m wide package, half-sizes
0.1 0.15 0.1, with margin 0.01 and gap 0.01 on it and on the table top; `--package-size` still sets the size).
What is scripted:
- The base is held upright (biped pose) by a weld to a mocap body, 5 mm above standing height so that the hind
  wheels do not drag. The mocap body drives along its heading and turns in place, at <= 0.25 m/s and
  <= 0.6 rad/s with 0.5 s ramps, as a wheeled biped can: 0.3 m forward to the table (hind hips 4 cm from its
  edge), back 0.3 m with the package, a right turn, along the table's side to the bin's line, a left turn,
  forward until the hind wheels are 2 cm from the bin's front wall. Balancing and driving are the policy's
  job; this probe asks whether legs, wheels, package, table and bin allow the grab at all.
- The grip is planned on the kinematics: the lowest wheel-centre height at which the front shanks clear the
  package (a shank ends 45 mm inboard of its wheel's centre, so it sticks 55 mm past the wheel's inner face),
  with the centroid of the rim's contact points level with the package's centre along the heading. The
  wheels come down 6 cm outside that grip, close on the package, squeeze, lift it 6 cm, move it 5 cm away
  from the base's belly, carry it, reach 4 cm further over the bin and open.
- Each front leg's joint targets come from damped-least-squares inverse kinematics of its wheel centre, plus
  the leg's gravity torque over kp, minus a velocity lead (damping), rate-limited, with a task-space integral
  forward and up. The squeeze is an HAA offset inwards on top of the IK at the contact (the HAA axes are
  vertical in the biped pose; kp * offset is the HAA torque). The wheels' velocity targets hold their
  angles. Every target goes through the same PD actuators as the policy's, at the policy rate 0.02 s.
Success: the package ends in the bin as PackageEnv's `package_in_bin` defines it (horizontal offset from the
bin site < the bin's inner half-size, height above the site in (0, bin_height)) and no contact of a
terminating body (constants.COLLISION_BODIES: base, hips, thighs, shanks) with anything happened on the way.
Also reported: the policy steps on which the package touched neither table nor front wheel away from the bin,
the env's `package_unsupported` termination (A.1). On the trained model (package.xml: a 0.46 m
wide package, no margins) the script delivers the package at the means; on `--old-package` the grab fails (the
shanks leave the rims only the package's top edges, and the margins make it rest 2 cm above the table):
docs/results/package.md, section 2.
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
from curiosity_rl.envs.package_env import PackageEnv
from curiosity_rl.envs.scene import BIPED_QUAT, build_model, weld_base_to_mocap

BASE_HEIGHT = 1.065  # m; the hind wheels touch the floor at 1.06
START_XY = (0.55, 0.0)  # m, base at the start, facing +x (the table's near edge is at x = 0.95)
APPROACH = 0.30  # m driven to the table: the hind hip capsules (r 0.06) then stand 4 cm clear of its edge
RAISED = np.array([0.30, 0.26, 1.20])  # wheel centre in the heading frame (forward, |left|, height) when free
OPEN_SIDE = 0.26  # m, |lateral| of the free wheel centres (HAA = 0 puts them at 0.259)
OPEN_MARGIN = 0.06  # m the open wheel centres stand outside the grip's: the shanks pass clear of the package
SHANK_CLEARANCE = 0.02  # m, shank to package surface at the planned grip (the old package's margin was 0.01)
GRIP_SEARCH = (0.03, 0.08)  # m, wheel-centre heights searched: from the package's centre + 0.03 to its top + 0.08
SQUEEZE = 0.2  # rad of HAA inwards past the contact: kp * 0.2 = 16 N m on each HAA
LIFT = 0.06  # m the package is lifted off the table
LIFT_TIME = 2.5  # s
CARRY_FORWARD = 0.05  # m the lifted package moves away from the base's belly (6 cm behind it at the grip)
CARRY_REACH = 0.04  # m the wheels move further forward over the bin before letting go
DRIVE_SPEED = 0.25  # m/s of the base, <= 0.3 as asked of a wheeled biped
TURN_RATE = 0.6  # rad/s of the base
RAMP = 0.5  # s to reach full speed and to stop
POLICY_DT = 0.02  # s, the policy rate the targets are sent at
DAMPING = 0.05  # s: targets lead against the joint velocity, kp * 0.05 = 4 N m s/rad on top of kd = 2
HIND_WHEEL_TO_BIN = 0.02  # m left between the hind wheels and the bin's front wall
OLD_PACKAGE_SIZE = (0.1, 0.15, 0.1)  # m, the earlier package model's half-sizes
OLD_MARGIN = 0.01  # m, margin and gap of table_top and package_geom in the earlier model


@dataclass
class PackageParams:
    """Table 3's randomised quantities of the package task (experiments/common.yaml `randomization`)."""
    friction: float = 0.75
    package_mass: float = 1.375
    package_xy: tuple = (0.0, 0.0)  # m, offset of the package on the table
    bin_xy: tuple = (0.0, 0.0)  # m, offset of the bin

    @classmethod
    def draw(cls, rng: np.random.Generator, rand: dict) -> "PackageParams":
        def u(key, size=None):
            mean, width = rand[key]
            return rng.uniform(mean - width / 2, mean + width / 2, size)
        return cls(float(u("friction")), float(u("package_mass")),
                   tuple(float(v) for v in u("package_xy", 2).round(4)),
                   tuple(float(v) for v in u("bin_xy", 2).round(4)))


@dataclass
class WhatIf:
    """Model changes for an experiment; the defaults are the trained model."""
    package_size: tuple | None = None  # half-sizes (x, y, z), m; None keeps the model's (package.xml: 0.1, 0.23, 0.1)
    impratio: float | None = None  # None keeps sim.impratio (1.0)
    old_package: bool = False  # the earlier model: OLD_PACKAGE_SIZE, OLD_MARGIN as margin and gap of table top, package


@dataclass
class Grip:
    """A planned grip in the heading frame: wheel centre (forward, |left|, height), where the rim touches."""
    wheel: np.ndarray
    contact: np.ndarray
    shank_distance: float  # m, shank to package surface (geometric; contacts count below the geoms' margins)
    above_top: float  # m, wheel centre above the package's top face


@dataclass
class Result:
    grip: Grip | None = None
    in_bin: bool = False
    package_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))  # package - bin site, at the end
    lifted: float = 0.0  # m, highest the package rose above its rest on the table
    squeeze: float = 0.0  # N, the smaller wheel's normal force on the package at the end of the squeeze
    unsupported_steps: int = 0  # policy steps unsupported and not near the bin (the env would terminate)
    collisions: dict = field(default_factory=dict)
    phases: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.in_bin and not self.collisions


class PackageProbe:
    def __init__(self, params: PackageParams = PackageParams(), render: bool = False, what_if: WhatIf = WhatIf()):
        cfg = load_task_config("package")["env"]
        pcfg = cfg["task"]["package"]
        self.bin_height, self.near_bin_margin = float(pcfg["bin_height"]), float(pcfg["near_bin_margin"])
        m = self.m = build_model(PackageEnv.scene_xml, sim=cfg["sim"], edit=lambda spec: self._edit(spec, what_if))
        if what_if.impratio is not None:
            m.opt.impratio = what_if.impratio
        configure_actuators(m, cfg["control"]["actuator"],
                            MotorParams.from_config(cfg["control"], C.NUM_LEG_JOINTS, len(C.WHEEL_JOINTS)),
                            C.NUM_LEG_JOINTS)
        d = self.d = mujoco.MjData(m)
        self.substeps = int(round(POLICY_DT / m.opt.timestep))
        self._randomize(params)
        self._pose_robot(cfg["control"]["default_joint_pos"])

        self.legs = [Leg(m, name, float(cfg["control"]["leg_kp"])) for name in C.FRONT_LEGS]
        self.wheel_qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in C.FRONT_WHEEL_JOINTS])
        self.wheel_ctrl = np.array([C.ACTUATED_JOINTS.index(j) for j in C.FRONT_WHEEL_JOINTS])
        self.wheel_hold = d.qpos[self.wheel_qadr].copy()
        self.package_geom = m.geom("package_geom").id
        self.package_half = np.array(m.geom_size[self.package_geom])
        self.package_qadr = m.jnt_qposadr[m.joint(C.PACKAGE_FREE_JOINT).id]
        self.bin_site = m.site(C.BIN_SITE).id
        floor, wall = m.geom("bin_floor"), m.geom("bin_wall_front")
        self.bin_inner_half = float(floor.size[0] - 2 * wall.size[0])  # as PackageEnv computes it
        self.bin_front_wall = wall.id
        sensor = {m.sensor(i).name: m.sensor_adr[i] for i in range(m.nsensor)}
        self.support_adr = [sensor[C.PACKAGE_TABLE_SENSOR]] + [sensor[s] for s in C.PACKAGE_WHEEL_SENSORS]
        self.collision_bodies = {m.body(b).id for b in C.COLLISION_BODIES}
        self.yaw = 0.0
        self._local, self._squeeze = RAISED.copy(), 0.0  # the wheel targets and squeeze being sent
        self.package_rest_z = float(self.package_pos()[2])  # re-read once the package has settled
        self._kin = mujoco.MjData(m)
        self.result = Result()
        self.trace_every = 0  # policy steps between trace lines (0: no trace)
        self._steps = 0
        self.frames: list[np.ndarray] = []
        self.renderer = mujoco.Renderer(m, 320, 400) if render else None
        self.cameras = []
        for azimuth, elevation, distance, lookat in ((225, -25, 3.0, (0.9, -0.4, 0.6)),
                                                     (90, -15, 1.2, (1.1, 0.0, 0.85))):
            cam = mujoco.MjvCamera()
            cam.azimuth, cam.elevation, cam.distance, cam.lookat[:] = azimuth, elevation, distance, lookat
            self.cameras.append(cam)

    # ---------------------------------------------------------------- set-up
    @staticmethod
    def _edit(spec: mujoco.MjSpec, what_if: WhatIf) -> None:
        """The weld to a mocap body that carries the base, and the what-ifs."""
        weld_base_to_mocap(spec, [*START_XY, BASE_HEIGHT])
        if what_if.old_package:
            for name in ("table_top", "package_geom"):
                spec.geom(name).margin, spec.geom(name).gap = OLD_MARGIN, OLD_MARGIN
        size = what_if.package_size or (OLD_PACKAGE_SIZE if what_if.old_package else None)
        if size is not None:  # the sites stay on the side faces, the package on the table top
            half = list(size)
            spec.geom("package_geom").size = half
            spec.site(C.PACKAGE_LEFT_SITE).pos = [0.0, half[1], 0.0]
            spec.site(C.PACKAGE_RIGHT_SITE).pos = [0.0, -half[1], 0.0]
            top = spec.geom("table_top")
            surface = spec.body(C.TABLE_BODY).pos[2] + top.pos[2] + top.size[2]
            package = spec.body(C.PACKAGE_BODY)
            package.pos = [package.pos[0], package.pos[1], surface + half[2]]

    def _randomize(self, params: PackageParams) -> None:
        """Table 3 as PackageEnv applies it (base_env._reset_envs, package_env._task_*)."""
        m, d = self.m, self.d
        m.geom_friction[:, 0] = params.friction  # one coefficient for every geom, as the env draws it
        package, bin_body = m.body(C.PACKAGE_BODY).id, m.body(C.BIN_BODY).id
        m.body_mass[package] = params.package_mass
        table_top = m.geom("table_top")
        table_centre = np.array(m.body(C.TABLE_BODY).pos[:2]) + np.array(table_top.pos[:2])
        lo, hi = table_centre - table_top.size[:2], table_centre + table_top.size[:2]
        qadr = m.jnt_qposadr[m.joint(C.PACKAGE_FREE_JOINT).id]
        d.qpos[qadr: qadr + 2] = np.clip(m.qpos0[qadr: qadr + 2] + np.asarray(params.package_xy), lo, hi)
        bin_xy = m.body_pos[bin_body, :2] + np.asarray(params.bin_xy)
        side = np.sign(m.body_pos[bin_body, 1] - table_centre[1])
        limit = table_centre[1] + side * (table_top.size[1] + m.geom("bin_floor").size[1])
        bin_xy[1] = side * max(side * bin_xy[1], side * limit)
        m.body_pos[bin_body, :2] = bin_xy
        mujoco.mj_setConst(m, d)

    def _pose_robot(self, default_joint_pos: dict) -> None:
        m, d = self.m, self.d
        base_q = m.jnt_qposadr[m.joint(C.BASE_FREE_JOINT).id]
        d.qpos[base_q: base_q + 3], d.qpos[base_q + 3: base_q + 7] = [*START_XY, BASE_HEIGHT], BIPED_QUAT
        targets = np.array([default_joint_pos[j] for j in C.LEG_JOINTS])
        for j, value in zip(C.LEG_JOINTS, targets):
            d.qpos[m.jnt_qposadr[m.joint(j).id]] = value
        d.ctrl[: C.NUM_LEG_JOINTS] = targets
        mujoco.mj_forward(m, d)

    # ---------------------------------------------------------------- frames and task state
    def heading(self) -> np.ndarray:
        """(2, 2) columns: the base's forward and left directions on the floor."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        return np.array([[c, -s], [s, c]])

    def to_world(self, local: np.ndarray) -> np.ndarray:
        """A point (forward, left, height) of the heading frame, in world coordinates."""
        xy = self.d.mocap_pos[0, :2] + self.heading() @ local[:2]
        return np.array([xy[0], xy[1], local[2]])

    def to_heading(self, point: np.ndarray) -> np.ndarray:
        xy = self.heading().T @ (point[:2] - self.d.mocap_pos[0, :2])
        return np.array([xy[0], xy[1], point[2]])

    def package_pos(self) -> np.ndarray:
        return self.d.qpos[self.package_qadr: self.package_qadr + 3].copy()

    def package_pitch(self) -> float:
        """deg, the package's rotation about its y axis (positive: front down)."""
        return float(np.degrees(2.0 * np.arcsin(np.clip(self.d.qpos[self.package_qadr + 5], -1.0, 1.0))))

    def bin_offset(self) -> np.ndarray:
        return self.package_pos() - self.d.site_xpos[self.bin_site]

    def package_in_bin(self) -> bool:
        """PackageEnv._task_state's `package_in_bin`."""
        offset = self.bin_offset()
        return bool(np.abs(offset[:2]).max() < self.bin_inner_half and 0 < offset[2] < self.bin_height)

    def package_near_bin(self) -> bool:
        return bool(np.abs(self.bin_offset()[:2]).max() < self.bin_inner_half + self.near_bin_margin)

    def package_supported(self) -> bool:
        return bool((self.d.sensordata[self.support_adr] > 0).any())

    def trace_line(self) -> str:
        """One line of the trace: package height and pitch; per front wheel the normal force on the package,
        the mean height of its contact points in the package's frame and their normals' largest downward
        tilt; table support; terminating contacts so far."""
        m, d = self.m, self.d
        rotation = d.xmat[m.body(C.PACKAGE_BODY).id].reshape(3, 3)
        parts, f = [], np.zeros(6)
        for leg in self.legs:
            force, heights, tilt = 0.0, [], 0.0
            for i in range(d.ncon):
                c = d.contact[i]
                if {c.geom1, c.geom2} == {self.package_geom, leg.wheel_geom}:
                    mujoco.mj_contactForce(m, d, i, f)
                    force += f[0]
                    heights.append((rotation.T @ (c.pos - self.package_pos()))[2])
                    tilt = max(tilt, float(np.degrees(np.arcsin(abs(c.frame[2])))))
            parts.append(f"{force:5.1f} N at z {np.mean(heights):+.3f} tilt {tilt:4.1f} deg" if heights
                         else f"{'no contact':31s}")
        return (f"  t {d.time:5.2f}  height {self.package_pos()[2] - self.package_rest_z:+.3f} m  pitch "
                f"{self.package_pitch():+6.1f} deg  LF {parts[0]} | RF {parts[1]}  table "
                f"{'yes' if d.sensordata[self.support_adr[0]] > 0 else 'no '}  contacts "
                f"{sum(self.result.collisions.values())}")

    def wheel_forces(self) -> np.ndarray:
        """(2,) N, normal force of the LF and RF wheels on the package."""
        m, d = self.m, self.d
        forces, f = np.zeros(2), np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            for k, leg in enumerate(self.legs):
                if {c.geom1, c.geom2} == {self.package_geom, leg.wheel_geom}:
                    mujoco.mj_contactForce(m, d, i, f)
                    forces[k] += f[0]
        return forces

    # ---------------------------------------------------------------- grip planning (kinematics only)
    def plan_grip(self) -> Grip:
        """The lowest wheel-centre height with both shanks SHANK_CLEARANCE clear of the package, the rims
        touching its side faces level with its centre along the heading."""
        package = self.to_heading(self.package_pos())
        top = package[2] + self.package_half[2]
        for height in np.arange(package[2] + GRIP_SEARCH[0], top + GRIP_SEARCH[1], 0.005):
            wheel, contact = self._touching(np.array([package[0] - 0.07, 0.0, height]), package[0])
            shank = self._shank_distance(wheel)
            if shank >= SHANK_CLEARANCE:
                return Grip(wheel, contact, shank, float(height - top))
        raise RuntimeError("no wheel height lets the shanks clear the package")

    def _pose_legs(self, local: np.ndarray) -> None:
        """Put both legs of the kinematics copy at the IK solution for wheel centres `local` (mirrored)."""
        kin = self._kin
        for leg, target in zip(self.legs, self.wheel_targets(local)):
            kin.qpos[leg.qadr] = leg.solve(kin, kin.qpos[leg.qadr].copy(), target, 60)[0]
        mujoco.mj_kinematics(self.m, kin)

    def _touching(self, wheel: np.ndarray, package_forward: float) -> tuple[np.ndarray, np.ndarray]:
        """Wheel centre at `wheel`'s height whose rim just touches the package's left face, moved along the
        heading until the centroid of the touching points is level with the package's centre."""
        kin, m = self._kin, self.m
        kin.qpos[:], kin.mocap_pos[:], kin.mocap_quat[:] = self.d.qpos, self.d.mocap_pos, self.d.mocap_quat
        contact = np.zeros(3)
        for _ in range(4):
            inside, outside = 0.05, OPEN_SIDE + 0.1
            for _ in range(14):  # bisection on the lateral: the rim's distance to the face falls inwards
                wheel[1] = 0.5 * (inside + outside)
                self._pose_legs(wheel)
                gap = mujoco.mj_geomDistance(m, kin, self.legs[0].wheel_geom, self.package_geom, 0.2, None)
                inside, outside = (wheel[1], outside) if gap < 0.0 else (inside, wheel[1])
            wheel[1] = 0.5 * (inside + outside)
            contact = self._touching_points(wheel)
            wheel[0] += package_forward - contact[0]
        return wheel.copy(), contact

    def _touching_points(self, wheel: np.ndarray) -> np.ndarray:
        """Centroid (heading frame) of the contacts MuJoCo finds between the left wheel and the package with the
        wheel 3 mm further in: one point on a rim, a patch of them on a face parallel to the wheel's."""
        kin, m = self._kin, self.m
        self._pose_legs(wheel - [0.0, 0.003, 0.0])
        mujoco.mj_fwdPosition(m, kin)
        pair = {self.legs[0].wheel_geom, self.package_geom}
        points = [kin.contact[i].pos.copy() for i in range(kin.ncon)
                  if {kin.contact[i].geom1, kin.contact[i].geom2} == pair]
        return self.to_heading(np.mean(points, axis=0))

    def _shank_distance(self, wheel: np.ndarray) -> float:
        self._pose_legs(wheel)
        return min(mujoco.mj_geomDistance(self.m, self._kin, leg.shank_geom, self.package_geom, 0.2, None)
                   for leg in self.legs)

    # ---------------------------------------------------------------- base motion
    def _set_base(self, xy: np.ndarray, yaw: float) -> None:
        self.yaw = yaw
        self.d.mocap_pos[0, :2] = xy
        quat = np.zeros(4)
        mujoco.mju_mulQuat(quat, np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]), BIPED_QUAT)
        self.d.mocap_quat[0] = quat

    @staticmethod
    def _profile(total: float, top_speed: float) -> np.ndarray:
        """Cumulative fraction of `total` per policy step of a trapezoidal speed profile with RAMP-long ramps."""
        cruise = max(abs(total) / top_speed - RAMP, 0.0)
        speed = min(top_speed, abs(total) / RAMP)
        t = np.arange(1, int(np.ceil((2 * RAMP + cruise) / POLICY_DT)) + 1) * POLICY_DT
        v = speed * np.clip(np.minimum(t, 2 * RAMP + cruise - t) / RAMP, 0.0, 1.0)
        s = np.cumsum(v) * POLICY_DT
        return np.append(s / s[-1], 1.0)

    def drive(self, distance: float):
        """Steps of the base along its heading (negative: backwards): (steps, advance function)."""
        start, forward = self.d.mocap_pos[0, :2].copy(), self.heading()[:, 0]
        fractions = self._profile(distance, DRIVE_SPEED)
        return len(fractions), lambda k: self._set_base(start + fractions[k] * distance * forward, self.yaw)

    def turn(self, angle: float):
        """Steps of the base turning in place by `angle` (positive: left)."""
        start, xy = self.yaw, self.d.mocap_pos[0, :2].copy()
        fractions = self._profile(angle, TURN_RATE)
        return len(fractions), lambda k: self._set_base(xy, start + fractions[k] * angle)

    def _to_bin_line(self) -> float:
        """Distance to drive along heading -y that puts the base level with the bin."""
        return float(self.d.mocap_pos[0, 1] - self.d.site_xpos[self.bin_site][1])

    def _to_bin_wall(self) -> float:
        """Distance to drive along heading +x that stops the hind wheels short of the bin's front wall."""
        wall = self.d.geom_xpos[self.bin_front_wall][0] - self.m.geom_size[self.bin_front_wall][0]
        return float(wall - HIND_WHEEL_TO_BIN - C.WHEEL_RADIUS - self.d.mocap_pos[0, 0])

    # ---------------------------------------------------------------- control
    def wheel_targets(self, local: np.ndarray) -> list[np.ndarray]:
        """World targets of the LF and RF wheel centres, mirrored from one (forward, |left|, height)."""
        return [self.to_world(np.array([local[0], side * local[1], local[2]])) for side in (1.0, -1.0)]

    def _control(self, local: np.ndarray, squeeze: float) -> None:
        d = self.d
        kin = self._kin
        kin.qpos[:], kin.mocap_pos[:], kin.mocap_quat[:] = d.qpos, d.mocap_pos, d.mocap_quat
        for leg, target in zip(self.legs, self.wheel_targets(local)):
            d.ctrl[leg.ctrl] = leg.track(d, kin, target, self.heading(), squeeze)
        # The wheels' velocity targets hold their angles: a free wheel would let the package roll down.
        d.ctrl[self.wheel_ctrl] = np.clip(-8.0 * (d.qpos[self.wheel_qadr] - self.wheel_hold), -10.0, 10.0)

    def _physics(self) -> None:
        d, m, res = self.d, self.m, self.result
        for _ in range(self.substeps):
            mujoco.mj_step(m, d)
            for i in range(d.ncon):
                c = d.contact[i]
                for g, other in ((c.geom1, c.geom2), (c.geom2, c.geom1)):
                    body = int(m.geom_bodyid[g])
                    if body in self.collision_bodies:
                        key = (m.body(body).name, m.geom(other).name)
                        res.collisions[key] = res.collisions.get(key, 0) + 1
        if not self.package_supported() and not self.package_near_bin():
            res.unsupported_steps += 1
        res.lifted = max(res.lifted, float(self.package_pos()[2] - self.package_rest_z))
        self._steps += 1
        if self.trace_every and self._steps % self.trace_every == 0:
            print(self.trace_line())

    def _frame(self) -> None:
        """Two views side by side: the scene from behind the bin, and the package seen from the base's right
        (the second camera follows the package and turns with the base)."""
        views = []
        side = self.cameras[1]
        side.lookat[:] = self.package_pos() + [0.0, 0.0, 0.03]
        side.azimuth = 90.0 + np.degrees(self.yaw)
        for cam in self.cameras:
            self.renderer.update_scene(self.d, cam)
            views.append(self.renderer.render())
        self.frames.append(np.concatenate(views, axis=1))

    def phase(self, name: str, local, seconds: float | None = None, motion=None, squeeze: float = 0.0,
              blend: float = 0.7) -> None:
        """Run one phase: the wheel targets (heading frame) and the HAA squeeze move from the last phase's to
        `local` and `squeeze` along a smoothstep over the first `blend` of the phase; `motion` (a drive or a
        turn) moves the base, and then sets the phase's length."""
        steps = int(round(seconds / POLICY_DT)) if motion is None else motion[0]
        start, start_squeeze = self._local.copy(), self._squeeze
        local = np.asarray(local, dtype=float)
        for leg in self.legs:
            leg.integral[:] = 0.0  # each phase starts from the IK's own targets
        for k in range(steps):
            s = min((k + 1) / max(blend * steps, 1.0), 1.0)
            s = s * s * (3.0 - 2.0 * s)
            self._local, self._squeeze = start + s * (local - start), start_squeeze + s * (squeeze - start_squeeze)
            if motion is not None:
                motion[1](k)
            self._control(self._local, self._squeeze)
            self._physics()
            if self.renderer is not None and k % 3 == 0:
                self._frame()
        self.result.phases.append(dict(
            name=name, t=round(float(self.d.time), 2), package=self.package_pos().round(3),
            height=round(float(self.package_pos()[2] - self.package_rest_z), 3), pitch=round(self.package_pitch(), 1),
            wheel_forces=self.wheel_forces().round(1), supported=self.package_supported(), in_bin=self.package_in_bin(),
            contacts=sum(self.result.collisions.values())))

    # ---------------------------------------------------------------- the script
    def squeeze(self) -> Grip:
        """Settle, drive to the table, plan the grip, put the wheels beside the package, close and squeeze."""
        self.phase("settle", RAISED, 0.5)
        self.package_rest_z, self.result.lifted = float(self.package_pos()[2]), 0.0
        self.phase("drive to table", RAISED, motion=self.drive(APPROACH))
        grip = self.result.grip = self.plan_grip()
        self.open_side = grip.wheel[1] + OPEN_MARGIN
        self.phase("wheels beside", [grip.wheel[0], self.open_side, grip.wheel[2]], 1.5)
        self.phase("close", grip.wheel, 0.8)
        self.phase("squeeze", grip.wheel, 0.6, squeeze=SQUEEZE)
        self.result.squeeze = float(self.wheel_forces().min())
        return grip

    def lift(self, grip: Grip) -> np.ndarray:
        """Lift the package, then move it away from the base's belly; returns the carry targets."""
        lifted = grip.wheel + [0.0, 0.0, LIFT]
        self.phase("lift", lifted, LIFT_TIME, squeeze=SQUEEZE)
        carry = lifted + [CARRY_FORWARD, 0.0, 0.0]
        self.phase("hold forward", carry, 1.0, squeeze=SQUEEZE)
        return carry

    def run(self) -> Result:
        carry = self.lift(self.squeeze())
        self.phase("back off table", carry, motion=self.drive(-APPROACH), squeeze=SQUEEZE)
        self.phase("turn right", carry, motion=self.turn(-np.pi / 2), squeeze=SQUEEZE)
        self.phase("drive to bin line", carry, motion=self.drive(self._to_bin_line()), squeeze=SQUEEZE)
        self.phase("turn left", carry, motion=self.turn(np.pi / 2), squeeze=SQUEEZE)
        self.phase("drive to bin", carry, motion=self.drive(self._to_bin_wall()), squeeze=SQUEEZE)
        over_bin = carry + [CARRY_REACH, 0.0, 0.0]
        self.phase("reach over bin", over_bin, 1.0, squeeze=SQUEEZE)
        self.phase("release", [over_bin[0], self.open_side, over_bin[2]], 0.6)
        self.phase("fall", [over_bin[0], self.open_side, over_bin[2]], 1.4)
        self.result.in_bin = self.package_in_bin()
        self.result.package_offset = self.bin_offset()
        return self.result


class Leg:
    """One front leg: damped-least-squares IK of its wheel centre and the PD targets that follow it."""

    def __init__(self, m: mujoco.MjModel, name: str, kp: float):
        self.m, self.kp = m, kp
        joints = [m.joint(f"{name}_{kind}") for kind in C.LEG_JOINT_KINDS]
        self.dof = np.array([j.dofadr[0] for j in joints])
        self.qadr = np.array([m.jnt_qposadr[j.id] for j in joints])
        self.range = np.array([j.range for j in joints])
        self.ctrl = np.array([C.ACTUATED_JOINTS.index(f"{name}_{kind}") for kind in C.LEG_JOINT_KINDS])
        self.wheel = m.body(f"{name}_WHEEL").id
        self.wheel_geom = m.geom(f"{name}_WHEEL_geom").id
        self.shank_geom = m.geom(f"{name}_SHANK_geom").id
        self.inward = -1.0 if name.startswith("L") else 1.0  # HAA sign that moves the wheel inwards
        self.q_target: np.ndarray | None = None
        self.q_ik: np.ndarray | None = None
        self.integral = np.zeros(3)
        self._torque = np.zeros(m.nv)

    def solve(self, kin: mujoco.MjData, q: np.ndarray, target: np.ndarray, iterations: int) -> tuple[np.ndarray, float]:
        """Joint angles that put the wheel centre at `target` (kin holds the rest of the robot's pose)."""
        err = np.zeros(3)
        jac = np.zeros((3, self.m.nv))
        for _ in range(iterations):
            kin.qpos[self.qadr] = q
            mujoco.mj_kinematics(self.m, kin)
            mujoco.mj_comPos(self.m, kin)
            err = target - kin.xpos[self.wheel]
            if np.linalg.norm(err) < 1e-4:
                break
            mujoco.mj_jac(self.m, kin, jac, None, kin.xpos[self.wheel], self.wheel)
            J = jac[:, self.dof]
            dq = J.T @ np.linalg.solve(J @ J.T + 1e-3 * np.eye(3), err)
            q = np.clip(q + np.clip(dq, -0.2, 0.2), self.range[:, 0], self.range[:, 1])
        return q, float(np.linalg.norm(err))

    def gravity_torque(self, kin: mujoco.MjData, q: np.ndarray) -> np.ndarray:
        """The torques that hold the leg still at q against gravity: the PD's target leads q by torque / kp."""
        kin.qpos[self.qadr] = q
        kin.qvel[:] = 0.0
        mujoco.mj_kinematics(self.m, kin)
        mujoco.mj_comPos(self.m, kin)
        mujoco.mj_rne(self.m, kin, 0, self._torque)
        return self._torque[self.dof]

    def track(self, d: mujoco.MjData, kin: mujoco.MjData, target: np.ndarray, heading: np.ndarray,
              squeeze: float) -> np.ndarray:
        """This policy step's joint targets: IK of `target` with a task-space integral forward and up (not
        sideways: the HAA axis is vertical, gravity does not load it), plus the gravity torque over kp, plus
        `squeeze` rad of HAA inwards, minus a velocity lead; rate-limited to 0.06 rad per step."""
        if self.q_target is None:
            self.q_target, self.q_ik = d.qpos[self.qadr].copy(), d.qpos[self.qadr].copy()
        error = target - d.xpos[self.wheel]
        forward = np.append(heading[:, 0], 0.0)
        along = forward * (forward @ error) + np.array([0.0, 0.0, error[2]])
        self.integral = np.clip(self.integral + 0.04 * along, -0.08, 0.08)
        self.q_ik = self.solve(kin, self.q_ik.copy(), target + self.integral, 20)[0]
        goal = self.q_ik + self.gravity_torque(kin, self.q_ik) / self.kp + np.array([self.inward * squeeze, 0.0, 0.0])
        goal = np.clip(goal, self.range[:, 0], self.range[:, 1]) - DAMPING * d.qvel[self.dof]
        self.q_target = self.q_target + np.clip(goal - self.q_target, -0.06, 0.06)
        return self.q_target


def print_result(result: Result, label: str) -> None:
    grip = result.grip
    print(f"grip: wheel centres at height {grip.wheel[2]:.3f} m (package top + {grip.above_top:.3f}), "
          f"{grip.wheel[0]:.3f} m ahead of the base, |lateral| {grip.wheel[1]:.3f} m; the rims touch the package at "
          f"height {grip.contact[2]:.3f} m; shank-package distance {grip.shank_distance:.3f} m")
    print(f"{'phase':18s} {'t (s)':>6s}  {'package x, y, z (m)':>22s} {'height':>7s} {'pitch':>6s} "
          f"{'wheel N (LF, RF)':>17s}  supported  in bin  contacts")
    for p in result.phases:
        x, y, z = p["package"]
        lf, rf = p["wheel_forces"]
        print(f"{p['name']:18s} {p['t']:6.2f}  ({x:6.3f}, {y:6.3f}, {z:6.3f}) {p['height']:7.3f} {p['pitch']:6.1f} "
              f"{lf:8.1f} {rf:8.1f}  {'yes' if p['supported'] else 'no ':9s}  {'yes' if p['in_bin'] else 'no ':6s}"
              f"  {p['contacts']}")
    off = result.package_offset
    print(f"{label}: squeeze {result.squeeze:.0f} N per wheel, package lifted at most {result.lifted:.3f} m, ends "
          f"{off.round(3)} m from the bin site, {result.unsupported_steps} steps unsupported away from the bin, "
          f"terminating contacts {result.collisions or 'none'}: {'success' if result.success else 'failure'}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--video", help="write the probe's video here (wide view | the package from the base's right)")
    parser.add_argument("--trials", type=int, default=0, help="also run this many Table 3 draws")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--package-size", type=float, nargs=3, metavar=("HX", "HY", "HZ"),
                        help="what-if: the package's half-sizes, m (package.xml: 0.1 0.23 0.1; with --old-package "
                             "this overrides its 0.1 0.15 0.1)")
    parser.add_argument("--impratio", type=float, help="what-if: the solver's impratio (sim.impratio: 1.0)")
    parser.add_argument("--old-package", action="store_true",
                        help="what-if: the earlier package model: package half-sizes 0.1 0.15 0.1, margin and gap "
                             "0.01 on table top and package (package.xml: 0.1 0.23 0.1, no margins)")
    parser.add_argument("--trace", type=float, default=0.0, help="print the grip's state every this many seconds")
    args = parser.parse_args()
    if args.video:
        os.environ.setdefault("MUJOCO_GL", "egl")
    what_if = WhatIf(tuple(args.package_size) if args.package_size else None, args.impratio, args.old_package)
    probe = PackageProbe(PackageParams(), render=bool(args.video), what_if=what_if)
    probe.trace_every = int(round(args.trace / POLICY_DT))
    result = probe.run()
    print_result(result, "Table 3 means")
    if args.video:
        import imageio
        imageio.mimsave(args.video, probe.frames, fps=int(round(1 / (3 * POLICY_DT))), macro_block_size=8)
        print(f"video: {args.video}")
    if args.trials:
        rand = load_task_config("package")["env"]["randomization"]
        rng = np.random.default_rng(args.seed)
        wins = clean = 0
        for trial in range(args.trials):
            params = PackageParams.draw(rng, rand)
            res = PackageProbe(params, what_if=what_if).run()
            wins += res.success
            clean += res.success and res.unsupported_steps == 0
            print(f"trial {trial}: friction {params.friction:.3f}, mass {params.package_mass:.3f} kg, package "
                  f"{params.package_xy}, bin {params.bin_xy} -> squeeze {res.squeeze:.0f} N, "
                  f"lifted {res.lifted:.3f} m, "
                  f"ends {res.package_offset.round(3)} from the bin site, unsupported {res.unsupported_steps}, "
                  f"contacts {res.collisions or 'none'}: {'success' if res.success else 'failure'}")
        print(f"{wins}/{args.trials} Table 3 draws in the bin without terminating contact, {clean} of them "
              f"also supported all the way (seed {args.seed})")
    return 0 if result.success else 1


if __name__ == "__main__":
    sys.exit(main())
