"""Compose a task's MjModel: its scene MJCF (which includes the robot's), the robot-side edits (hooks,
self-contact sensors, contact excludes) and the physics settings of the YAML. The task's own edits of its
scene (the door's hinge direction, say) come as `edit`, from the task's env class (`LocoManipEnv.compile_model`)."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C

_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


def add_hooks(spec: mujoco.MjSpec) -> None:
    """Add the hooks (C.HOOK_SEGMENTS) to the front wheels: the pull door's accessory (paper 4.1, footnote 2)."""
    for leg in C.FRONT_LEGS:
        side = 1.0 if leg.startswith("L") else -1.0
        wheel = spec.body(f"{leg}_WHEEL")
        for name, (start, end, mass) in zip(C.hook_geoms(leg), C.HOOK_SEGMENTS):
            wheel.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[C.HOOK_RADIUS, 0, 0],
                fromto=[start[0], side * start[1], start[2], end[0], side * end[1], end[2]],
                mass=mass,
                contype=1,
                conaffinity=1,
                friction=[0.75, 0.005, 0.0001],
                rgba=[0.2, 0.5, 0.9, 1.0],
            )


def _add_self_contact_sensors(spec: mujoco.MjSpec) -> None:
    """Per terminating body, a sensor counting its contacts with the robot's own bodies (the subtree of the
    base): with the MJCF's any-partner sensors this separates self-collision from contact with the world."""
    for body in C.COLLISION_BODIES:
        spec.add_sensor(name=C.self_contact_sensor(body), type=mujoco.mjtSensor.mjSENS_CONTACT,
                        objtype=mujoco.mjtObj.mjOBJ_BODY, objname=body,
                        reftype=mujoco.mjtObj.mjOBJ_XBODY, refname=C.BASE_BODY, intprm=[1, 0, 1])


def _exclude_unreachable_pairs(spec: mujoco.MjSpec) -> None:
    """Exclude the robot body pairs that no joint configuration brings into contact, so that MuJoCo's
    collision phases never test them (benchmarks/contact_pairs.py found them)."""
    for body1, body2 in C.UNREACHABLE_BODY_PAIRS:
        spec.add_exclude(bodyname1=body1, bodyname2=body2)


BIPED_QUAT = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])  # base x-axis up (biped pose)


def weld_base_to_mocap(spec: mujoco.MjSpec, pos, quat=BIPED_QUAT, name: str = "anchor") -> None:
    """Hold the robot's base by a weld to a mocap body at `pos`/`quat` (the scripted probes carry the base
    this way, so that legs, hooks and objects can be tested apart from balancing)."""
    spec.worldbody.add_body(name=name, mocap=True, pos=list(pos), quat=list(quat))
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1=C.BASE_BODY, name2=name,
                      objtype=mujoco.mjtObj.mjOBJ_BODY, solref=[0.02, 1.0],
                      data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0])


def build_model(scene_xml: str | Path, *, sim: dict | None = None, self_contact_sensors: bool = False,
                edit: Callable[[mujoco.MjSpec], None] | None = None) -> mujoco.MjModel:
    """Compile a scene with the robot.

    Args:
        scene_xml: the scene MJCF, which includes the robot MJCF (a task's `scene_xml`).
        sim: the YAML's `sim` section: timestep, solver, iterations, ls_iterations, tolerance,
            ccd_iterations, cone, impratio, contact_excludes; None keeps the MJCF's options.
        self_contact_sensors: add a sensor per terminating body counting its contacts with the robot itself
            (needed only when the collision scope is narrowed).
        edit: a function of the MjSpec run before compiling: the task's scene edits, a probe's additions.

    Returns:
        The compiled model with the robot attached at the world origin.
    """
    scene_xml = Path(scene_xml)
    if not scene_xml.is_file():
        scenes = sorted(p.name for p in C.SCENES_DIR.glob("*.xml"))
        raise ValueError(f"scene MJCF {scene_xml} not found; the scenes in {C.SCENES_DIR}: {scenes}")
    # The scene MJCF includes the robot MJCF, so robot names stay unprefixed.
    spec = mujoco.MjSpec.from_file(str(scene_xml))
    if self_contact_sensors:
        _add_self_contact_sensors(spec)
    if sim and sim["contact_excludes"]:
        _exclude_unreachable_pairs(spec)
    if edit is not None:
        edit(spec)
    model = spec.compile()
    if sim:
        apply_sim_options(model, sim)
    return model


def apply_sim_options(model: mujoco.MjModel, sim: dict) -> None:
    """Write the YAML's solver settings into the model's options."""
    model.opt.timestep = float(sim["timestep"])
    model.opt.iterations = int(sim["iterations"])
    model.opt.ls_iterations = int(sim["ls_iterations"])
    model.opt.tolerance = float(sim["tolerance"])
    model.opt.ccd_iterations = int(sim["ccd_iterations"])
    model.opt.impratio = float(sim["impratio"])
    for key, table in (("solver", _SOLVERS), ("cone", _CONES)):
        if sim[key] not in table:
            raise ValueError(f"sim.{key} must be one of {sorted(table)}, got {sim[key]!r}")
    model.opt.solver = _SOLVERS[sim["solver"]]
    model.opt.cone = _CONES[sim["cone"]]
    # A diverged simulation must stay visible to the env, which resets it and counts it, rather than being
    # silently reset to the model's defaults by mj_step.
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
