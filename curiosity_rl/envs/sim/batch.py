"""The CPU backend: `mujoco.batch.Batch` (MuJoCo 4.0), num_envs MjData of one MjModel on a thread pool."""

from __future__ import annotations

import mujoco
import mujoco.batch as mjb
import numpy as np


class BatchSimulation:
    backend = "batch"

    def __init__(self, model: mujoco.MjModel, num_envs: int, sim_cfg: dict):
        nthread = int(sim_cfg["nthread"])
        if nthread < 0:
            raise ValueError(f"sim.nthread must be >= 0 (0: all cores), got {nthread}")
        self.model, self.num_envs = model, int(num_envs)
        self._batch = mjb.Batch(model, self.num_envs, nthread=nthread)

    def bind(self, field: str) -> np.ndarray:
        return self._batch.bind(field)

    def expand(self, field: str) -> np.ndarray:
        return self._batch.expand(field)

    def apply_model(self, ids: np.ndarray) -> None:
        self._batch.set_const(ids)

    def step(self, nstep: int = 1) -> np.ndarray:
        try:
            self._batch.step(nstep=nstep)
        except mjb.SimulationError as err:  # the other envs were stepped; these keep their failed state
            return np.asarray(err.ids, dtype=int)
        return np.zeros(0, dtype=int)

    def reset(self, ids: np.ndarray) -> None:
        self._batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)

    def forward(self, ids: np.ndarray | None = None, positions_only: bool = False) -> None:
        stage = mujoco.mjtStage.mjSTAGE_POS if positions_only else mujoco.mjtStage.mjSTAGE_ACC
        self._batch.forward(ids, stage=stage)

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
