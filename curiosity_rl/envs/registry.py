"""Task registry and the `make` factory."""

from __future__ import annotations

import torch

from curiosity_rl.config import load_task_config, strict_merge
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.package_env import PackageEnv

# Task name -> (env class, experiment YAML in experiments/).
REGISTRY: dict[str, tuple[type[LocoManipEnv], str]] = {
    "push_door": (DoorEnv, "push_door"),
    "pull_door": (DoorEnv, "pull_door"),
    "package": (PackageEnv, "package"),
}


def make(task: str, num_envs: int | None = None, *, seed: int | None = None, cfg: dict | None = None,
         device: str | torch.device = "cpu", overrides: list[str] = (), **env_overrides) -> LocoManipEnv:
    """Build a task's vectorised env.

    Args:
        task: a key of REGISTRY.
        num_envs: number of parallel envs (default: the YAML's env.num_envs).
        seed: seed of all randomness (default: the YAML's env.seed).
        cfg: an already resolved config to use instead of the task's YAML.
        device: torch device of the returned tensors.
        overrides: dotted "env.x.y=value" overrides.
        **env_overrides: nested dicts merged strictly into the `env` section, e.g. noise={"enabled": False}.

    Raises:
        ValueError: for an unknown task, listing the known ones; ConfigError for unknown config keys.
    """
    if task not in REGISTRY:
        raise ValueError(f"unknown task {task!r}; known tasks: {sorted(REGISTRY)}")
    env_class, yaml_name = REGISTRY[task]
    cfg = load_task_config(yaml_name, overrides=list(overrides)) if cfg is None else cfg
    recorded = cfg["env"]["task"].get("name")
    if recorded and recorded != task:
        raise ValueError(f"make({task!r}): the config is the {recorded!r} task's (env.task.name)")
    extra = dict(env_overrides)
    if num_envs is not None:
        extra["num_envs"] = int(num_envs)
    if seed is not None:
        extra["seed"] = int(seed)
    if extra:
        cfg = strict_merge(cfg, {"env": extra}, "make() keyword arguments")
    return env_class(cfg, device=device)
