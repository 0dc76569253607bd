"""The physics seam: what the env asks of a vectorised simulation of one MjModel.

Task code, rewards, observations and terminations never import a physics backend; the env holds a
`Simulation` (the protocol below) made by `make_simulation` from the YAML's `env.sim.backend`.

    batch   mujoco.batch.Batch, simulations on a CPU thread pool; arrays are numpy views (the default) or
            torch tensors sharing their memory (`env.sim.namespace: torch`)
    warp    MuJoCo Warp (curiosity_rl/envs/sim/warp.py) on the env's device (a GPU, or Warp's cpu device);
            arrays are `wp.to_torch` tensors (namespace torch; numpy views on the cpu device only); needs
            the `gpu` extra, `pip install -e ".[gpu]"`, and is imported only when chosen

The arrays' namespace is what the env's step path computes in (envs/xp.py).
"""

from __future__ import annotations

from typing import Protocol

import mujoco
import numpy as np

from curiosity_rl.envs.sim.batch import BatchSimulation


def _warp_simulation(model: mujoco.MjModel, num_envs: int, sim_cfg: dict, device="cpu") -> Simulation:
    """Import the warp backend only when it is chosen: mujoco_warp and warp-lang are optional."""
    try:
        from curiosity_rl.envs.sim.warp import WarpSimulation
    except ImportError as err:
        raise ImportError(f'sim.backend "warp" needs mujoco-warp and warp-lang: pip install -e ".[gpu]" ({err})'
                          ) from err
    return WarpSimulation(model, num_envs, sim_cfg, device)


# Backend name -> factory(model, num_envs, sim_cfg, device).
BACKENDS = {"batch": BatchSimulation, "warp": _warp_simulation}


class Simulation(Protocol):
    """num_envs simulations of `model`, stepped together.

    Arrays handed out by `bind` and `expand` are live: writing them changes the simulations, and they show
    each step's result without being fetched again.
    """

    backend: str
    model: mujoco.MjModel
    num_envs: int
    namespace: str         # "numpy" | "torch": what `bind` and `expand` hand out (env.sim.namespace)
    device: object         # torch device of those arrays ("cpu" for numpy)
    float_dtype: type      # numpy float dtype of the simulation (float64 batch, float32 warp)

    def bind(self, field: str) -> np.ndarray:
        """(num_envs, ...) view of an mjData field, e.g. "qpos", "xpos", "sensordata"; env ids passed to the
        methods below may be arrays of either namespace."""

    def expand(self, field: str) -> np.ndarray:
        """(num_envs, ...) per-env copy of an mjModel field, e.g. "geom_friction"; call `apply_model` on the
        envs whose values were written before they are stepped."""

    def apply_model(self, ids: np.ndarray) -> None:
        """Recompute the derived model constants (masses, inertias) of envs whose model fields were edited."""

    def step(self, nstep: int = 1) -> np.ndarray:
        """Advance every env `nstep` physics steps; returns the ids of envs whose simulation failed (in the
        arrays' namespace)."""

    def reset(self, ids: np.ndarray) -> None:
        """Reset the envs' state to the model's defaults (no forward pass)."""

    def forward(self, ids: np.ndarray | None = None, positions_only: bool = False) -> None:
        """Recompute derived quantities of the envs' current state: kinematics, contacts and position-stage
        sensors with `positions_only`, everything (mj_forward) otherwise."""

    def env_model_and_data(self, env_id: int, model: mujoco.MjModel | None = None,
                           data: mujoco.MjData | None = None) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """A copy of one env's model and state (into `model` / `data` when given), for drawing and probes."""


def make_simulation(model: mujoco.MjModel, num_envs: int, sim_cfg: dict, device="cpu") -> Simulation:
    """The `env.sim.backend` simulation of `model` with `num_envs` envs; `device` (the env's torch device) is
    where a GPU backend runs (batch always runs on the CPU)."""
    backend = sim_cfg["backend"]
    if backend not in BACKENDS:
        raise ValueError(f"sim.backend must be one of {sorted(BACKENDS)}, got {backend!r}")
    return BACKENDS[backend](model, num_envs, sim_cfg, device)


__all__ = ["BACKENDS", "Simulation", "make_simulation", "BatchSimulation"]
