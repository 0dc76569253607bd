"""How often an outcome holds among a run's diagnosed episodes that meet a condition, and among those that do
not: e.g. whether the pull door opens in the episodes where the robot ends beside the hinge.

    python tools/episode_split.py docs/results/fig4/diagnose/pull_door/*/episodes.csv \
        --split "final_base_dy_m<-0.5" --outcome "max_hinge_rad>1.5"

Reads the episodes.csv files `diagnose` writes (one row per episode); a row per file (named by its folder)
and one over all of them. Conditions are `column<value` or `column>value` on a numeric column; --split may
join several with commas (all must hold).
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from curiosity_rl.exploration_maps import Condition, ExplorationError, parse_conditions


def _column(rows: list[dict], name: str, path: Path) -> np.ndarray:
    try:
        return np.array([float(r[name]) for r in rows])
    except ValueError:
        raise ValueError(f"{path}: column {name!r} is not numeric in every row") from None


def _share(mask: np.ndarray) -> str:
    return f"{mask.mean():.2f}" if mask.size else "-"


def row(label: str, split: np.ndarray, outcome: np.ndarray) -> str:
    return (f"| {label} | {split.size} | {_share(split)} ({int(split.sum())}) | {_share(outcome[split])} | "
            f"{_share(outcome[~split])} |")


def table(paths: list[Path], split: tuple[Condition, ...], outcome: Condition) -> str:
    label = " and ".join(c.label() for c in split)
    lines = [f"| episodes of | n | {label} | {outcome.label()} among them | among the others |",
             "|---|---|---|---|---|"]
    pooled_split, pooled_outcome = [], []
    for path in paths:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            raise ValueError(f"{path}: no episodes")
        for condition in (*split, outcome):
            if condition.dim not in rows[0]:
                raise ValueError(f"{path}: no column {condition.dim!r}; it has {sorted(rows[0])}")
        s = np.logical_and.reduce([c.holds(_column(rows, c.dim, path)) for c in split])
        o = outcome.holds(_column(rows, outcome.dim, path))
        lines.append(row(path.parent.name, s, o))
        pooled_split.append(s)
        pooled_outcome.append(o)
    if len(paths) > 1:
        lines.append(row("all", np.concatenate(pooled_split), np.concatenate(pooled_outcome)))
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("episodes", nargs="+", type=Path, help="episodes.csv files written by diagnose")
    parser.add_argument("--split", required=True,
                        help="the condition(s) that split the episodes, e.g. 'final_base_dy_m<-0.5'")
    parser.add_argument("--outcome", required=True, help="the condition counted in each part, e.g. 'max_hinge_rad>1.5'")
    args = parser.parse_args(argv)
    missing = [str(p) for p in args.episodes if not p.is_file()]
    if missing:
        parser.error(f"not a file: {', '.join(missing)}")
    with args.episodes[0].open(newline="") as f:
        names = next(csv.reader(f), [])
    try:
        split = parse_conditions(args.split, names, "--split")
        (outcome,) = parse_conditions(args.outcome, names, "--outcome")
    except ExplorationError as error:
        parser.error(str(error))
    except ValueError:
        parser.error("--outcome takes one condition")
    try:
        text = table(args.episodes, split, outcome)
    except ValueError as error:
        parser.error(str(error))
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
