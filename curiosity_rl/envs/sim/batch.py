"""The CPU backend: `mujoco.batch.Batch` (MuJoCo 4.0), num_envs MjData of one MjModel on a thread pool.

Its arrays are numpy views of the batch (`env.sim.namespace: numpy`, the default), or torch tensors sharing
their memory (`torch`: `torch.from_numpy`, zero-copy), which runs the env's torch path on the CPU: what the
warp backend runs on a GPU, checked here against the numpy path (tests/test_xp.py).
"""

from __future__ import annotations

import warnings

import mujoco
import mujoco.batch as mjb
import numpy as np
import torch

from curiosity_rl.envs.xp import host_ids, sim_namespace


class BatchSimulation:
    backend = "batch"
    float_dtype = np.float64

    def __init__(self, model: mujoco.MjModel, num_envs: int, sim_cfg: dict, device="cpu"):
        """`device` is not used: the batch runs on the CPU, and the env moves its outputs to its device."""
        nthread = int(sim_cfg["nthread"])
        if nthread < 0:
            raise ValueError(f"sim.nthread must be >= 0 (0: all cores), got {nthread}")
        self.namespace = sim_namespace(sim_cfg)
        self.device = "cpu"
        self.model, self.num_envs = model, int(num_envs)
        self._batch = mjb.Batch(model, self.num_envs, nthread=nthread)

    def _wrap(self, view: np.ndarray):
        if self.namespace != "torch":
            return view
        with warnings.catch_warnings():
            # MuJoCo's outputs (xpos, sensordata, ...) are read-only views; torch warns that it cannot mark a
            # tensor read-only. The env never writes them.
            warnings.filterwarnings("ignore", message="The given NumPy array is not writable")
            return torch.from_numpy(view)

    def _ids(self, ids):
        return None if ids is None else host_ids(ids)

    def bind(self, field: str):
        return self._wrap(self._batch.bind(field))

    def expand(self, field: str):
        return self._wrap(self._batch.expand(field))

    def apply_model(self, ids) -> None:
        self._batch.set_const(self._ids(ids))

    def step(self, nstep: int = 1):
        try:
            self._batch.step(nstep=nstep)
        except mjb.SimulationError as err:  # the other envs were stepped; these keep their failed state
            return self._wrap(np.asarray(err.ids, dtype=np.int64))
        return self._wrap(np.zeros(0, dtype=np.int64))

    def reset(self, ids) -> None:
        self._batch.reset(self._ids(ids), stage=mujoco.mjtStage.mjSTAGE_NONE)

    def forward(self, ids=None, positions_only: bool = False) -> None:
        stage = mujoco.mjtStage.mjSTAGE_POS if positions_only else mujoco.mjtStage.mjSTAGE_ACC
        self._batch.forward(self._ids(ids), stage=stage)

    def env_model_and_data(self, env_id: int, model: mujoco.MjModel | None = None,
                           data: mujoco.MjData | None = None) -> tuple[mujoco.MjModel, mujoco.MjData]:
        if model is None:
            model = self._batch.get_model(int(env_id))
        else:
            self._batch.get_model(int(env_id), model)
        if data is None:
            data = self._batch.get_data(int(env_id))
        else:
            self._batch.get_data(int(env_id), data)
        return model, data
