"""CSV logging for rsl_rl, no tensorboard: `metrics.csv` with one row per learning iteration.

`CsvLogWriter` is an rsl_rl `LogWriter` (plugged in as cfg["logger"] = {"class_name":
"curiosity_rl.csv_logging:CsvLogWriter"}); it collects the scalars rsl_rl logs for an iteration.
`ProgressLogger` replaces rsl_rl's console block by one progress line and closes each CSV row.
"""

from __future__ import annotations

import contextlib
import csv
import datetime
import io
import lzma
import os
import time
from pathlib import Path

from rsl_rl.utils.log_writer import LogWriter
from rsl_rl.utils.logger import Logger

from curiosity_rl import metrics_columns

FIXED_COLUMNS = ("iteration", "env_steps", "wall_s")
METRICS_FILE = "metrics.csv"
METRICS_ARCHIVE = "metrics.columns.xz"  # an archived run's metrics, column-wise and lossless (metrics_columns.py)
TEXT_ARCHIVE = "metrics.csv.xz"  # the CSV text xz-compressed: older archives, and tables the columns cannot keep
ARCHIVE_NAMES = (METRICS_ARCHIVE, TEXT_ARCHIVE)
METRICS_NAMES = (METRICS_FILE, *ARCHIVE_NAMES)  # every name a run's metrics may have


class CsvLogWriter(LogWriter):
    """Appends one row per iteration to `<log_dir>/metrics.csv`, flushed at once.

    A column that appears mid-run (a term logged only once its first episode ended) makes the writer
    rewrite the file with the widened header, atomically, so earlier rows keep their values.
    """

    def __init__(self, log_dir: str, **kwargs):
        if kwargs:
            raise ValueError(f"CsvLogWriter takes no options, got {sorted(kwargs)}")
        Path(log_dir).mkdir(parents=True, exist_ok=True)
        self.path = Path(log_dir) / METRICS_FILE
        self.columns: list[str] = list(FIXED_COLUMNS)
        self.row: dict[str, float] = {}
        if self.path.exists():
            with self.path.open(newline="") as f:
                header = next(csv.reader(f), None)
            if header:
                self.columns = header

    def add_scalar(self, tag: str, scalar_value, global_step: int) -> None:
        if tag.endswith("/time"):  # rsl_rl's wall-clock-indexed duplicates of per-iteration values
            return
        self.row[tag] = float(scalar_value)

    def end_iteration(self, iteration: int, env_steps: int, wall_s: float) -> dict:
        """Write the collected row; returns it."""
        row = {"iteration": iteration, "env_steps": env_steps, "wall_s": round(wall_s, 3), **self.row}
        self.row = {}
        new_columns = [key for key in row if key not in self.columns]
        if new_columns:
            self.columns += new_columns
            self._rewrite_with_header()
        write_header = not self.path.exists() or self.path.stat().st_size == 0
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.columns)
            if write_header:
                writer.writeheader()
            writer.writerow(row)
            f.flush()
            os.fsync(f.fileno())
        return row

    def _rewrite_with_header(self) -> None:
        if self.path.exists():
            self._replace_rows(read_metrics(self.path))

    def _replace_rows(self, rows: list[dict]) -> None:
        """Rewrite the file with the current header and these rows, atomically."""
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.columns)
            writer.writeheader()
            writer.writerows(rows)
        os.replace(tmp, self.path)

    def truncate_after(self, iteration: int) -> int:
        """Drop rows newer than `iteration` (work lost since that checkpoint); returns how many."""
        if not self.path.exists():
            return 0
        rows = read_metrics(self.path)
        kept = [r for r in rows if int(float(r["iteration"])) <= iteration]
        if len(kept) != len(rows):
            self._replace_rows(kept)
        return len(rows) - len(kept)

    def last_wall_s(self) -> float:
        rows = read_metrics(self.path) if self.path.exists() else []
        return float(rows[-1]["wall_s"]) if rows else 0.0


def _resolved(path: str | Path) -> Path:
    """`path`, or for a `metrics.csv` that is absent its archive (metrics.columns.xz, metrics.csv.xz) where
    there is one."""
    path = Path(path)
    if not path.exists() and path.name == METRICS_FILE:
        for name in ARCHIVE_NAMES:
            if (path.parent / name).exists():
                return path.parent / name
    return path


def metrics_file(run_dir: str | Path) -> Path | None:
    """A run's metrics: `metrics.csv` while it trains, its archive once archived; None if neither."""
    path = _resolved(Path(run_dir) / METRICS_FILE)
    return path if path.exists() else None


def find_metrics(root: str | Path) -> list[Path]:
    """Every run directory under `root` (itself included) holding metrics, plain or archived, sorted."""
    root = Path(root)
    found = {p.parent for name in METRICS_NAMES for p in root.rglob(name)}
    return sorted(found)


def metrics_text(path: str | Path, _chain: tuple[Path, ...] = ()) -> str:
    """The CSV text of a metrics.csv or of either archive (byte for byte the text that was archived); an
    archive that shares its first rows with another run's reads them from there (its base, named by a path
    relative to the archive's folder)."""
    path = _resolved(path)
    if path.name.endswith(".columns.xz"):
        chain = (*_chain, path.resolve())

        def read_base(reference: str) -> str:
            base = _resolved(path.parent / reference)
            if base.resolve() in chain:
                raise metrics_columns.CodecError(f"{path}: its bases form a cycle through {base}")
            if not base.exists():
                raise FileNotFoundError(f"{path} starts with the rows of {base}, which is missing")
            return metrics_text(base, chain)

        return metrics_columns.decode(path.read_bytes(), read_base)
    if path.suffix == ".xz":
        with lzma.open(path, "rt", newline="") as f:
            return f.read()
    with path.open(newline="") as f:
        return f.read()


def read_metrics(path: str | Path) -> list[dict]:
    """Rows of a metrics.csv (or of its lossless archive) as dicts of strings."""
    return list(csv.DictReader(io.StringIO(metrics_text(path), newline="")))


def write_metrics_archive(text: str, run_dir: str | Path, base: str | Path | None = None) -> Path:
    """Write `text` (a metrics.csv's) as the run's archive, column-wise where the columns keep it exactly,
    else as xz-compressed text; an archive of the other name is removed. Returns the archive.

    base: another run's metrics (a run directory or its metrics file) whose first rows `text` starts with
    (a fork's parent): only the rows after them are stored, and the archive reads the rest from there."""
    run_dir = Path(run_dir)
    shared = None
    if base is not None:
        base_file = metrics_file(base) if Path(base).is_dir() else _resolved(base)
        if base_file is None or not base_file.exists():
            raise FileNotFoundError(f"base metrics {base}: no metrics.csv or archive there")
        # named as the base's metrics.csv: it reads the base's archive as well, and its plain file after a resume
        shared = (os.path.relpath(base_file.parent / METRICS_FILE, run_dir), metrics_text(base_file))
        try:
            count = metrics_columns.shared_rows(text, shared[1])
        except metrics_columns.CodecError:
            count = None  # a table the columns cannot keep at all: kept whole as text below
        if count == 0:
            raise ValueError(f"base metrics {base_file}: the table does not start with any of its rows "
                             "(a base must be the run this one was forked or extended from)")
    try:
        target, blob = run_dir / METRICS_ARCHIVE, metrics_columns.encode(text, shared)
    except metrics_columns.CodecError:
        target, blob = run_dir / TEXT_ARCHIVE, lzma.compress(text.encode("utf-8"), preset=metrics_columns.PRESET)
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_bytes(blob)
    os.replace(tmp, target)
    for name in ARCHIVE_NAMES:
        if name != target.name:
            (run_dir / name).unlink(missing_ok=True)
    return target


def compress_metrics(run_dir: str | Path) -> Path:
    """Replace a run's metrics.csv by its lossless archive (the archive's form); returns the archive."""
    source = Path(run_dir) / METRICS_FILE
    target = write_metrics_archive(metrics_text(source), run_dir)
    source.unlink()
    return target


def inflate_metrics(run_dir: str | Path) -> Path:
    """Give an archived run a plain metrics.csv again (train.py appends to it on --resume)."""
    run_dir = Path(run_dir)
    target = run_dir / METRICS_FILE
    source = metrics_file(run_dir)
    if target.exists() or source is None:
        return target
    tmp = target.with_name(target.name + ".tmp")
    with tmp.open("w", newline="") as f:
        f.write(metrics_text(source))
    os.replace(tmp, target)
    source.unlink()
    return target


def copy_metrics_upto(source_run: str | Path, target_run: str | Path, iteration: int) -> bool:
    """Write target_run/metrics.csv with the source run's rows (plain or archived) up to `iteration`, under
    the source's header; False if the source has no metrics."""
    source = metrics_file(source_run)
    if source is None:
        return False
    reader = csv.DictReader(io.StringIO(metrics_text(source), newline=""))
    columns = list(reader.fieldnames or FIXED_COLUMNS)
    rows = [r for r in reader if int(float(r["iteration"])) <= iteration]
    writer = CsvLogWriter(str(target_run))
    writer.columns = columns
    writer._replace_rows(rows)
    return True


def logged_column(path: str | Path, column: str) -> dict[int, float | None]:
    """{iteration: value} of one metrics.csv column; None where the row has no value (nothing logged then).
    An absent file gives {}."""
    if not _resolved(path).exists():
        return {}
    return {int(float(row["iteration"])): (float(row[column]) if row.get(column) not in (None, "") else None)
            for row in read_metrics(path)}


def missing_iterations(path: str | Path, upto: int) -> list[int]:
    """Iterations 0..upto that have no row in a metrics.csv (all of them if the file is absent)."""
    logged = set(logged_column(path, "iteration"))
    return [it for it in range(upto + 1) if it not in logged]


def _ranges(values: list[int]) -> str:
    """[2, 3, 4, 9] -> '2-4, 9'."""
    parts, start = [], None
    for i, v in enumerate(values):
        if start is None:
            start = v
        if i + 1 == len(values) or values[i + 1] != v + 1:
            parts.append(f"{start}-{v}" if v > start else f"{v}")
            start = None
    return ", ".join(parts)


def check_rows_before(path: str | Path, checkpoint_iteration: int) -> None:
    """Refuse to resume a run whose metrics.csv lacks rows before its checkpoint: the resumed run would
    go on with a silent gap in its curves and in the gated schedule's replay."""
    missing = missing_iterations(path, checkpoint_iteration)
    if missing:
        raise ValueError(
            f"--resume: {path} lacks the rows of iterations {_ranges(missing)}, before the checkpoint "
            f"model_{checkpoint_iteration}.pt; restore the file (an archived metrics.csv), or resume from a "
            f"checkpoint before the gap by moving the later model_<it>.pt files away")


class ProgressLogger(Logger):
    """rsl_rl's Logger with one console line per iteration and a CSV row per iteration."""

    def __init__(self, *args, label: str = "", wall_offset_s: float = 0.0, recorder=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.recorder = recorder  # exploration.ExplorationRecorder, or None
        self.stop_signals = None  # run_dir.StopSignals: holds a stop signal while a row is written
        self.last_logged_iteration: int | None = None
        # Record the git state of this project rather than that of the installed rsl_rl.
        self.git_status_repos = [str(Path(__file__).resolve().parent)]
        self.label = label
        self.wall_offset_s = wall_offset_s
        self.start_time = time.time()

    def process_env_step(self, *args, **kwargs) -> None:
        super().process_env_step(*args, **kwargs)
        if self.recorder is not None:
            self.recorder.on_step()

    def log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float, **kwargs) -> None:
        if self.writer is None:
            return
        with self.stop_signals.held() if self.stop_signals is not None else contextlib.nullcontext():
            self._log(it, start_it, total_it, collect_time, learn_time, **kwargs)

    def _log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float, **kwargs) -> None:
        with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl's multi-line block
            super().log(it=it, start_it=start_it, total_it=total_it, collect_time=collect_time,
                        learn_time=learn_time, **kwargs)
        steps_per_it = self.cfg["num_steps_per_env"] * self.num_envs * self.gpu_world_size
        wall = self.wall_offset_s + time.time() - self.start_time
        row = self.writer.end_iteration(it, env_steps=(it + 1) * steps_per_it, wall_s=wall)
        if self.recorder is not None:  # after the row: a snapshot never runs ahead of the metrics
            self.recorder.end_iteration(it)
        self.last_logged_iteration = it
        done = it + 1 - start_it
        eta = (time.time() - self.start_time) / done * (total_it - start_it - done)

        def fmt(key: str, spec: str = ".3f") -> str:
            return format(row[key], spec) if key in row else "-"

        print(f"{self.label} it {it + 1}/{total_it} | reward {fmt('Train/mean_reward', '.2f')} | "
              f"success {fmt('Metrics/success_rate', '.2f')} | intrinsic {fmt('Rnd/mean_intrinsic_reward')} | "
              f"standing {fmt('Metrics/standing_fraction', '.2f')} | "
              f"{steps_per_it / (collect_time + learn_time):,.0f} steps/s "
              f"(collect {collect_time:.1f} s, learn {learn_time:.1f} s) | "
              f"ETA {datetime.timedelta(seconds=int(eta))}", flush=True)
