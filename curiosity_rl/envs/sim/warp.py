"""The MuJoCo Warp backend (`mujoco_warp`): num_envs worlds of one MjModel in one `mujoco_warp.Data`.

Arrays: `env.sim.namespace: numpy` hands out `wp.array.numpy()` views, zero-copy on Warp's "cpu" device only;
`torch` hands out `wp.to_torch` tensors, zero-copy on the CPU and on CUDA, and is what a CUDA device needs
(the env's step path then runs in torch on the GPU: envs/xp.py). Warp computes in float32 (its `float`).
On CUDA (written, not yet run on a GPU here): Warp keeps its own stream, and every call orders it after the
torch stream that wrote the inputs and before the torch reads of the results (`_ordered`); the substep loop
of `step` is captured once per substep count in a CUDA graph (`env.sim.cuda_graph`), captured again if a
Model array is replaced (`expand` after the first step). Not done yet: the overflow check without a host sync.

Differences from the batch backend, all documented in docs/env.md ("Physics backend"):
    - no per-world error reporting: `step` returns no failed ids; a diverged world shows as a non-finite or
      huge state, which the env's instability check catches (MuJoCo's auto-reset does not exist in Warp);
    - contacts and constraint rows live in preallocated buffers (`env.sim.nconmax`, `env.sim.njmax`); an
      overflow raises `WarpCapacityError` naming the key to raise;
    - Warp's kernels always run on every world: `forward(ids)` and `apply_model(ids)` compute all worlds and
      then put back the bound arrays of the other worlds, so that, as with the batch backend, those keep the
      values of their last step (their internal quantities are recomputed by the next step anyway).
"""

from __future__ import annotations

import contextlib

import mujoco
import mujoco_warp as mjw  # optional (setup.py's `gpu` extra): curiosity_rl.envs.sim imports this module lazily
import numpy as np
import torch
import warp as wp

from curiosity_rl.envs.xp import host_ids, sim_namespace, to_numpy

# Overflow bits of `Data.overflow` that mean a buffer was too small, and the YAML key that sizes it. The
# solver's ITERATIONS / LS_ITERATIONS bits are not errors (the batch backend does not report them either).
_CAPACITY_KEYS = {
    mjw.OverflowType.NEFC: "env.sim.njmax",
    mjw.OverflowType.NJMAX_NNZ: "env.sim.njmax",
    mjw.OverflowType.BROADPHASE: "env.sim.nconmax",
    mjw.OverflowType.NARROWPHASE: "env.sim.nconmax",
    mjw.OverflowType.CCD: "env.sim.nconmax",
}
_CAPACITY_MASK = int(sum(_CAPACITY_KEYS))

# Model fields that mujoco_warp.set_const writes from the (possibly per-world) mass, inertia and body pose
# fields: they are made per-world up front, or set_const would compute world 0's values into a shared row.
_SET_CONST_OUTPUTS = (
    "body_subtreemass", "dof_invweight0", "body_invweight0", "tendon_invweight0", "tendon_length0",
    "actuator_acc0", "eq_data", "cam_pos0", "cam_poscom0", "cam_mat0", "light_pos0", "light_poscom0",
    "light_dir0",
)


class WarpCapacityError(RuntimeError):
    """A contact or constraint buffer of mujoco_warp overflowed; the message names the YAML key to raise."""


class WarpSimulation:
    backend = "warp"
    float_dtype = np.float32

    def __init__(self, model: mujoco.MjModel, num_envs: int, sim_cfg: dict, device="cpu"):
        """The worlds live on Warp's device of the env's torch `device` ("cpu", "cuda", "cuda:1")."""
        self.model, self.num_envs = model, int(num_envs)
        self.nconmax, self.njmax = int(sim_cfg["nconmax"]), int(sim_cfg["njmax"])
        if self.nconmax < 1 or self.njmax < 1:
            raise ValueError(f"sim.nconmax and sim.njmax must be >= 1, got {self.nconmax}, {self.njmax}")
        self.namespace = sim_namespace(sim_cfg)
        self.wp_device = wp.get_device(str(device))
        if self.wp_device.is_cuda and self.namespace != "torch":
            raise ValueError(
                f"the warp backend on {self.wp_device} needs env.sim.namespace: torch (CUDA memory cannot be a numpy "
                "view); numpy views work on Warp's cpu device only (warp.set_device('cpu'))")
        self.torch_device = wp.device_to_torch(self.wp_device)
        self.device = self.torch_device  # of the arrays it hands out (the seam's `device`)
        self.use_graph = bool(sim_cfg.get("cuda_graph", True)) and self.wp_device.is_cuda
        self._graphs: dict[int, object] = {}  # substeps -> captured CUDA graph of the step loop
        # Warp never auto-resets (put_model refuses the flag); the env detects diverged states itself.
        self._mjm = model.__copy__()
        self._mjm.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        with wp.ScopedDevice(self.wp_device):
            self._m = mjw.put_model(self._mjm)
            for name in _SET_CONST_OUTPUTS:
                self._batch_model_field(name)
            self._d = mjw.put_data(self._mjm, mujoco.MjData(self._mjm), nworld=self.num_envs,
                                   nconmax=self.nconmax, njmax=self.njmax)
            self._reset_mask = wp.zeros(self.num_envs, dtype=bool)
        self._bound: dict[str, np.ndarray] = {}
        self._expanded: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ arrays
    def bind(self, field: str) -> np.ndarray:
        if field not in self._bound:
            array = getattr(self._d, field, None)
            if not isinstance(array, wp.array) or array.shape[:1] != (self.num_envs,):
                raise KeyError(f"warp backend: {field!r} is not a per-world mujoco_warp.Data array")
            self._bound[field] = self._view(array)
        return self._bound[field]

    def expand(self, field: str) -> np.ndarray:
        if field not in self._expanded:
            self._expanded[field] = self._view(self._batch_model_field(field))
        return self._expanded[field]

    def _view(self, array: "wp.array"):
        """A zero-copy view (checked: a copy would silently decouple the env from the simulation)."""
        if self.namespace == "torch":
            view = wp.to_torch(array)
            if array.size and view.data_ptr() != array.ptr:
                raise RuntimeError("warp backend: wp.to_torch did not return a view of the Warp array")
            return view
        view = array.numpy()
        if array.size and view.ctypes.data != array.ptr:
            raise RuntimeError("warp backend: array.numpy() did not return a view of the Warp array")
        return view

    def _empty_ids(self):
        ids = np.zeros(0, dtype=np.int64)
        return torch.from_numpy(ids).to(self.torch_device) if self.namespace == "torch" else ids

    def _batch_model_field(self, name: str) -> "wp.array":
        """Give a Model field (spec shape ("*", ...)) a leading dimension of num_envs, filled with its values."""
        array = getattr(self._m, name, None)
        if not isinstance(array, wp.array) or not getattr(array, "_is_batched", False):
            raise KeyError(f"warp backend: {name!r} is not a per-world (batchable) mujoco_warp.Model field")
        if array.shape[0] != self.num_envs:
            if array.shape[0] != 1:
                raise ValueError(f"warp backend: {name} already has {array.shape[0]} worlds")
            host = array.numpy()
            values = np.ascontiguousarray(np.broadcast_to(host, (self.num_envs,) + host.shape[1:]))
            array = wp.array(values, dtype=array.dtype, shape=(self.num_envs,) + array.shape[1:],
                             device=self.wp_device)
            array._is_batched = True
            setattr(self._m, name, array)
            self._graphs = {}  # captured graphs point at the replaced array
        return array

    # ------------------------------------------------------------------ simulation
    def apply_model(self, ids: np.ndarray) -> None:
        """mujoco_warp.set_const (mj_setConst) of every world: the worlds not in `ids` recompute the constants
        they already had; their bound arrays are put back (set_const's restore pass runs kinematics)."""
        self._on_worlds(ids, lambda: mjw.set_const(self._m, self._d))

    @contextlib.contextmanager
    def _ordered(self):
        """Run Warp work on its device; on CUDA order Warp's stream after the caller's torch stream (the env's
        writes) and the torch stream after Warp's (the env's reads)."""
        if not self.wp_device.is_cuda:
            with wp.ScopedDevice(self.wp_device):
                yield
            return
        caller = torch.cuda.current_stream(self.torch_device)
        warp_stream = wp.stream_to_torch(wp.get_stream(self.wp_device))
        warp_stream.wait_stream(caller)
        with wp.ScopedDevice(self.wp_device):
            yield
        caller.wait_stream(warp_stream)

    def _step_loop(self, nstep: int) -> None:
        for _ in range(nstep):
            mjw.step(self._m, self._d)

    def step(self, nstep: int = 1) -> np.ndarray:
        """Advance every world `nstep` steps. Warp has no per-world error reporting: the returned id array is
        always empty, and a diverged world keeps its (non-finite) state for the env's instability check.

        Raises:
            WarpCapacityError: a contact or constraint buffer overflowed (contacts or rows were dropped).
        """
        nstep = int(nstep)
        with self._ordered():
            if not self.use_graph:
                self._step_loop(nstep)
            elif nstep in self._graphs:
                wp.capture_launch(self._graphs[nstep])
            else:  # the capture records the launches without running them: launch it once now
                with wp.ScopedCapture() as capture:
                    self._step_loop(nstep)
                self._graphs[nstep] = capture.graph
                wp.capture_launch(capture.graph)
        self._check_overflow()
        return self._empty_ids()

    def reset(self, ids) -> None:
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[host_ids(ids)] = True
        with self._ordered():
            wp.copy(self._reset_mask, wp.array(mask, dtype=bool, device=self.wp_device))
            mjw.reset_data(self._m, self._d, reset=self._reset_mask)

    def forward(self, ids: np.ndarray | None = None, positions_only: bool = False) -> None:
        """Warp computes every world: with `ids`, the other worlds' bound arrays are put back afterwards."""
        def run():
            if positions_only:
                mjw.fwd_position(self._m, self._d)
                mjw.sensor_pos(self._m, self._d)
            else:
                mjw.forward(self._m, self._d)
        self._on_worlds(ids, run)

    def _on_worlds(self, ids: np.ndarray | None, run) -> None:
        others = (np.zeros(0, dtype=np.int64) if ids is None
                  else np.setdiff1d(np.arange(self.num_envs), host_ids(ids)))
        if self.namespace == "torch":
            others = torch.from_numpy(others).to(self.torch_device)
        kept = {name: view[others] for name, view in self._bound.items()} if others.shape[0] else {}
        with self._ordered():
            run()
        for name, rows in kept.items():
            self._bound[name][others] = rows
        self._check_overflow()

    def _check_overflow(self) -> None:
        bits = self._d.overflow.numpy() & _CAPACITY_MASK
        if bits.any():
            worlds = np.flatnonzero(bits)
            flags = mjw.OverflowType(int(np.bitwise_or.reduce(bits[worlds])))
            keys = sorted({key for bit, key in _CAPACITY_KEYS.items() if flags & bit})
            raise WarpCapacityError(
                f"mujoco_warp buffer overflow ({flags!r}) in worlds {worlds[:8].tolist()}: contacts or "
                f"constraint rows were dropped; raise {' and '.join(keys)} (now nconmax={self.nconmax} per "
                f"world, pooled over worlds; njmax={self.njmax} per world)")

    # ------------------------------------------------------------------ single-env copies
    def env_model_and_data(self, env_id: int, model: mujoco.MjModel | None = None,
                           data: mujoco.MjData | None = None) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """MjModel with this world's per-env fields (its constants recomputed by mj_setConst) and its state;
        a given `model` must be one of this simulation's (only the expanded fields are written)."""
        env_id = int(env_id)
        if model is None:
            model = self.model.__copy__()
        if data is None:
            data = mujoco.MjData(model)
        for name, values in self._expanded.items():
            getattr(model, name)[:] = to_numpy(values[env_id]).reshape(getattr(model, name).shape)
        if self._expanded:
            mujoco.mj_setConst(model, data)
        with wp.ScopedDevice(self.wp_device):
            mjw.get_data_into(data, self._mjm, self._d, world_id=env_id)
        return model, data
