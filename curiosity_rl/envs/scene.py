"""Compose a task's MjModel: scene MJCF + robot MJCF (+ hooks), with the physics settings of the YAML."""

from __future__ import annotations

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C

_SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG, "pgs": mujoco.mjtSolver.mjSOL_PGS}
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


def _add_hooks(spec: mujoco.MjSpec) -> None:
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


def _set_handle_standoff(spec: mujoco.MjSpec, standoff: float) -> None:
    """Place the lever `standoff` m off the door face; the shaft spans the distance (door.xml's layout:
    face at x = -DOOR_HALF_THICKNESS of the door frame, lever C.LEVER_OFFSET in front of the handle frame)."""
    if not 2 * C.LEVER_RADIUS <= standoff <= 0.2:
        raise ValueError(f"task.door.handle_standoff must lie in [{2 * C.LEVER_RADIUS}, 0.2] m, got {standoff}")
    handle = spec.body(C.DOOR_HANDLE_BODY)
    x = -(C.DOOR_HALF_THICKNESS + standoff - C.LEVER_OFFSET)
    handle.pos = [x, handle.pos[1], handle.pos[2]]
    spec.geom("handle_shaft").fromto = [standoff - C.LEVER_OFFSET, 0.0, 0.0, -C.LEVER_OFFSET, 0.0, 0.0]


BIPED_QUAT = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])  # base x-axis up (biped pose)


def weld_base_to_mocap(spec: mujoco.MjSpec, pos, quat=BIPED_QUAT, name: str = "anchor") -> None:
    """Hold the robot's base by a weld to a mocap body at `pos`/`quat` (the scripted probes carry the base
    this way, so that legs, hooks and objects can be tested apart from balancing)."""
    spec.worldbody.add_body(name=name, mocap=True, pos=list(pos), quat=list(quat))
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1=C.BASE_BODY, name2=name,
                      objtype=mujoco.mjtObj.mjOBJ_BODY, solref=[0.02, 1.0],
                      data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0])


def build_model(scene: str, *, hooks: bool = False, door_opens: str = "push", handle_standoff: float | None = None,
                sim: dict | None = None, self_contact_sensors: bool = False, edit=None) -> mujoco.MjModel:
    """Compile the model of one task.

    Args:
        scene: "door" or "package".
        hooks: add the hooks to the front wheels (pull door).
        door_opens: "push" (away from the robot) or "pull" (towards it); door scene only.
        handle_standoff: distance of the lever's axis from the door face, m; None keeps door.xml's.
        self_contact_sensors: add a sensor per terminating body counting its contacts with the robot itself
            (needed only when the collision scope is narrowed).
        sim: the YAML's `sim` section: timestep, solver, iterations, ls_iterations, tolerance,
            ccd_iterations, cone, impratio, contact_excludes.
        edit: a function of the MjSpec run before compiling, for probes that add to the scene (a weld).

    Returns:
        The compiled model with the robot attached at the world origin.
    """
    if scene not in C.SCENE_XML:
        raise ValueError(f"unknown scene {scene!r}; known scenes: {sorted(C.SCENE_XML)}")
    # The scene MJCF includes the robot MJCF, so robot names stay unprefixed.
    spec = mujoco.MjSpec.from_file(str(C.SCENE_XML[scene]))
    if hooks:
        _add_hooks(spec)
    if self_contact_sensors:
        _add_self_contact_sensors(spec)
    if sim and sim["contact_excludes"]:
        _exclude_unreachable_pairs(spec)
    if scene == "door":
        if door_opens not in ("push", "pull"):
            raise ValueError(f"door_opens must be 'push' or 'pull', got {door_opens!r}")
        if door_opens == "pull":
            # A positive hinge angle then swings the free edge towards the robot (-x).
            spec.joint(C.DOOR_HINGE).axis = [0.0, 0.0, 1.0]
        if handle_standoff is not None:
            _set_handle_standoff(spec, handle_standoff)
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
