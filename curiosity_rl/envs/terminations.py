"""The robot's terminations (env.terminations), shared by every task: a low base, and collisions in a scope.

The paper's scope ends an episode on any contact of the 13 collision bodies (COLLISION_BODIES). A narrowed
scope (`collision_parts`, `self_collision`) tells world contacts from self-contacts; that needs the model's
self-contact sensors, which it carries only then (`scope_is_narrowed`). A task adds its own terminations
through the env's `_task_terminations` hook.
"""

from __future__ import annotations

import numpy as np

from curiosity_rl.envs import constants as C

MAX_ABS_QVEL = 1.0e3  # rad/s or m/s: far beyond anything physical here; larger means divergence


def scope_is_narrowed(ecfg: dict) -> bool:
    """Whether terminations or rewards need world and self contacts apart: only then does the model carry
    the self-contact sensors (13 sensors cost ~3% of env.step)."""
    tcfg = ecfg["terminations"]
    return (set(tcfg["collision_parts"]) != set(C.COLLISION_PARTS) or not tcfg["self_collision"]
            or float(ecfg["rewards"]["weights"]["part_contact"]) != 0.0)


def collision_scope(tcfg: dict) -> tuple[np.ndarray, bool]:
    """Which robot parts end an episode by touching the world ((13,) mask over COLLISION_BODIES), and
    whether self-collision does."""
    parts = list(tcfg["collision_parts"])
    unknown = sorted(set(parts) - set(C.COLLISION_PARTS))
    if unknown:
        raise ValueError(f"terminations.collision_parts: unknown parts {unknown}; "
                         f"accepted: {sorted(C.COLLISION_PARTS)}")
    bodies = {b for part in parts for b in C.COLLISION_PARTS[part]}
    return np.array([b in bodies for b in C.COLLISION_BODIES]), bool(tcfg["self_collision"])


def robot_terminations(state: dict, tcfg: dict, xp, terminating_parts, self_collision_terminates: bool) -> dict:
    """{name: (N,) flags} of the robot's terminations this step; `terminating_parts` None is the paper's
    scope (the model has no self-contact sensors), else the mask of collision_scope in the env's namespace."""
    terms = {"base_low": state["base_height"] < float(tcfg["base_height_min"])}
    if tcfg["collision"] and terminating_parts is None:  # the paper's scope: any contact
        terms["collision"] = xp.any(state["robot_contacts"], axis=1)
    elif tcfg["collision"]:
        collided = xp.any(state["world_contacts"] & terminating_parts, axis=1)
        if self_collision_terminates:
            collided |= xp.any(state["self_contacts"], axis=1)
        terms["collision"] = collided
    return terms


def diverged(qpos, qvel, xp):
    """(N,) envs whose simulation diverged: a non-finite position or a velocity beyond MAX_ABS_QVEL. MuJoCo's
    auto-reset is disabled (scene.py), so a diverged sim keeps its bad state until the env resets it."""
    return ~xp.all(xp.isfinite(qpos), axis=1) | ~xp.all(xp.abs(qvel) < MAX_ABS_QVEL, axis=1)
