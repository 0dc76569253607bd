"""The array namespace of the env's step path: numpy for the batch backend, torch for warp.

Task code, rewards, observations and terminations write array code once, against the Python array API
(https://data-apis.org/array-api/): `xp.any(x, axis=1)`, `xp.linalg.vector_norm`, `xp.concat`, `xp.astype`,
`xp.where`, indexing and in-place item assignment. numpy 2 is such a namespace itself (no wrapper, so the CPU
default pays nothing); torch is one through `array_api_compat.torch`. A function finds the namespace of its
inputs with `namespace(x)`; the env holds its own as `env.xp`, with `env.asarray` to bring host values
(numpy draws of the randomisation, index arrays, constants) onto its device.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from array_api_compat import torch as torch_xp

NAMESPACES = {"numpy": np, "torch": torch_xp}


def namespace(*arrays: Any):
    """The array namespace of the arrays (numpy unless one is a torch tensor)."""
    return torch_xp if any(isinstance(a, torch.Tensor) for a in arrays) else np


def sim_namespace(sim_cfg: dict) -> str:
    """The `env.sim.namespace` a simulation hands out its arrays in, checked."""
    name = sim_cfg.get("namespace", "numpy")
    if name not in NAMESPACES:
        raise ValueError(f"sim.namespace must be one of {sorted(NAMESPACES)}, got {name!r}")
    return name


def to_numpy(x) -> np.ndarray:
    """A host numpy array of `x` (a view for numpy arrays and CPU tensors)."""
    return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


def host_ids(ids) -> np.ndarray:
    """Env ids of either namespace as a host int64 array (what MuJoCo's and Warp's host calls take)."""
    return np.asarray(to_numpy(ids), dtype=np.int64)


class ArrayContext:
    """Where an env's arrays live: the namespace, the device and the float dtype of its simulation.

    Args:
        name: "numpy" or "torch".
        device: the torch device of a torch namespace ("cpu" for numpy).
        float_dtype: the simulation's float dtype (float64 for batch, float32 for warp), as numpy dtype.
    """

    def __init__(self, name: str, device: str | torch.device = "cpu", float_dtype=np.float64):
        if name not in NAMESPACES:
            raise ValueError(f"array namespace must be one of {sorted(NAMESPACES)}, got {name!r}")
        self.name = name
        self.xp = NAMESPACES[name]
        self.device = torch.device(device) if name == "torch" else None
        self.torch = name == "torch"
        np_float = np.dtype(float_dtype)
        self.float = (torch.float64 if np_float == np.float64 else torch.float32) if self.torch else np_float.type

    def asarray(self, values, dtype=None):
        """Host values (lists, numpy arrays, scalars) as an array of this namespace on its device; floats
        take the simulation's float dtype unless `dtype` says otherwise."""
        if self.torch:
            if isinstance(values, torch.Tensor):
                tensor = values.to(self.device)
            else:
                tensor = torch.as_tensor(np.asarray(values), device=self.device)
            if dtype is not None:
                return tensor.to(dtype)
            return tensor.to(self.float) if tensor.is_floating_point() else tensor
        array = np.asarray(values)
        if dtype is not None:
            return array.astype(dtype, copy=False)
        return array.astype(self.float, copy=False) if np.issubdtype(array.dtype, np.floating) else array

    def zeros(self, shape, dtype=None):
        dtype = self.float if dtype is None else dtype
        if self.torch:
            return torch.zeros(shape, dtype=dtype, device=self.device)
        return np.zeros(shape, dtype=dtype)

    def ones(self, shape, dtype=None):
        dtype = self.float if dtype is None else dtype
        if self.torch:
            return torch.ones(shape, dtype=dtype, device=self.device)
        return np.ones(shape, dtype=dtype)

    def bool_dtype(self):
        return torch.bool if self.torch else np.bool_

    def int_dtype(self):
        return torch.int64 if self.torch else np.int64

    def float32_dtype(self):
        return torch.float32 if self.torch else np.float32

    def to_torch(self, x, device, dtype=torch.float32) -> torch.Tensor:
        """An array of this namespace as a torch tensor for rsl_rl (zero-copy where device and dtype match)."""
        if self.torch:
            return x.to(device=device, dtype=dtype)
        return torch.from_numpy(np.ascontiguousarray(x, dtype=torch_to_numpy_dtype(dtype))).to(device)


def torch_to_numpy_dtype(dtype: torch.dtype):
    return {torch.float32: np.float32, torch.float64: np.float64, torch.bool: np.bool_,
            torch.int64: np.int64, torch.long: np.int64}[dtype]


def copy(x):
    """A copy that later writes to `x` (a live simulation view) leave alone."""
    return x.clone() if isinstance(x, torch.Tensor) else x.copy()


def mean(x) -> float:
    """The mean as a Python float, booleans counting 0 / 1 (in float64, as numpy's)."""
    return float(x.to(torch.float64).mean()) if isinstance(x, torch.Tensor) else float(x.mean())


def flatnonzero(x):
    """Indices of the true entries of a 1-D mask, in its namespace."""
    return namespace(x).nonzero(x)[0]
