"""The maths of the exploration pictures (curiosity_rl/explore.py draws them): option parsing, training
stages, visitation histograms, grid coverage, novelty grids. Nothing here draws or touches files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from curiosity_rl.exploration import ExplorationError, rnd_error

COVERAGE_GRID = 20  # cells per axis of the coverage grid


# ---------------------------------------------------------------------------------------------- options
@dataclass(frozen=True)
class Condition:
    """`dim < value` or `dim > value` on one curiosity-state or context dimension (explore --share)."""

    dim: str
    op: str  # "<" or ">"
    value: float

    def label(self) -> str:
        return f"{self.dim} {self.op} {self.value:g}"

    def holds(self, values: np.ndarray) -> np.ndarray:
        return values < self.value if self.op == "<" else values > self.value


def parse_conditions(text: str, names: list[str], option: str = "--share") -> tuple[Condition, ...]:
    """`"a<0.75,b>1.5"` as Conditions; each name one of `names`, each value a number (errors name `option`)."""
    conditions = []
    for item in text.split(","):
        ops = [op for op in "<>" if op in item]
        parts = item.split(ops[0]) if len(ops) == 1 else []
        if len(parts) != 2 or not parts[0].strip():
            raise ExplorationError(f"{option} takes 'dim<value' or 'dim>value' items separated by commas, got {item!r}")
        dim = parts[0].strip()
        if dim not in names:
            raise ExplorationError(f"{option}: unknown dimension {dim!r}; known: {names}")
        try:
            value = float(parts[1])
        except ValueError:
            raise ExplorationError(f"{option}: {parts[1].strip()!r} in {item!r} is not a number") from None
        if not np.isfinite(value):
            raise ExplorationError(f"{option}: the value in {item!r} must be finite")
        conditions.append(Condition(dim, ops[0], value))
    return tuple(conditions)


def parse_pairs(text: str, names: list[str]) -> tuple[tuple[str, str], ...]:
    """`"a:b,c:d"` as ((a, b), (c, d)), each name one of `names` (dim names hold spaces, never ':' or ',')."""
    pairs = []
    for item in text.split(","):
        parts = [p.strip() for p in item.split(":")]
        if len(parts) != 2 or not all(parts):
            raise ExplorationError(f"--pairs takes 'x dim:y dim' items separated by commas, got {item!r}")
        unknown = [p for p in parts if p not in names]
        if unknown:
            raise ExplorationError(f"--pairs: unknown dimension {unknown[0]!r}; known: {names}")
        pairs.append((parts[0], parts[1]))
    return tuple(pairs)


def parse_int_list(text: str, option: str, min_len: int = 1) -> list[int]:
    """A comma-separated list of whole numbers >= 0, strictly increasing, at least `min_len` of them."""
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        raise ExplorationError(f"{option} takes whole numbers separated by commas, got {text!r}") from None
    if len(values) < min_len or min(values) < 0 or any(b <= a for a, b in zip(values, values[1:])):
        raise ExplorationError(f"{option} takes at least {min_len} increasing whole numbers >= 0, got {text!r}")
    return values


# ---------------------------------------------------------------------------------------------- stages
@dataclass(frozen=True)
class Stage:
    """A training stage: iterations lo..hi (both included) and the snapshots (their indices) within it."""

    lo: int
    hi: int
    snapshots: np.ndarray

    def label(self) -> str:
        return f"it {self.lo}" if self.lo == self.hi else f"it {self.lo}-{self.hi}"


def stages_by_count(iterations: np.ndarray, count: int) -> list[Stage]:
    """`count` stages of equal shares of the snapshots (fewer when there are fewer snapshots), each spanning
    its first to its last snapshot's iteration.

    Args:
        iterations: (S,) snapshot iterations, increasing.
        count: number of stages, >= 1.
    """
    if count < 1:
        raise ExplorationError(f"--stages must be >= 1, got {count}")
    chunks = np.array_split(np.arange(len(iterations)), min(count, len(iterations)))
    return [Stage(int(iterations[c[0]]), int(iterations[c[-1]]), c) for c in chunks if len(c)]


def stages_by_edges(iterations: np.ndarray, edges: list[int]) -> list[Stage]:
    """Stages [e0, e1), [e1, e2), ..., [e_{k-1}, e_k] (the last includes its end) of iteration edges.

    Args:
        iterations: (S,) snapshot iterations.
        edges: k + 1 increasing iterations.
    """
    stages = []
    for i, (lo, hi) in enumerate(zip(edges, edges[1:])):
        last = i == len(edges) - 2
        hi_in = hi if last else hi - 1
        stages.append(Stage(lo, hi_in, np.flatnonzero((iterations >= lo) & (iterations <= hi_in))))
    return stages


def mean_success(rows: list[dict], lo: int, hi: int, column: str = "Metrics/success_rate") -> float | None:
    """Mean of a metrics.csv column over iterations lo..hi; None where no row there has a value."""
    values = [float(r[column]) for r in rows
              if r.get(column) not in (None, "") and lo <= int(float(r["iteration"])) <= hi]
    return float(np.mean(values)) if values else None


STAGE_QUANTILES = (0.1, 0.5, 0.9)
STAGE_KEYS = ("min", *(f"p{round(100 * q)}" for q in STAGE_QUANTILES), "max")  # stage_statistics' keys, in order


def stage_statistics(values: np.ndarray, stage: Stage) -> dict[str, float]:
    """Min, 10/50/90% quantiles and max of one dimension's samples in a stage (NaN for a stage without
    snapshots).

    Args:
        values: (S, M) samples of the dimension per snapshot.
    """
    x = values[stage.snapshots].ravel()
    if x.size == 0:
        return dict.fromkeys(STAGE_KEYS, np.nan)
    return dict(zip(STAGE_KEYS, (float(v) for v in (x.min(), *np.quantile(x, STAGE_QUANTILES), x.max()))))


def stage_share(values: np.ndarray, stage: Stage, condition: Condition) -> float:
    """Share of a stage's samples for which the condition holds (NaN for a stage without snapshots)."""
    x = values[stage.snapshots].ravel()
    return float(condition.holds(x).mean()) if x.size else float("nan")


# ---------------------------------------------------------------------------------------------- visitation
# Share of a range's width beyond each end that still counts in its edge bin: a closed door reads -4e-5 rad
# against a range from 0, and would otherwise fall outside every map.
EDGE_SLOP = 0.01


def _widened(lim: tuple[float, float]) -> tuple[float, float]:
    slop = (lim[1] - lim[0]) * EDGE_SLOP
    return lim[0] - slop, lim[1] + slop


def in_range(x: np.ndarray, y: np.ndarray, xlim: tuple[float, float], ylim: tuple[float, float]) -> np.ndarray:
    """(N,) bool: the sample lies in [xlim] x [ylim], widened by EDGE_SLOP at each end (NaN never does)."""
    (x0, x1), (y0, y1) = _widened(xlim), _widened(ylim)
    return (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)


def histogram(x: np.ndarray, y: np.ndarray, xlim: tuple[float, float], ylim: tuple[float, float],
              bins: int) -> tuple[np.ndarray, float]:
    """Visit counts of the samples on a bins x bins grid over the ranges, and the share outside them.

    Args:
        x, y: (N,) sample coordinates.
    Returns:
        counts (bins_y, bins_x) (row = y bin, for imshow/pcolormesh), and the share of the N samples
        outside the ranges (not counted in any bin); 0.0 for no samples.
    """
    inside = in_range(x, y, xlim, ylim)
    counts, _, _ = np.histogram2d(np.clip(y[inside], *ylim), np.clip(x[inside], *xlim), bins=bins, range=[ylim, xlim])
    return counts, (1.0 - inside.mean()) if len(x) else 0.0


def outside_text(share: float) -> str:
    """'3% outside'; a share below 1% keeps one decimal so that it does not read as none."""
    percent = 100.0 * share
    return f"{percent:.1f}% outside" if 0.0 < percent < 1.0 else f"{percent:.0f}% outside"


# ---------------------------------------------------------------------------------------------- coverage
def coverage_curve(x: np.ndarray, y: np.ndarray, xlim: tuple[float, float], ylim: tuple[float, float],
                   grid: int = COVERAGE_GRID) -> np.ndarray:
    """Share of a grid x grid partition of the ranges visited by the samples up to each snapshot.

    Args:
        x, y: (S, M) sample coordinates per snapshot.
    Returns:
        (S,) increasing shares in [0, 1].
    """
    snapshots = np.broadcast_to(np.arange(x.shape[0])[:, None], x.shape)
    inside = in_range(x, y, xlim, ylim)
    cx = _cell(x[inside], xlim, grid)
    cy = _cell(y[inside], ylim, grid)
    first = np.full(grid * grid, x.shape[0], np.int64)  # the first snapshot that visits each cell
    np.minimum.at(first, cy * grid + cx, snapshots[inside])
    visits = np.bincount(first, minlength=x.shape[0] + 1)[: x.shape[0]]
    return np.cumsum(visits) / (grid * grid)


def _cell(v: np.ndarray, lim: tuple[float, float], grid: int) -> np.ndarray:
    """Cell index 0..grid-1 of in-range values (the slop beyond each end belongs to the edge cells)."""
    return np.clip(((v - lim[0]) / (lim[1] - lim[0]) * grid).astype(np.int64), 0, grid - 1)


# ---------------------------------------------------------------------------------------------- novelty
def pick_iterations(available: np.ndarray, count: int = 4) -> list[int]:
    """Up to `count` of the available iterations, evenly spread, the first and the last always among them."""
    if len(available) == 0:
        return []
    index = np.unique(np.round(np.linspace(0, len(available) - 1, min(count, len(available)))).astype(int))
    return [int(available[i]) for i in index]


def median_state(samples: np.ndarray, iterations: np.ndarray, upto: int, n_state: int) -> np.ndarray:
    """(n_state,) median curiosity state of the snapshots of iterations <= `upto` (the first snapshot's if
    none is that early).

    Args:
        samples: (S, M, D) snapshot samples; iterations: (S,).
    """
    keep = iterations <= upto
    if not keep.any():
        keep = iterations == iterations.min()
    return np.nanmedian(samples[keep][..., :n_state].reshape(-1, n_state), axis=0)


def grid_centres(lim: tuple[float, float], bins: int) -> np.ndarray:
    """(bins,) centres of `bins` equal cells over [lo, hi]."""
    step = (lim[1] - lim[0]) / bins
    return lim[0] + step * (np.arange(bins) + 0.5)


def novelty_grid(rnd, fill: np.ndarray, ix: int, iy: int, xlim: tuple[float, float],
                 ylim: tuple[float, float], bins: int) -> np.ndarray:
    """RND error over a bins x bins grid of curiosity-state dims ix, iy, the other dims at `fill`.

    Args:
        rnd: an rsl_rl RandomNetworkDistillation (eval mode).
        fill: (n_state,) raw curiosity state the grid's other dims keep.
        ix, iy: curiosity-state columns of the x and y axes (< n_state).
    Returns:
        (bins_y, bins_x) errors; [j, i] at (x centre i, y centre j).
    """
    xs, ys = grid_centres(xlim, bins), grid_centres(ylim, bins)
    gx, gy = np.meshgrid(xs, ys)  # (bins_y, bins_x)
    states = np.repeat(np.asarray(fill, np.float32)[None], bins * bins, axis=0)
    states[:, ix], states[:, iy] = gx.ravel(), gy.ravel()
    device = next(rnd.predictor.parameters()).device
    errors = rnd_error(rnd, torch.as_tensor(states, device=device))
    return errors.cpu().numpy().reshape(bins, bins)
