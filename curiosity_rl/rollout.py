"""Load a trained run for rollouts (play.py, evaluate.py): its config, a checkpoint, the policy and RND.

A run directory is what `python -m curiosity_rl.train` leaves: `config.yaml` (the resolved config) and
`model_<iteration>.pt` checkpoints. The env is rebuilt from that config, so a rollout sees the training
randomisation unless the caller overrides it.
"""

from __future__ import annotations

import contextlib
import copy
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import torch
import yaml
from tensordict import TensorDict

from curiosity_rl.config import apply_overrides, drop_moved_keys, fill_legacy_values, load_task_config, strict_merge
from curiosity_rl.envs import REGISTRY, make
from curiosity_rl.envs.base_env import LocoManipEnv
from curiosity_rl.run_dir import CONFIG_FILE, check_checkpoint_readable, checkpoints, latest_checkpoint, runner_cfg


class RunError(ValueError):
    """A run directory or checkpoint that cannot be used, with what was expected."""


def task_of(cfg: dict) -> str:
    """The REGISTRY task name of a resolved config: `env.task.name`, which every task file sets (runs saved
    before the key existed are recognised by their task kind and door direction)."""
    task = cfg["env"]["task"]
    name = task.get("name") or ("package" if task["kind"] == "package" else f"{task['door']['opens']}_door")
    if name not in REGISTRY:
        raise RunError(f"config describes task {name!r}, which is not one of {sorted(REGISTRY)}")
    return name


def load_run_config(run_dir: str | Path) -> dict:
    """The resolved config a training run saved, on top of the task's current defaults (so that a run from
    before a config key existed still loads; every key it saved wins). A run saved while common.yaml held
    every task's settings loses those of other tasks (config.drop_moved_keys)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise RunError(f"run directory {run_dir} does not exist (expected a directory made by "
                       f"`python -m curiosity_rl.train`, e.g. runs/push_door/curiosity_cw100_seed1)")
    path = run_dir / CONFIG_FILE
    if not path.is_file():
        raise RunError(f"{run_dir} is not a training run: it has no {CONFIG_FILE}")
    saved = yaml.safe_load(path.read_text())
    defaults = load_task_config(REGISTRY[task_of(saved)].config)
    drop_moved_keys(saved, defaults, str(path))  # another task's settings, saved before the task registry
    fill_legacy_values(saved)
    return strict_merge(defaults, saved, str(path))


def find_checkpoint(run_dir: str | Path, checkpoint: str | None = None) -> Path:
    """`checkpoint` (a file name in the run or a path), or the run's latest `model_<it>.pt`."""
    run_dir = Path(run_dir)
    if checkpoint is None:
        path = latest_checkpoint(run_dir)
        if path is None:
            raise RunError(f"{run_dir} holds no checkpoint (model_<iteration>.pt); train it longer or pass "
                           f"--random-policy")
        return path
    path = Path(checkpoint)
    path = path if path.is_file() else run_dir / checkpoint
    if not path.is_file():
        found = [p.name for _, p in checkpoints(run_dir)]
        raise RunError(f"checkpoint {checkpoint!r} not found in {run_dir}; its checkpoints: {found or 'none'}")
    return path


def rollout_config(cfg: dict, num_envs: int, seed: int | None, overrides: list[str] = ()) -> dict:
    """A run's config for a rollout with `num_envs` envs, another seed, and dotted overrides."""
    cfg = copy.deepcopy(cfg)
    cfg["env"]["num_envs"] = int(num_envs)
    if seed is not None:
        cfg["env"]["seed"] = int(seed)
    return apply_overrides(cfg, list(overrides)) if overrides else cfg


@dataclass
class Policy:
    """A callable obs -> actions, and the run's RND module when it has one (for the intrinsic reward)."""

    act: Callable[[TensorDict], torch.Tensor]
    rnd: object | None = None
    checkpoint: Path | None = None

    def __call__(self, obs: TensorDict) -> torch.Tensor:
        with torch.inference_mode():
            return self.act(obs)

    def intrinsic_reward(self, obs: TensorDict) -> torch.Tensor | None:
        """RND's weighted intrinsic reward per env (state normaliser frozen), or None without RND."""
        if self.rnd is None:
            return None
        with torch.inference_mode():
            return self.rnd.get_intrinsic_reward(obs)


def load_policy(env: LocoManipEnv, cfg: dict, checkpoint: Path, stochastic: bool = False) -> Policy:
    """The checkpoint's policy on the CPU: the actor's mean action, or with `stochastic` an action sampled
    from its Gaussian as in training (what the training curves' success rates measure)."""
    from rsl_rl.runners import OnPolicyRunner

    train_cfg = runner_cfg(cfg)
    train_cfg.pop("logger")
    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the networks
        runner = OnPolicyRunner(env, train_cfg, log_dir=None, device="cpu")
    check_checkpoint_readable(checkpoint)
    try:
        runner.load(str(checkpoint), map_location="cpu")
    except (RuntimeError, KeyError) as err:
        raise RunError(f"{checkpoint} does not match the run's config (network sizes, RND): {err}") from err
    rnd = runner.alg.rnd
    if rnd is not None:
        rnd.eval()
    actor = runner.get_inference_policy("cpu")
    if stochastic:
        torch.manual_seed(int(cfg["env"]["seed"]))  # the rollout's seed fixes the sampled actions too
    act = (lambda obs: actor(obs, stochastic_output=True)) if stochastic else actor
    return Policy(act, rnd, checkpoint)


def random_policy(num_envs: int, num_actions: int, seed: int = 0, std: float = 1.0) -> Policy:
    """Actions drawn from N(0, std^2): what an untrained PPO policy (init_noise_std 1) samples."""
    generator = torch.Generator().manual_seed(int(seed))
    return Policy(lambda obs: std * torch.randn(num_envs, num_actions, generator=generator))


def open_rollout(run: str | Path | None, task: str | None, num_envs: int, seed: int | None,
                 checkpoint: str | None = None, random: bool = False, overrides: list[str] = (),
                 stochastic: bool = False) -> tuple[LocoManipEnv, Policy, dict]:
    """Env, policy and config of a rollout: from a run directory, or from a task's YAML with a random policy.
    `stochastic` samples the trained policy's actions as in training instead of taking their mean."""
    if run is None:
        if task is None:
            raise RunError("give --run <run dir>, or --task with --random-policy")
        if not random:
            raise RunError("without --run there is no trained policy: add --random-policy, or give --run")
        base = load_task_config(REGISTRY[task][1]) if task in REGISTRY else None
        if base is None:
            raise RunError(f"unknown task {task!r}; known tasks: {sorted(REGISTRY)}")
    else:
        base = load_run_config(run)
        if task is not None and task != task_of(base):
            raise RunError(f"--task {task} disagrees with the run, which trained {task_of(base)}")
        task = task_of(base)
    cfg = rollout_config(base, num_envs, seed, overrides)
    ckpt = None if random else find_checkpoint(run, checkpoint)
    env = make(task, cfg=cfg)
    if random:
        policy = random_policy(env.num_envs, env.num_actions, seed=cfg["env"]["seed"])
    else:
        policy = load_policy(env, cfg, ckpt, stochastic=stochastic)
    return env, policy, cfg
