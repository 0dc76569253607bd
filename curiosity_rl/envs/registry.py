"""Task registry and the `make` factory.

A task is an env class (its module holds the task's scene edits, observation, reward and randomisation terms,
OOD sweeps and the paper's results) and an experiment YAML (its settings, extending common.yaml). Everything
else finds a task through this registry by the name that its YAML records as `env.task.name`: train, play,
evaluate, report and plots keep no per-task tables (docs/env.md "Adding a task").
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import torch

from curiosity_rl.config import load_task_config, strict_merge
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.examples.reach_target import ReachTargetEnv
from curiosity_rl.envs.ood import Sweep
from curiosity_rl.envs.package_env import PackageEnv


class Task(NamedTuple):
    env_class: type[LocoManipEnv]
    config: str  # the experiment YAML, relative to experiments/ and without ".yaml"


REGISTRY: dict[str, Task] = {
    "push_door": Task(DoorEnv, "push_door"),
    "pull_door": Task(DoorEnv, "pull_door"),
    "package": Task(PackageEnv, "package"),
    "reach_target": Task(ReachTargetEnv, "examples/reach_target"),
}


def task_entry(task: str) -> Task:
    """The registry entry of a task name.

    Raises:
        ValueError: for an unknown task, listing the known ones.
    """
    if task not in REGISTRY:
        raise ValueError(f"unknown task {task!r}; known tasks: {sorted(REGISTRY)}")
    return REGISTRY[task]


def load_config(task: str, overlays: list = (), overrides: list[str] = ()) -> dict:
    """The resolved config of a registered task: its YAML, then overlay files, then dotted overrides."""
    return load_task_config(task_entry(task).config, overlays=list(overlays), overrides=list(overrides))


def task_model(task: str, overrides: list[str] = (), edit=None) -> mujoco.MjModel:
    """A task's compiled model as its env builds it (for probes and tests that need no env); `edit` (a
    function of the MjSpec) adds to the scene."""
    return task_entry(task).env_class.compile_model(load_config(task, overrides=overrides)["env"], edit=edit)


def task_reward_columns(task: str | None = None) -> tuple[str, ...]:
    """The metrics.csv columns (`Episode_Reward/<term>`) of the task-group reward terms (the sparse task
    reward) of a task, or of every task."""
    classes = [task_entry(task).env_class] if task is not None else [entry.env_class for entry in REGISTRY.values()]
    return tuple(dict.fromkeys(f"Episode_Reward/{name}" for cls in classes
                               for name, term in cls.reward_terms.items() if term.group == "task"))


def ood_sweeps(task: str) -> dict[str, Sweep]:
    """The out-of-distribution sweeps a task accepts (evaluate.py --ood)."""
    return task_entry(task).env_class.ood_sweeps


def tasks_accepting(sweep: str) -> list[str]:
    """The tasks whose env accepts an OOD sweep, by name."""
    return sorted(task for task in REGISTRY if sweep in ood_sweeps(task))


def paper_result(task: str, family: str) -> str:
    """What the paper reports for a task under a reward formulation family (curiosity, dense, sparse); "" for
    a task the paper does not have, registered or not."""
    entry = REGISTRY.get(task)
    return entry.env_class.paper_results.get(task, {}).get(family, "") if entry else ""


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
    env_class = task_entry(task).env_class
    cfg = load_config(task, overrides=overrides) if cfg is None else cfg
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
