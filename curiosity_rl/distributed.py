"""Multi-GPU training with `torchrun`: what each process (rank) of one run does differently.

rsl_rl's OnPolicyRunner reads torchrun's WORLD_SIZE, RANK and LOCAL_RANK, joins an NCCL process group,
averages the gradients of all ranks and lets only rank 0 log and save. This module holds the rest:
    - each rank trains on `cuda:<LOCAL_RANK>` (the runner refuses any other device);
    - each rank seeds its envs and torch with `env.seed + RANK`, so that the ranks collect different
      experience (the same seed would make N identical copies of one rollout);
    - `env.sim.nthread: 0` (all cores) becomes the node's cores shared among its ranks;
    - only rank 0 touches the run directory (config, metrics, checkpoints, ONNX); the others read the
      checkpoint to resume from.
Without torchrun (WORLD_SIZE unset or 1) every function here is the identity.
"""

from __future__ import annotations

import dataclasses
import os


@dataclasses.dataclass(frozen=True)
class Rank:
    world_size: int = 1
    rank: int = 0
    local_rank: int = 0
    local_world_size: int = 1

    @property
    def distributed(self) -> bool:
        return self.world_size > 1

    @property
    def writes(self) -> bool:
        """Whether this process owns the run directory."""
        return self.rank == 0


def _int_var(environ, name: str, default: int) -> int:
    value = environ.get(name, str(default))
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"environment variable {name}={value!r} is not an integer (torchrun sets it)") from None


def current_rank(environ=None) -> Rank:
    """This process's place in a torchrun launch (torchrun's environment variables)."""
    environ = os.environ if environ is None else environ
    world = _int_var(environ, "WORLD_SIZE", 1)
    if world < 1:
        raise ValueError(f"WORLD_SIZE must be >= 1, got {world}")
    if world == 1:
        return Rank()
    rank, local = _int_var(environ, "RANK", 0), _int_var(environ, "LOCAL_RANK", 0)
    local_world = _int_var(environ, "LOCAL_WORLD_SIZE", world)
    if not (0 <= rank < world and 0 <= local < local_world <= world):
        raise ValueError(f"inconsistent torchrun variables: WORLD_SIZE={world} RANK={rank} LOCAL_RANK={local} "
                         f"LOCAL_WORLD_SIZE={local_world}")
    return Rank(world, rank, local, local_world)


def rank_device(device: str, rank: Rank, cuda_available: bool) -> str:
    """The torch device of PPO for this rank: `cuda:<LOCAL_RANK>` under torchrun."""
    if not rank.distributed:
        if str(device).startswith("cuda") and not cuda_available:
            raise ValueError(f"the run's device is {device!r} (--profile gpu or --device), but torch sees no GPU "
                             f"here (torch.cuda.is_available() is False): use --profile cpu or --device cpu")
        return device
    if not str(device).startswith("cuda"):
        raise ValueError(f"torchrun (WORLD_SIZE={rank.world_size}) trains one rank per GPU with rsl_rl's NCCL "
                         f"path, but the run's device is {device!r}: pass --profile gpu (run.device: cuda)")
    if not cuda_available:
        raise ValueError(f"torchrun (WORLD_SIZE={rank.world_size}) needs CUDA, and torch sees no GPU here "
                         f"(torch.cuda.is_available() is False)")
    return f"cuda:{rank.local_rank}"


def apply_to_config(cfg: dict, rank: Rank) -> dict:
    """This rank's config: its own seed, and its share of the node's cores for `env.sim.nthread: 0`."""
    if not rank.distributed:
        return cfg
    env = cfg["env"]
    env["seed"] = int(env["seed"]) + rank.rank
    if int(env["sim"]["nthread"]) == 0:
        env["sim"]["nthread"] = max(1, (os.cpu_count() or 1) // rank.local_world_size)
    return cfg
