"""Shared helpers: tiny envs (4 envs) and a scripted biped pose."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before anything imports mujoco: in-process rendering tests

import numpy as np
import pytest

from curiosity_rl.envs import make

BIPED_QUAT = np.array([np.cos(-np.pi / 4), 0.0, np.sin(-np.pi / 4), 0.0])  # base x-axis up
NUM_ENVS = 4


def place_biped(env, x: np.ndarray, y: float = 0.0) -> None:
    """Stand every env's robot on its hind wheels (base vertical, hind legs straight) at (x, y)."""
    q = env.qpos
    q[:, env.base_qadr: env.base_qadr + 3] = np.stack([x, np.full_like(x, y), np.zeros_like(x)], axis=1)
    q[:, env.base_qadr + 3: env.base_qadr + 7] = BIPED_QUAT
    joints = env.default_joint_pos.copy()
    for leg in ("LH", "RH"):
        joints[env_joint(env, f"{leg}_HFE")] = np.pi / 2
        joints[env_joint(env, f"{leg}_KFE")] = 0.0
    q[:, env.act_qadr] = joints
    env.qvel[:] = 0.0
    env.sim.forward()
    lowest = env.xpos[:, env.wheel_ids, 2].min(axis=1) - 0.1
    q[:, env.base_qadr + 2] -= lowest
    env.sim.forward()


def load_benchmark(name: str):
    """Import benchmarks/<name>.py (a script, not a package module) for its tests."""
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses resolve their annotations through sys.modules
    spec.loader.exec_module(module)
    return module


def env_joint(env, name: str) -> int:
    from curiosity_rl.envs.constants import ACTUATED_JOINTS

    return ACTUATED_JOINTS.index(name)


def quadruped_env(task: str, num_envs: int, **overrides):
    """An env whose robots all spawn on four wheels and whose zero action holds that stance, so that tests
    of mechanisms start from a quiet, known state (the defaults spawn half the robots standing)."""
    from curiosity_rl.config import load_task_config

    quadruped = load_task_config(task)["env"]["spawn"]["quadruped_joint_pos"]
    overrides.setdefault("spawn", {})["biped_fraction"] = 0.0
    overrides.setdefault("control", {})["default_joint_pos"] = quadruped
    return make(task, num_envs, **overrides)


@pytest.fixture
def door_env():
    return quadruped_env("push_door", NUM_ENVS, seed=0, noise={"enabled": False})


@pytest.fixture
def package_env():
    return quadruped_env("package", NUM_ENVS, seed=0, noise={"enabled": False})


def pytest_configure(config):
    config.addinivalue_line("markers", "ray: needs the optional Ray extra (pip install -e \".[ray]\")")
