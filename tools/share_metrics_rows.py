"""Store each archived run whose metrics start with another run's rows (a fork, an extension) as its own rows
plus a reference to that run: lossless, and every rewritten archive is read back against its text.

    python tools/share_metrics_rows.py docs/results/runs [--min-rows 100] [--dry-run]

A fork copies its parent's rows into its metrics.csv, so archived forks repeat their parents' tables; this
keeps those rows once (curiosity_rl/metrics_columns.py, format 2). Only archives are touched (a plain
metrics.csv is a run still training); a run is rewritten only where that makes its archive smaller, and
never so that two runs' bases form a cycle; a run whose whole table starts another's (its fork's parent)
stays whole, the fork refers to it. Reading a rewritten run needs its base beside it: move or
delete a base and its forks say so when read.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import sys
from pathlib import Path

from curiosity_rl import csv_logging as L
from curiosity_rl import metrics_columns as M


def _table(text: str) -> tuple[tuple, list[list[str]]]:
    """((header, line terminator), rows) of a metrics text."""
    rows = list(csv.reader(io.StringIO(text, newline="")))
    return (tuple(rows[0]), "\r\n" if "\r\n" in text else "\n"), rows[1:]


def _reaches(start: Path, target: Path, bases: dict[Path, Path]) -> bool:
    """Whether following bases from `start` arrives at `target`."""
    seen = set()
    while start in bases and start not in seen:
        seen.add(start)
        start = bases[start]
        if start == target:
            return True
    return start == target


def plan(root: Path, min_rows: int) -> tuple[dict[Path, str], dict[Path, Path], dict[Path, tuple[Path, int]]]:
    """(texts, current bases, chosen (base, shared rows)) for the archived runs under root."""
    runs = [r for r in L.find_metrics(root) if L.metrics_file(r).name == L.METRICS_ARCHIVE]
    texts = {r: L.metrics_text(L.metrics_file(r)) for r in runs}
    tables = {r: _table(t) for r, t in texts.items()}
    bases = {}
    for run in runs:
        reference = M.base_reference(L.metrics_file(run).read_bytes())
        if reference is not None:
            bases[run.resolve()] = (run / reference).parent.resolve()
    chosen = {}
    for run in runs:
        kind, rows = tables[run]
        best, best_score = None, (min_rows - 1,)
        for other in runs:
            other_kind, other_rows = tables[other]
            if other == run or other_kind != kind or len(other_rows) == 0 or other_rows[0] != rows[0]:
                continue
            count = M.common_prefix(rows, other_rows)
            if count == len(rows) < len(other_rows):
                continue  # this run is where the other one was forked from: it is the other's base, not the reverse
            # most rows first; among equals the run this one was forked from (whole prefix) over a sibling fork
            score = (count, count == len(other_rows))
            trial = {**bases, run.resolve(): other.resolve()}
            if score > best_score and not _reaches(other.resolve(), run.resolve(), trial):
                best, best_score = other, score
        if best is not None:
            chosen[run] = (best, best_score[0])
            bases[run.resolve()] = best.resolve()
    return texts, bases, chosen


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("root", type=Path, help="a folder of run directories with archived metrics")
    parser.add_argument("--min-rows", type=int, default=100, help="share only runs with at least this many "
                        "leading rows in common (default 100)")
    parser.add_argument("--dry-run", action="store_true", help="say what would be rewritten; write nothing")
    args = parser.parse_args(argv)
    if not args.root.is_dir():
        parser.error(f"{args.root}: not a folder")
    if args.min_rows < 1:
        parser.error(f"--min-rows must be >= 1, got {args.min_rows}")
    texts, _, chosen = plan(args.root, args.min_rows)
    before = after = rewritten = 0
    for run, (base, count) in sorted(chosen.items()):
        archive = L.metrics_file(run)
        old = archive.read_bytes()
        reference = os.path.relpath(base / L.METRICS_FILE, run)
        new = M.encode(texts[run], (reference, texts[base]))
        if len(new) >= len(old):
            continue
        before, after, rewritten = before + len(old), after + len(new), rewritten + 1
        print(f"{run.relative_to(args.root)}: first {count} rows from {reference} ({len(old):,} -> {len(new):,} bytes)")
        if args.dry_run:
            continue
        archive.write_bytes(new)
        if L.metrics_text(archive) != texts[run]:
            archive.write_bytes(old)
            print(f"{archive}: read back differs from its text; left as it was", file=sys.stderr)
            return 1
    verb = "would be" if args.dry_run else "were"
    print(f"{len(chosen)} run(s) share leading rows with another; {rewritten} {verb} rewritten "
          f"({before:,} -> {after:,} bytes), the others already refer to it or gain nothing")
    return 0


if __name__ == "__main__":
    sys.exit(main())
