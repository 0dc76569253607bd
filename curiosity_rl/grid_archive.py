"""A grid's runs kept compactly in the repository, so that the grid goes on after a fresh clone:
`python -m curiosity_rl.grid_archive save --runs runs/fig4 --archive docs/results/fig4` and `restore`.

The archive has ablate's layout (`<task>/<run>/`, the RND ablations under `rnd_ablations/<name>/<task>/<run>/`
likewise) and keeps per run: config.yaml, metrics.columns.xz (lossless), exploration.npz, fork.yaml where there is
one, and archive.yaml (iterations, budget, thread counts, whether it finished, the checkpoint kept). An
unfinished run keeps its last checkpoint only, so that `train --resume` continues it; of the finished runs
only the best of each task and formulation (final success, the mean of the last 10 iterations) keeps its
final checkpoint, without Adam's moments (slim_checkpoint: a third of the size; for play, evaluate and
diagnose; a fork from it restarts the moments). progress.md lists every run.

`restore` copies back every archived run that is missing under --runs or lags behind its archive (fewer
metrics rows), inflating the metrics; a finished run comes back with a FINISHED marker, which ablate
counts as complete; without a checkpoint, train --resume refuses to start it again from scratch. `ablate --archive
DIR` restores before it starts and saves after every run's end.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

from curiosity_rl import exploration
from curiosity_rl import run_dir as R
from curiosity_rl.csv_logging import (
    METRICS_NAMES,
    inflate_metrics,
    metrics_file,
    metrics_text,
    read_metrics,
    write_metrics_archive,
)
from curiosity_rl.exploration import EXPLORATION_FILE
from curiosity_rl.slim_checkpoint import moments_dropped, write_without_moments

ARCHIVE_RECORD = "archive.yaml"
FINISHED_MARKER = R.FINISHED_MARKER  # a restored finished run whose checkpoint the archive did not keep
FINAL_WINDOW = 10
KEPT_FILES = (R.CONFIG_FILE, EXPLORATION_FILE, "fork.yaml")


class ArchiveError(ValueError):
    """An archive or runs folder that cannot be used, with what is expected."""


@dataclass
class RunState:
    path: Path          # the run directory
    rel: Path           # its path below the grid's root
    rows: int           # metrics rows
    max_iterations: int
    final_success: float

    @property
    def finished(self) -> bool:
        return self.rows >= self.max_iterations

    @property
    def formulation(self) -> str:
        """<task>/<reward>[_cw<w>] (the ablations keep their folder in front)."""
        return str(self.rel.parent / self.rel.name.rsplit("_seed", 1)[0])


def _state(run: Path, root: Path) -> RunState | None:
    metrics = metrics_file(run)
    if metrics is None or not (run / R.CONFIG_FILE).is_file():
        return None
    rows = read_metrics(metrics)
    cfg = yaml.safe_load((run / R.CONFIG_FILE).read_text())
    success = [float(r["Metrics/success_rate"]) for r in rows[-FINAL_WINDOW:] if r.get("Metrics/success_rate")]
    return RunState(run, run.relative_to(root), len(rows), int(cfg["run"]["max_iterations"]),
                    sum(success) / len(success) if success else 0.0)


def runs_under(root: Path) -> list[RunState]:
    """Every run directory (config.yaml + metrics) under `root`, sorted."""
    if not root.is_dir():
        raise ArchiveError(f"{root} is not a directory of runs")
    found = {p.parent for name in METRICS_NAMES for p in root.rglob(name)}
    return [s for run in sorted(found) if (s := _state(run, root)) is not None]


def _best_finished(states: list[RunState]) -> set[Path]:
    best: dict[str, RunState] = {}
    for s in states:
        if s.finished and (s.formulation not in best or s.final_success > best[s.formulation].final_success):
            best[s.formulation] = s
    return {s.rel for s in best.values()}


def save(runs_root: Path, archive: Path, only: set[Path] | None = None) -> list[str]:
    """Archive every run under runs_root (or those of `only`, paths below it) that is newer than its archived
    copy; returns a line per run."""
    states = [s for s in runs_under(runs_root) if only is None or s.rel in only]
    if archive.exists() and not archive.is_dir():
        raise ArchiveError(f"--archive {archive} is a file, not a folder")
    archived = {s.rel: s for s in (runs_under(archive) if archive.is_dir() else [])}
    merged = {**archived, **{s.rel: s for s in states if s.rel not in archived or s.rows >= archived[s.rel].rows}}
    keep_final = _best_finished(list(merged.values()))
    lines = []
    for s in states:
        if s.rel in archived and archived[s.rel].rows > s.rows:
            lines.append(f"kept the archive's {s.rel} ({archived[s.rel].rows} rows; here {s.rows})")
            continue
        lines.append(_save_run(s, archive / s.rel, keep_final=s.rel in keep_final))
    for rel, s in archived.items():  # a finished run that lost its place as the best gives its checkpoint up
        if rel not in {x.rel for x in states} and s.finished and rel not in keep_final:
            _drop_checkpoints(s.path)
    write_progress(archive)
    return lines


def _drop_checkpoints(run: Path) -> None:
    """Remove an archived run's checkpoints, and say so in its archive record (progress.md reads it)."""
    dropped = [ckpt for _, ckpt in R.checkpoints(run)]
    for ckpt in dropped:
        ckpt.unlink()
    record_path = run / ARCHIVE_RECORD
    if dropped and record_path.is_file():
        record = yaml.safe_load(record_path.read_text())
        record["checkpoint"] = None
        record_path.write_text(yaml.safe_dump(record, sort_keys=False))


def _save_run(s: RunState, target: Path, keep_final: bool) -> str:
    target.mkdir(parents=True, exist_ok=True)
    for name in KEPT_FILES:
        if name == EXPLORATION_FILE and (s.path / name).is_file():
            exploration.load(s.path / name).save(target / name)  # in the current, compact format
        elif (s.path / name).is_file():
            shutil.copy2(s.path / name, target / name)
    write_metrics_archive(metrics_text(metrics_file(s.path)), target)  # lossless, column-wise
    latest = R.latest_checkpoint(s.path)
    keep = latest if latest is not None and (not s.finished or keep_final) else None
    for _, old in R.checkpoints(target):
        if keep is None or old.name != keep.name:
            old.unlink()
    if keep is not None and s.finished:
        # A finished run is played, evaluated and diagnosed, not trained on: its checkpoint is kept slim.
        if not (target / keep.name).exists() or not moments_dropped(target / keep.name):
            write_without_moments(keep, target / keep.name)
    elif keep is not None and not (target / keep.name).exists():
        shutil.copy2(keep, target / keep.name)  # whole: train --resume continues from it
    cfg = yaml.safe_load((s.path / R.CONFIG_FILE).read_text())
    record = {"iterations": s.rows, "max_iterations": s.max_iterations, "finished": s.finished,
              f"final_success_last{FINAL_WINDOW}": round(s.final_success, 4),
              "torch_threads": cfg["run"]["torch_threads"], "mujoco_threads": cfg["env"]["sim"]["nthread"],
              "checkpoint": keep.name if keep is not None else None}
    (target / ARCHIVE_RECORD).write_text(yaml.safe_dump(record, sort_keys=False))
    return f"saved {s.rel}: {s.rows}/{s.max_iterations} iterations" + (f", {keep.name}" if keep else "")


def restore(archive: Path, runs_root: Path, only: set[Path] | None = None) -> list[str]:
    """Copy back each archived run (or those of `only`) that is missing under runs_root or lags behind;
    returns a line per run."""
    if not archive.is_dir():
        raise ArchiveError(f"--archive {archive} is not a folder (an archive made by `grid_archive save`)")
    local = {s.rel: s for s in (runs_under(runs_root) if runs_root.is_dir() else [])}
    lines = []
    for s in runs_under(archive):
        if only is not None and s.rel not in only:
            continue
        here = local.get(s.rel)
        if here is not None and here.rows >= s.rows:
            continue
        target = runs_root / s.rel
        if target.exists():
            shutil.rmtree(target)  # it lags behind the archive: the archive's copy replaces it whole
        shutil.copytree(s.path, target, ignore=shutil.ignore_patterns(ARCHIVE_RECORD))
        inflate_metrics(target)
        if s.finished:  # ablate counts it complete (its ONNX export is not archived)
            kept = R.latest_checkpoint(target)
            (target / FINISHED_MARKER).write_text(f"finished; restored from {archive} with "
                                                  f"{kept.name if kept else 'no checkpoint'}\n")
        lines.append(f"restored {s.rel}: {s.rows}/{s.max_iterations} iterations"
                     + ("" if here is None else f" (here {here.rows})"))
    return lines


def write_progress(archive: Path) -> Path:
    """progress.md: one row per archived run."""
    rows = ["| run | iterations | final success (last 10) | threads (torch / MuJoCo) | checkpoint kept |",
            "|---|---|---|---|---|"]
    for s in runs_under(archive):
        rec = yaml.safe_load((s.path / ARCHIVE_RECORD).read_text()) if (s.path / ARCHIVE_RECORD).is_file() else {}
        rows.append(f"| {s.rel} | {s.rows} / {s.max_iterations}{'' if s.finished else ' (unfinished)'} | "
                    f"{100 * s.final_success:.1f}% | "
                    f"{rec.get('torch_threads', '?')} / {rec.get('mujoco_threads', '?')} "
                    f"| {rec.get('checkpoint') or '-'} |")
    path = archive / "progress.md"
    path.write_text("# Archived grid runs\n\nWritten by `python -m curiosity_rl.grid_archive save`; "
                    "the report (`python -m curiosity_rl.report`) draws the figures from the same folder.\n\n"
                    + "\n".join(rows) + "\n")
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.grid_archive", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("save", "restore"))
    parser.add_argument("--runs", type=Path, required=True, help="the grid's --out (e.g. runs/fig4)")
    parser.add_argument("--archive", type=Path, required=True, help="the archive (e.g. docs/results/fig4)")
    args = parser.parse_args(argv)
    try:
        lines = save(args.runs, args.archive) if args.action == "save" else restore(args.archive, args.runs)
    except ArchiveError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print("\n".join(lines) or "nothing to do")
    return 0


if __name__ == "__main__":
    sys.exit(main())
