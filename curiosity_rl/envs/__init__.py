"""Vectorised MuJoCo envs of the paper's tasks (push door, pull door, package) and of the example task;
`make(task)` builds one by its registry name (registry.py)."""

from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.package_env import PackageEnv
from curiosity_rl.envs.registry import REGISTRY, make

__all__ = ["LocoManipEnv", "DoorEnv", "PackageEnv", "REGISTRY", "make"]
