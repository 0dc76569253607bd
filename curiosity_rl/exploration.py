"""Exploration snapshots: where in its curiosity state a run went, and how novel RND found it, over training.

Every `every`-th learning iteration, `samples` (step, env) pairs of that iteration's rollout are drawn
without replacement and each keeps the raw curiosity state (the `rnd_state` observation group, before
RND's normalisation), the task's context dimensions (envs/exploration_spec.py) and the RND error
||target(s) - predictor(s)|| of the state: the intrinsic reward before its weight (and before reward
normalisation, where that is on), computed with the RND modules the rollout uses. Every `rnd_every`-th
snapshot also keeps the RND modules after that iteration's update (networks and state normaliser) packed
in one vector, so novelty maps
can be drawn from an archived run that has lost its checkpoints. `python -m curiosity_rl.explore` draws them.

The draws come from a generator of the recorder's own, seeded by (env seed, iteration): logging never
touches the env's or torch's random state, so a run logs the same metrics with it on and off, and a
resumed run draws the pairs an uninterrupted one would have.

File `<run>/exploration.npz` (rewritten atomically after each snapshot; ~1.5 KB a snapshot):
  iterations (S,) int64        snapshot iterations
  samples    (S, M, D) float16 the curiosity state's dims, then the context's, per sampled pair (3 significant
                               digits: a hinge angle to 1e-3 rad, 100 times finer than the maps' bins)
  rnd_error  (S, M) float16    NaN in a run without RND
  rnd_iterations (R,) int64, rnd_params (R, P) float64   the packed RND modules (kept exact)
  pair_source (S, 3) int64     per snapshot the recorder's (seed, rollout steps, env count), from which
                               `draw_pairs` gives its (step, env) pairs again; -1 where unknown
  steps, envs (S, M) int32     only where a snapshot's pairs are known but its source is not (read from a
                               format 1 file, which stored the pairs, and float32 samples: still read)
  meta       JSON: task, dims (name, unit, lo, hi), n_state, pairs, every, samples, rnd (its config)
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from curiosity_rl.envs.exploration_spec import Dim, ExplorationSpec

EXPLORATION_FILE = "exploration.npz"
SEED_TAG = 0x5EED_CA7  # mixed into the recorder's seed so its draws are unrelated to the env's
FORMAT_VERSION = 2
READABLE_FORMATS = (1, 2)
STORED = np.float16  # samples and RND errors on disk; in memory they are float32


class ExplorationError(ValueError):
    """An exploration file or setting that cannot be used, with what is accepted."""


def check_settings(settings: dict) -> dict:
    """`run.exploration` of a config, checked: {enabled: bool, every: int >= 1, samples: int >= 1,
    rnd_every: int >= 1}."""
    expected = {"enabled", "every", "samples", "rnd_every"}
    if not isinstance(settings, dict) or set(settings) != expected:
        got = sorted(settings) if isinstance(settings, dict) else settings
        raise ExplorationError(f"run.exploration must have exactly the keys {sorted(expected)}, got {got!r}")
    if not isinstance(settings["enabled"], bool):
        raise ExplorationError(f"run.exploration.enabled must be true or false, got {settings['enabled']!r}")
    for key in ("every", "samples", "rnd_every"):
        value = settings[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ExplorationError(f"run.exploration.{key} must be a whole number >= 1, got {value!r}")
    return settings


@dataclass
class Snapshots:
    """The contents of an exploration file."""

    task: str
    dims: tuple[Dim, ...]
    n_state: int                          # dims[:n_state] are the curiosity state, the rest context
    pairs: tuple[tuple[str, str], ...]
    every: int
    samples_per_snapshot: int
    rnd: dict | None                      # the RND config (rsl_rl's keys plus num_states), None without RND
    iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    samples: np.ndarray | None = None     # (S, M, D)
    steps: np.ndarray | None = None       # (S, M)
    envs: np.ndarray | None = None        # (S, M)
    rnd_error: np.ndarray | None = None   # (S, M)
    rnd_iterations: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    rnd_params: np.ndarray | None = None  # (R, P)
    pair_source: np.ndarray | None = None  # (S, 3): (seed, num_steps, num_envs) that drew the pairs, -1 unknown

    def __post_init__(self):
        width, m = len(self.dims), self.samples_per_snapshot
        if self.samples is None:
            self.samples = np.zeros((0, m, width), np.float32)
            self.steps = np.zeros((0, m), np.int32)
            self.envs = np.zeros((0, m), np.int32)
            self.rnd_error = np.zeros((0, m), np.float32)
        if self.pair_source is None:
            self.pair_source = np.full((len(self.iterations), 3), -1, np.int64)
        if self.rnd_params is None:
            self.rnd_params = np.zeros((0, 0), np.float64)

    @property
    def spec(self) -> ExplorationSpec:
        return ExplorationSpec(self.dims[: self.n_state], self.dims[self.n_state:], self.pairs)

    def column(self, name: str) -> int:
        names = [d.name for d in self.dims]
        if name not in names:
            raise ExplorationError(f"no dimension {name!r} in this run's snapshots; known: {names}")
        return names.index(name)

    def keep_before(self, iteration: int) -> int:
        """Drop the snapshots (and packed RND modules) of iterations >= `iteration`; returns how many."""
        keep = self.iterations < iteration
        dropped = int((~keep).sum())
        self.iterations, self.samples = self.iterations[keep], self.samples[keep]
        self.steps, self.envs, self.rnd_error = self.steps[keep], self.envs[keep], self.rnd_error[keep]
        self.pair_source = self.pair_source[keep]
        keep_rnd = self.rnd_iterations < iteration
        self.rnd_iterations, self.rnd_params = self.rnd_iterations[keep_rnd], self.rnd_params[keep_rnd]
        return dropped

    def append(self, iteration: int, samples: np.ndarray, steps: np.ndarray, envs: np.ndarray,
               rnd_error: np.ndarray, rnd_params: np.ndarray | None,
               source: tuple[int, int, int] | None = None) -> None:
        """Add one snapshot; `source` is the (seed, num_steps, num_envs) whose `draw_pairs` gave `steps`
        and `envs` (None: the pairs are stored as they are)."""
        self.iterations = np.append(self.iterations, np.int64(iteration))
        row = np.array([source if source is not None else (-1, -1, -1)], np.int64)
        self.pair_source = np.concatenate([self.pair_source, row])
        self.samples = np.concatenate([self.samples, samples[None].astype(np.float32)])
        self.steps = np.concatenate([self.steps, steps[None].astype(np.int32)])
        self.envs = np.concatenate([self.envs, envs[None].astype(np.int32)])
        self.rnd_error = np.concatenate([self.rnd_error, rnd_error[None].astype(np.float32)])
        if rnd_params is not None:
            params = rnd_params[None].astype(np.float64)
            self.rnd_params = params if len(self.rnd_iterations) == 0 else np.concatenate([self.rnd_params, params])
            self.rnd_iterations = np.append(self.rnd_iterations, np.int64(iteration))

    def meta(self) -> dict:
        return {"format": FORMAT_VERSION, "task": self.task, "n_state": self.n_state,
                "dims": [[d.name, d.unit, d.lo, d.hi] for d in self.dims],
                "pairs": [list(p) for p in self.pairs], "every": self.every,
                "samples": self.samples_per_snapshot, "rnd": self.rnd}

    def fill_sources(self, source: tuple[int, int, int]) -> int:
        """Give the snapshots whose source is unknown `source`, with its pairs; returns how many. Only for a
        resume, which continues the same run (train.py's resume check holds its seed, rollout length and
        env count), so its earlier snapshots drew their pairs from the same source."""
        unknown = np.flatnonzero(self.pair_source[:, 0] < 0)
        for row in unknown:
            seed, num_steps, num_envs = source
            self.steps[row], self.envs[row] = draw_pairs(seed, int(self.iterations[row]), num_steps, num_envs,
                                                         self.samples_per_snapshot)
            self.pair_source[row] = source
        return len(unknown)

    def save(self, path: str | Path) -> Path:
        """Write atomically (a temporary file replaced into place): a run's snapshots are never half-written."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        with tmp.open("wb") as f:
            # pairs drawn from a known source are regenerated on load; others are kept as they are
            pairs = {"steps": self.steps, "envs": self.envs} if (self.pair_source[:, 0] < 0).any() else {}
            np.savez_compressed(f, meta=np.array(json.dumps(self.meta())), iterations=self.iterations,
                                samples=self.samples.astype(STORED), rnd_error=self.rnd_error.astype(STORED),
                                rnd_iterations=self.rnd_iterations, rnd_params=self.rnd_params,
                                pair_source=self.pair_source, **pairs)
        os.replace(tmp, path)
        return path

    def stored(self) -> "Snapshots":
        """These snapshots at the precision a file keeps (what `load` of a saved copy returns)."""
        self.samples = self.samples.astype(STORED).astype(np.float32)
        self.rnd_error = self.rnd_error.astype(STORED).astype(np.float32)
        return self


def load(path: str | Path) -> Snapshots:
    """Read an exploration file (a run directory names its exploration.npz)."""
    path = Path(path)
    if path.is_dir():
        path = path / EXPLORATION_FILE
    if not path.is_file():
        raise ExplorationError(f"{path}: no exploration snapshots (written by train.py while "
                               f"run.exploration.enabled is true; runs made before that have none)")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
        meta = json.loads(str(arrays.pop("meta")))
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as err:
        raise ExplorationError(f"{path} is not a readable exploration file: {err}") from err
    if meta.get("format") not in READABLE_FORMATS:
        raise ExplorationError(f"{path}: exploration format {meta.get('format')!r}, this code reads "
                               f"{list(READABLE_FORMATS)}")
    for key in ("samples", "rnd_error"):
        arrays[key] = arrays[key].astype(np.float32)
    count, m = len(arrays["iterations"]), int(meta["samples"])
    if "pair_source" not in arrays:  # format 1, or an early format 2 file with one source in its meta
        known = all(meta.get(k) is not None for k in ("seed", "num_steps", "num_envs"))
        source = [meta["seed"], meta["num_steps"], meta["num_envs"]] if known and "steps" not in arrays else [-1] * 3
        arrays["pair_source"] = np.tile(np.array(source, np.int64), (count, 1))
    stored = {key: arrays.pop(key).astype(np.int32) for key in ("steps", "envs") if key in arrays}
    steps = stored.get("steps", np.full((count, m), -1, np.int32))
    envs = stored.get("envs", np.full((count, m), -1, np.int32))
    for row, (source, iteration) in enumerate(zip(arrays["pair_source"], arrays["iterations"])):
        if source[0] >= 0:  # the pairs from the recorder's draws; -1 pairs where neither is known
            seed, num_steps, num_envs = (int(v) for v in source)
            steps[row], envs[row] = draw_pairs(seed, int(iteration), num_steps, num_envs, m)
    return Snapshots(task=meta["task"], dims=tuple(Dim(n, u, float(lo), float(hi)) for n, u, lo, hi in meta["dims"]),
                     n_state=int(meta["n_state"]), pairs=tuple(tuple(p) for p in meta["pairs"]),
                     every=int(meta["every"]), samples_per_snapshot=m, rnd=meta["rnd"],
                     steps=steps, envs=envs, **arrays)


# ---------------------------------------------------------------------------------------------- RND modules
def rnd_error(rnd, states: torch.Tensor) -> torch.Tensor:
    """||target(norm(s)) - predictor(norm(s))|| of raw curiosity states (N, D), as RND computes it before
    reward normalisation and weight."""
    with torch.inference_mode():
        normed = rnd.state_normalizer(states)
        return torch.linalg.norm(rnd.target(normed) - rnd.predictor(normed), dim=1)


def pack_rnd(rnd) -> np.ndarray:
    """The RND module's state (networks, normalisers) as one float64 vector, in state_dict order."""
    return np.concatenate([v.detach().cpu().double().flatten().numpy() for v in rnd.state_dict().values()])


def unpack_rnd(rnd_cfg: dict, params: np.ndarray):
    """An rsl_rl RandomNetworkDistillation of `rnd_cfg` (with num_states) holding the packed `params`."""
    from rsl_rl.extensions import RandomNetworkDistillation

    keys = ("num_states", "num_outputs", "predictor_hidden_dims", "target_hidden_dims", "activation",
            "state_normalization", "reward_normalization")
    rnd = RandomNetworkDistillation(obs_groups={"rnd_state": ["rnd_state"]}, **{k: rnd_cfg[k] for k in keys})
    state = rnd.state_dict()
    sizes = [v.numel() for v in state.values()]
    if sum(sizes) != params.size:
        raise ExplorationError(f"packed RND modules hold {params.size} values, the config's need {sum(sizes)}")
    offset = 0
    for key, value in state.items():
        chunk = torch.from_numpy(params[offset: offset + value.numel()].copy()).reshape(value.shape)
        state[key] = chunk.to(value.dtype)
        offset += value.numel()
    rnd.load_state_dict(state)
    rnd.eval()
    return rnd


# ---------------------------------------------------------------------------------------------- recorder
def draw_pairs(seed: int, iteration: int, num_steps: int, num_envs: int, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(steps, envs) of `min(samples, num_steps * num_envs)` distinct rollout pairs, sorted, drawn from the
    recorder's own generator for this iteration."""
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, SEED_TAG, int(iteration)])
    flat = np.sort(rng.choice(num_steps * num_envs, size=min(samples, num_steps * num_envs), replace=False))
    return (flat // num_envs).astype(np.int32), (flat % num_envs).astype(np.int32)


class ExplorationRecorder:
    """Collects the snapshots during training; ProgressLogger calls `on_step` after every env step of the
    rollout and `end_iteration` after each iteration's metrics row."""

    def __init__(self, run_dir: str | Path, env, rnd, rnd_cfg: dict | None, num_steps: int, settings: dict,
                 seed: int, start_iteration: int, fork_source: str | Path | None = None):
        settings = check_settings(settings)
        self.path = Path(run_dir) / EXPLORATION_FILE
        self.env, self.rnd, self.num_steps = env, rnd, int(num_steps)
        self.every, self.rnd_every, self.seed = settings["every"], settings["rnd_every"], int(seed)
        spec: ExplorationSpec = env.exploration_spec()
        samples = min(settings["samples"], self.num_steps * env.num_envs)
        rnd_meta = None if rnd is None else {**{k: v for k, v in rnd_cfg.items() if k != "weight_schedule"},
                                              "num_states": int(rnd.num_states)}
        self.source = (self.seed, self.num_steps, int(env.num_envs))
        self.snapshots = Snapshots(task=env.env_cfg["task"]["name"], dims=spec.dims, n_state=len(spec.state),
                                   pairs=spec.pairs, every=self.every, samples_per_snapshot=samples, rnd=rnd_meta)
        self.dropped = 0  # snapshots after the checkpoint a resume continues from
        if self.path.is_file():  # a resumed run: keep what was logged up to the checkpoint
            self.snapshots = self._continued(load(self.path), self.path)
            self.dropped = self.snapshots.keep_before(start_iteration)
            self.snapshots.fill_sources(self.source)
        elif fork_source is not None and (Path(fork_source) / EXPLORATION_FILE).is_file():
            self.snapshots = self._continued(load(Path(fork_source) / EXPLORATION_FILE), fork_source)
            self.snapshots.keep_before(start_iteration)
        self.iteration = int(start_iteration)
        self.step = 0
        self._pending: dict | None = None
        self._plan()

    def write_initial(self) -> None:
        """Once the run directory is written: save what a fork copied or a resume trimmed, so that the file
        matches the metrics rows even if the run stops before its next snapshot."""
        if len(self.snapshots.iterations) or self.dropped:
            self.snapshots.save(self.path)

    def _continued(self, previous: Snapshots, source) -> Snapshots:
        """The snapshots a resumed or forked run goes on from, which must hold the same dimensions and
        sample count as this run's."""
        fresh = self.snapshots
        if [d.name for d in previous.dims] != [d.name for d in fresh.dims] or \
                previous.samples_per_snapshot != fresh.samples_per_snapshot:
            raise ExplorationError(
                f"{source}: its exploration snapshots hold {previous.samples_per_snapshot} samples of "
                f"{[d.name for d in previous.dims]}, this run's would hold {fresh.samples_per_snapshot} of "
                f"{[d.name for d in fresh.dims]}; keep run.exploration.samples as the run had it, or set "
                f"run.exploration.enabled=false")
        previous.every, previous.rnd = fresh.every, fresh.rnd
        return previous

    def _plan(self) -> None:
        """Draw the pairs of the coming iteration if it takes a snapshot."""
        self._pending = None
        if self.iteration % self.every != 0:
            return
        steps, envs = draw_pairs(self.seed, self.iteration, self.num_steps, self.env.num_envs,
                                 self.snapshots.samples_per_snapshot)
        width = len(self.snapshots.dims)
        self._pending = {"steps": steps, "envs": envs,
                         "samples": np.full((len(steps), width), np.nan, np.float32),
                         "rnd_error": np.full(len(steps), np.nan, np.float32)}

    def on_step(self) -> None:
        """After env step `self.step` of the rollout: keep the sampled envs' states (the observation the
        step returned, on which RND computed this step's intrinsic reward)."""
        pending, step = self._pending, self.step
        self.step += 1
        if pending is None:
            return
        rows = np.flatnonzero(pending["steps"] == step)
        if rows.size == 0:
            return
        ids = pending["envs"][rows]
        states = self.env.get_observations()["rnd_state"][torch.as_tensor(ids, device=self.env.device)]
        n_state = self.snapshots.n_state
        pending["samples"][rows, :n_state] = states.detach().cpu().float().numpy()
        if n_state < len(self.snapshots.dims):
            pending["samples"][rows, n_state:] = self.env.exploration_context(ids)
        if self.rnd is not None:
            device = next(self.rnd.predictor.parameters()).device
            pending["rnd_error"][rows] = rnd_error(self.rnd, states.to(device).float()).cpu().numpy()

    def end_iteration(self, iteration: int) -> None:
        """After iteration `iteration`'s metrics row: store its snapshot, if it took one."""
        pending = self._pending
        if pending is not None and iteration == self.iteration:
            keep_rnd = self.rnd is not None and iteration % (self.every * self.rnd_every) == 0
            self.snapshots.append(iteration, pending["samples"], pending["steps"], pending["envs"],
                                  pending["rnd_error"], pack_rnd(self.rnd) if keep_rnd else None, self.source)
            self.snapshots.save(self.path)
        self.iteration, self.step = iteration + 1, 0
        self._plan()
