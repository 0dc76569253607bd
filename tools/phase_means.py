"""Means of logged metrics over blocks of iterations, one markdown row per run: how a run's episodes ended,
or how much it stood, phase by phase.

    python tools/phase_means.py docs/results/fig4/package/*_seed* --edges 0,500,1000,1500,2000 \
        --columns Episode_Termination/package_unsupported,Episode_Termination/time_out,Metrics/standing_fraction

Each cell holds the column's mean (NaN cells, iterations in which no episode ended, left out) over each block
[edge_i, edge_i+1) of iterations, in order; "-" where the run did not log the column or has no row in a block.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from curiosity_rl.csv_logging import metrics_file, read_metrics


def parse_edges(text: str) -> list[int]:
    try:
        edges = [int(e) for e in text.split(",")]
    except ValueError:
        raise ValueError(f"--edges takes increasing iterations separated by commas (e.g. 0,1000,2000), got {text!r}")
    if len(edges) < 2 or any(b <= a for a, b in zip(edges, edges[1:])) or edges[0] < 0:
        raise ValueError(f"--edges needs two or more increasing iterations >= 0, got {text!r}")
    return edges


def block_means(rows: list[dict], column: str, edges: list[int]) -> list[float] | None:
    """The column's mean per block of iterations; None if the run never logged it."""
    if not rows or column not in rows[0]:
        return None
    iteration = np.array([int(r["iteration"]) for r in rows])
    values = np.array([float(r[column]) if r[column] != "" else np.nan for r in rows])
    means = []
    for first, end in zip(edges, edges[1:]):
        block = values[(iteration >= first) & (iteration < end)]
        block = block[np.isfinite(block)]
        means.append(float(block.mean()) if block.size else float("nan"))
    return means


def table(runs: list[Path], columns: list[str], edges: list[int], digits: int = 2) -> str:
    blocks = " | ".join(f"{a}-{b - 1}" for a, b in zip(edges, edges[1:]))
    lines = [f"blocks of iterations: {blocks}", "", "| run | " + " | ".join(columns) + " |",
             "|---|" + "---|" * len(columns)]
    for run in runs:
        path = metrics_file(run)
        if path is None:
            raise FileNotFoundError(f"{run}: no metrics.csv or archived metrics there")
        rows = read_metrics(path)
        cells = []
        for column in columns:
            means = block_means(rows, column, edges)
            cells.append("-" if means is None else
                         " ".join("-" if np.isnan(m) else f"{m:.{digits}f}" for m in means))
        lines.append(f"| {run} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run directories (plain or archived metrics)")
    parser.add_argument("--columns", required=True, help="metrics columns, separated by commas")
    parser.add_argument("--edges", default="0,500,1000,1500,2000", help="block edges in iterations "
                        "(default 0,500,1000,1500,2000)")
    parser.add_argument("--digits", type=int, default=2, help="decimals per mean (default 2)")
    args = parser.parse_args(argv)
    try:
        edges = parse_edges(args.edges)
    except ValueError as error:
        parser.error(str(error))
    columns = [c.strip() for c in args.columns.split(",") if c.strip()]
    if not columns:
        parser.error("--columns names no column")
    missing = [str(r) for r in args.runs if metrics_file(r) is None]
    if missing:
        parser.error(f"no metrics (metrics.csv or its archive) in: {', '.join(missing)}")
    logged = set()
    for run in args.runs:
        rows = read_metrics(metrics_file(run))
        logged |= set(rows[0]) if rows else set()
    unknown = [c for c in columns if c not in logged]
    if unknown:
        parser.error(f"no run logs {', '.join(unknown)} (a column of metrics.csv, e.g. Metrics/success_rate)")
    sys.stdout.write(table(args.runs, columns, edges, args.digits))
    return 0


if __name__ == "__main__":
    sys.exit(main())
