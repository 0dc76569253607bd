"""Run a grid of training runs (reward formulations x intrinsic weights x seeds) on a local process pool
or on Ray: `python -m curiosity_rl.ablate --task push_door --rewards curiosity,sparse --cw 100 --seeds 1-3
--max-iterations 300 --out runs/ablation`.

Every grid point is one `python -m curiosity_rl.train` run with its deterministic directory under --out.
The launcher is resumable and loss-free: complete runs are skipped, interrupted ones resume from their
last checkpoint, a failed run is retried once (resuming) and then reported with the tail of its log, and
train.py itself never overwrites a run. Ctrl-C stops the runs with SIGTERM, which makes each save a
checkpoint; the same command continues the grid.

Backends: `local` runs --workers processes at once, each with --threads torch and MuJoCo threads; `ray`
submits each run as a Ray task needing --threads CPUs, to a local Ray or to the cluster at --address
(--out must then be on a filesystem the workers share, and curiosity_rl installed on them); `slurm`
submits each run as its own sbatch job (curiosity_rl/slurm.py; --detach submits and exits, the same command
later collects).
"""

from __future__ import annotations

import argparse
import csv
import fcntl
import os
import signal
import subprocess
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from curiosity_rl import run_dir as R
from curiosity_rl import slurm as S
from curiosity_rl.csv_logging import metrics_file, read_metrics

FINAL_WINDOW = 10  # iterations averaged into a run's final success rate (the status table, the report)
INTERRUPTED_CODES = (130, -signal.SIGINT, -signal.SIGTERM)  # train.py exits 130 after saving a checkpoint
RAY_HINT = "pip install -e \".[ray]\""


class AblationError(ValueError):
    """A grid or backend request that cannot run, with what is accepted."""


def parse_int_list(text: str, flag: str) -> list[int]:
    """'1-3,7' -> [1, 2, 3, 7]."""
    values: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part[1:]:
                lo, hi = (int(v) for v in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                values.extend(range(lo, hi + 1))
            else:
                values.append(int(part))
        except ValueError:
            raise AblationError(f"{flag}: {part!r} is not an integer or a range like 1-10 (got {text!r})") from None
    if len(set(values)) != len(values):
        raise AblationError(f"{flag}: {text!r} repeats a value")
    return values


def parse_float_list(text: str, flag: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise AblationError(f"{flag}: expected comma-separated numbers like 50,100,200, got {text!r}") from None
    if any(v <= 0 for v in values):
        raise AblationError(f"{flag}: intrinsic weights must be > 0, got {text!r}")
    return values


@dataclass
class GridRun:
    """One grid point: the train.py arguments and where its results live."""

    task: str
    reward: str
    cw: float | None
    seed: int
    train_args: list[str]
    run_dir: Path
    max_iterations: int
    threads: int = 1
    attempts: int = 0
    status: str = "pending"  # pending | running | done | failed
    log_path: Path = field(default=Path())

    @property
    def name(self) -> str:
        return f"{self.task}/{self.run_dir.name}"

    def progress(self) -> tuple[int, float]:
        """(iterations logged, wall seconds of the last one) from its metrics.csv; (0, 0) before any."""
        path = metrics_file(self.run_dir)
        if path is None:
            return 0, 0.0
        rows = read_metrics(path)
        if not rows:
            return 0, 0.0
        return int(float(rows[-1]["iteration"])) + 1, float(rows[-1]["wall_s"])

    def is_complete(self) -> bool:
        """All its iterations are logged and the final policy exported."""
        done = (self.run_dir / R.POLICY_FILE).exists() or (self.run_dir / R.FINISHED_MARKER).exists()
        return self.progress()[0] >= self.max_iterations and done  # FINISHED: restored from a grid archive

    def command(self) -> list[str]:
        resume = ["--resume"] if (self.run_dir / R.CONFIG_FILE).exists() else []
        return [sys.executable, "-m", "curiosity_rl.train", *self.train_args, *resume]


def build_grid(args: argparse.Namespace) -> list[GridRun]:
    """The grid's runs, each validated by resolving its config exactly as train.py will."""
    from curiosity_rl import train as T

    rewards = [r.strip() for r in args.rewards.split(",")]
    unknown = sorted(set(rewards) - set(T.REWARDS))
    if unknown:
        raise AblationError(f"--rewards: unknown formulations {unknown}; accepted: {list(T.REWARDS)}")
    if len(set(rewards)) != len(rewards):
        raise AblationError(f"--rewards: {args.rewards!r} repeats a formulation")
    weights = parse_float_list(args.cw, "--cw") if args.cw else [None]
    seeds = parse_int_list(args.seeds, "--seeds")
    if args.workers < 1 or args.threads < 1:
        raise AblationError(f"--workers and --threads must be >= 1, got {args.workers} and {args.threads}")
    grid = []
    for reward in rewards:
        for cw in (weights if reward == "curiosity" else [None]):
            for seed in seeds:
                train_args = ["--task", args.task, "--reward", reward, "--seed", str(seed), "--run-dir", str(args.out),
                              "--profile", args.profile]
                if cw is not None:
                    train_args += ["--cw", f"{cw:g}"]
                if args.max_iterations is not None:
                    train_args += ["--max-iterations", str(args.max_iterations)]
                if args.num_envs is not None:
                    train_args += ["--num-envs", str(args.num_envs)]
                for overlay in args.overlay:
                    train_args += ["--overlay", overlay]
                for item in args.set:
                    train_args += ["--set", item]
                train_args += ["--set", f"run.torch_threads={args.threads}", "--set", f"env.sim.nthread={args.threads}"]
                cfg = T.resolve_config(T.build_parser().parse_args(train_args))  # raises on a bad --set
                run_dir = Path(args.out) / args.task / R.run_name(reward, cfg)
                resolved_cw = float(cfg["rnd"]["weight"]) if reward == "curiosity" else None  # the default when no --cw
                run = GridRun(args.task, reward, resolved_cw, seed, train_args, run_dir,
                              int(cfg["run"]["max_iterations"]), threads=args.threads)
                run.log_path = Path(args.out) / "logs" / args.task / f"{run_dir.name}.log"
                grid.append(run)
    return grid


# ---------------------------------------------------------------------------------------------- backends
class LocalBackend:
    """Each run is a child process of this launcher."""

    def __init__(self):
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, run: GridRun) -> None:
        run.log_path.parent.mkdir(parents=True, exist_ok=True)
        log = run.log_path.open("a")
        log.write(f"=== attempt {run.attempts} at {time.strftime('%Y-%m-%d %H:%M:%S')}: "
                  f"{' '.join(run.command()[1:])}\n")
        log.flush()
        env = dict(os.environ, OMP_NUM_THREADS=str(run.threads))
        self.procs[run.name] = subprocess.Popen(run.command(), stdout=log, stderr=subprocess.STDOUT, env=env)
        log.close()

    def poll(self, run: GridRun) -> int | None:
        rc = self.procs[run.name].poll()
        if rc is not None:
            del self.procs[run.name]
        return rc

    def stop_all(self, timeout_s: float = 120.0) -> None:
        for proc in self.procs.values():
            proc.send_signal(signal.SIGTERM)  # train.py saves a checkpoint on SIGTERM
        deadline = time.time() + timeout_s
        for proc in self.procs.values():
            try:
                proc.wait(timeout=max(1.0, deadline - time.time()))
            except subprocess.TimeoutExpired:
                proc.kill()


def _train_in_ray_worker(command: list[str], log_path: str) -> int:
    """A Ray task: one training run as a subprocess of the worker, logging to the shared --out."""
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "a") as log:
        log.write(f"=== ray task at {time.strftime('%Y-%m-%d %H:%M:%S')}: {' '.join(command[1:])}\n")
        log.flush()
        command = [sys.executable, *command[1:]]  # the worker's interpreter
        proc = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        try:
            return proc.wait()
        except BaseException:  # ray.cancel: let the run save its checkpoint
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=120)
            raise


class RayBackend:
    """Each run is a Ray task with a CPU need of --threads; Ray places them on its nodes."""

    def __init__(self, address: str | None, cpus_per_run: int, num_cpus: int | None = None):
        try:
            import ray
        except ImportError:
            raise AblationError(f"--backend ray needs Ray, which is not installed: {RAY_HINT}") from None
        self.ray = ray
        if not ray.is_initialized():
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(num_cpus=num_cpus, log_to_driver=False, include_dashboard=False)
        self.task = ray.remote(num_cpus=cpus_per_run, max_retries=0)(_train_in_ray_worker)
        self.refs: dict[str, object] = {}

    def start(self, run: GridRun) -> None:
        self.refs[run.name] = self.task.remote(run.command(), str(run.log_path.resolve()))

    def poll(self, run: GridRun) -> int | None:
        ref = self.refs[run.name]
        ready, _ = self.ray.wait([ref], timeout=0)
        if not ready:
            return None
        del self.refs[run.name]
        try:
            return int(self.ray.get(ref))
        except Exception as err:  # a worker that died, a task that raised
            with run.log_path.open("a") as log:
                log.write(f"ray task failed: {err}\n")
            return 1

    def stop_all(self, timeout_s: float = 120.0) -> None:
        for ref in self.refs.values():
            self.ray.cancel(ref)
        deadline = time.time() + timeout_s
        refs = list(self.refs.values())
        while refs and time.time() < deadline:
            _, refs = self.ray.wait(refs, num_returns=len(refs), timeout=1.0)


# ---------------------------------------------------------------------------------------------- scheduling
def log_tail(path: Path, lines: int = 15) -> str:
    if not path.exists():
        return "(no log)"
    return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])


def final_success(run_dir: Path, window: int = FINAL_WINDOW) -> float:
    """Mean success rate over the last `window` logged iterations (nan without any)."""
    path = run_dir / R.METRICS_FILE
    if not path.exists():
        return float("nan")
    values = [float(r["Metrics/success_rate"]) for r in read_metrics(path) if r.get("Metrics/success_rate")]
    return sum(values[-window:]) / len(values[-window:]) if values else float("nan")


def eta_seconds(grid: list[GridRun], workers: int) -> float | None:
    """Remaining iterations times the mean seconds per iteration seen so far, shared over the workers."""
    seen = [run.progress() for run in grid]
    per_iteration = [wall / its for its, wall in seen if its > 0 and wall > 0]
    if not per_iteration:
        return None
    remaining = sum(max(0, run.max_iterations - its) for run, (its, _) in zip(grid, seen)
                    if run.status in ("pending", "running"))
    active = max(1, min(workers, sum(run.status in ("pending", "running") for run in grid)))
    return remaining * (sum(per_iteration) / len(per_iteration)) / active


def status_counts(grid: list[GridRun]) -> str:
    counts = {s: sum(run.status == s for run in grid) for s in ("done", "running", "failed", "pending")}
    return (f"done {counts['done']} / running {counts['running']} / failed {counts['failed']} / "
            f"remaining {counts['pending']}")


def status_line(grid: list[GridRun], workers: int) -> str:
    eta = eta_seconds(grid, workers)  # reads every run's metrics.csv: only when a line is printed
    eta_text = "?" if eta is None else f"{int(eta // 3600)}:{int(eta % 3600 // 60):02d}:{int(eta % 60):02d}"
    return f"[ablate] {status_counts(grid)} | ETA {eta_text}"


def schedule(grid: list[GridRun], backend, workers: int, retries: int = 1, poll_s: float = 1.0,
             status_every_s: float = 30.0, out=None, on_run_end=None) -> None:
    """Run every pending grid point; returns when all are done or failed. `on_run_end(run)` is called
    whenever a run's process ends (done, failed or interrupted)."""
    out = out or sys.stderr
    for run in grid:
        if run.is_complete():
            run.status = "done"
    queue = deque(run for run in grid if run.status == "pending")
    skipped = len(grid) - len(queue)
    if skipped:
        print(f"[ablate] {skipped} complete run(s) skipped", file=out)
    running: list[GridRun] = []
    last_counts, last_print = "", 0.0
    while queue or running:
        while queue and len(running) < workers:
            run = queue.popleft()
            run.attempts += 1
            run.status = "running"
            backend.start(run)
            running.append(run)
        for run in list(running):
            rc = backend.poll(run)
            if rc is None:
                continue
            running.remove(run)
            if on_run_end is not None:
                on_run_end(run)
            if rc == 0 and run.is_complete():
                run.status = "done"
            elif rc in INTERRUPTED_CODES:  # stopped from outside (Ctrl-C reaches the children too): not a failure
                print(f"[ablate] {run.name} was interrupted (exit {rc}); it will resume", file=out)
                run.status, run.attempts = "pending", run.attempts - 1
                queue.appendleft(run)
            elif run.attempts <= retries:
                print(f"[ablate] {run.name} failed (exit {rc}); retrying from its last checkpoint", file=out)
                run.status = "pending"
                queue.appendleft(run)
            else:
                run.status = "failed"
                print(f"[ablate] {run.name} failed (exit {rc}) after {run.attempts} attempts; log "
                      f"{run.log_path}:\n{log_tail(run.log_path)}", file=out)
        counts = status_counts(grid)
        if counts != last_counts or time.time() - last_print > status_every_s:
            print(status_line(grid, workers), file=out, flush=True)
            last_counts, last_print = counts, time.time()
        if queue or running:
            time.sleep(poll_s)


STATUS_COLUMNS = ["task", "reward", "cw", "seed", "run_dir", "status", "attempts", "iterations",
                  f"final_success_last{FINAL_WINDOW}", "log"]


def write_status(grid: list[GridRun], out_dir: Path) -> Path:
    """Update this grid's rows of <out>/ablation_status.csv, keeping the rows of other grids that share
    --out; under a lock, through a temporary file of this process's own, so that launchers running side
    by side neither lose each other's rows nor collide."""
    path = out_dir / "ablation_status.csv"
    out_dir.mkdir(parents=True, exist_ok=True)
    ours = {str(run.run_dir): [run.task, run.reward, "" if run.cw is None else f"{run.cw:g}", run.seed, run.run_dir,
                               run.status, run.attempts, run.progress()[0], f"{final_success(run.run_dir):.4g}",
                               run.log_path] for run in grid}
    with open(out_dir / "ablation_status.csv.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        rows = []
        if path.exists():
            with path.open(newline="") as f:
                rows = [r for r in csv.reader(f)][1:]
        kept = [r for r in rows if len(r) == len(STATUS_COLUMNS) and r[4] not in ours]
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(STATUS_COLUMNS)
            writer.writerows(sorted(kept + list(ours.values()), key=lambda r: (str(r[0]), str(r[4]))))
        tmp.replace(path)
    return path


def save_to_archive(archive: Path | None, grid: list[GridRun], out_dir: Path,
                    runs: list[GridRun] | None = None) -> None:
    """Save the given runs (default: the whole grid) of --out into the grid archive."""
    if archive is None:
        return
    from curiosity_rl import grid_archive as G

    for line in G.save(out_dir, archive, only={_rel(run, out_dir) for run in (runs or grid)}):
        print(f"[ablate] archive: {line}", file=sys.stderr)


def dry_run(grid: list[GridRun], out_dir: Path, archive: Path | None) -> int:
    """Print what the grid would do, run by run, and the iterations left; writes nothing."""
    counts = {"complete": 0, "resumes": 0, "new": 0}
    left = 0
    print(f"[ablate] dry run: {len(grid)} runs under {out_dir} (nothing is started or written)")
    for run in grid:
        done, _ = run.progress()
        archived = _archived_rows(archive / _rel(run, out_dir)) if archive is not None else 0
        start = max(done, archived)  # ablate restores a run whose archived copy is further along
        if run.is_complete() or (archived >= run.max_iterations > done):
            state, key = f"complete ({max(done, archived)}/{run.max_iterations})", "complete"
        elif start > 0:
            holder = archive / _rel(run, out_dir) if archived > done else run.run_dir
            latest = R.latest_checkpoint(holder)
            state = (f"{start}/{run.max_iterations} logged, resumes from "
                     + (latest.name if latest is not None else "its first checkpoint (none saved yet)"))
            key = "resumes"
        else:
            state, key = f"new (0/{run.max_iterations})", "new"
        counts[key] += 1
        left += 0 if key == "complete" else run.max_iterations - start
        source = f"  [archive: {archived}, here: {done}]" if archive is not None and archived != done else ""
        print(f"  {run.name:40s} {state}{source}")
        if key != "complete":
            command = run.command()[1:]
            if key == "resumes" and "--resume" not in command:
                command.append("--resume")  # restored from the archive first, then resumed
            print(f"      {' '.join(command)}")
    print(f"[ablate] {counts['complete']} complete, {counts['resumes']} to resume, {counts['new']} new; "
          f"{left} iterations to go")
    return 0


def _archived_rows(run_dir: Path) -> int:
    path = metrics_file(run_dir)
    return len(read_metrics(path)) if path is not None else 0


def _rel(run: GridRun, out_dir: Path) -> Path:
    return run.run_dir.relative_to(out_dir)


def build_parser() -> argparse.ArgumentParser:
    from curiosity_rl import train as T
    from curiosity_rl.envs import REGISTRY

    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.ablate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", required=True, choices=sorted(REGISTRY))
    parser.add_argument("--rewards", default="curiosity,sparse,dense",
                        help=f"comma-separated formulations out of {','.join(T.REWARDS)}")
    parser.add_argument("--cw", default=None, help="comma-separated intrinsic weights for curiosity runs "
                                                   "(default: the task YAML's rnd.weight)")
    parser.add_argument("--seeds", default="1-3", help="seeds, e.g. 1-10 or 1,4,7")
    parser.add_argument("--max-iterations", type=int, default=None)
    parser.add_argument("--num-envs", type=int, default=None)
    parser.add_argument("--profile", default="cpu", choices=T.PROFILES)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="passed to every run")
    parser.add_argument("--overlay", action="append", default=[], metavar="YAML",
                        help="experiment overlay passed to every run (repeatable), e.g. an RND ablation")
    parser.add_argument("--archive", type=Path, default=None, metavar="DIR",
                        help="grid archive (curiosity_rl.grid_archive): restore this grid's missing or lagging runs "
                             "from it first, save every run into it when it ends and on exit")
    parser.add_argument("--workers", type=int, default=1, help="runs at once")
    parser.add_argument("--threads", type=int, default=None,
                        help="torch and MuJoCo threads per run (default: CPUs / workers)")
    parser.add_argument("--backend", default="local", choices=("local", "ray", "slurm"))
    parser.add_argument("--address", default=None, help="Ray cluster address (default: start a local Ray)")
    parser.add_argument("--retries", type=int, default=1, help="retries of a failed run")
    parser.add_argument("--out", required=True, help="root of the grid's run directories")
    parser.add_argument("--dry-run", action="store_true",
                        help="list each run's state (complete, resumes at, new; with --archive what the archive "
                             "holds) and its train command, then exit: nothing is started or written")
    S.add_arguments(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.address and args.backend != "ray":
        print("error: --address applies to --backend ray only", file=sys.stderr)
        return 2
    try:
        slurm = S.check_args(args)  # before the --threads default: on SLURM it is --cpus-per-task
        if args.threads is None:
            args.threads = max(1, (os.cpu_count() or 1) // args.workers)
        grid = build_grid(args)
        backend = (LocalBackend() if args.backend == "local" else S.SlurmBackend(slurm, args.retries, grid) if slurm
                   else RayBackend(args.address, args.threads, num_cpus=args.workers * args.threads))
    except (AblationError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    out_dir = Path(args.out)
    if args.archive is not None and args.archive.exists() and not args.archive.is_dir():
        print(f"error: --archive {args.archive} is a file; it names the grid archive's folder", file=sys.stderr)
        return 2
    if args.dry_run:
        return dry_run(grid, out_dir, args.archive)
    if args.archive is not None:
        from curiosity_rl import grid_archive as G

        if args.archive.is_dir():
            for line in G.restore(args.archive, out_dir, only={_rel(run, out_dir) for run in grid}):
                print(f"[ablate] archive: {line}", file=sys.stderr)
    workers = len(grid) if slurm else args.workers  # SLURM: every run is submitted, the cluster paces them
    print(f"[ablate] {len(grid)} runs of {args.task} under {out_dir} on {args.backend} "
          f"({'one job per run' if slurm else f'{workers} at once'}, {args.threads} threads each)", file=sys.stderr)
    if slurm and slurm.detach:
        S.submit_detached(grid, backend)
        write_status(grid, out_dir)
        return 0
    previous = signal.signal(signal.SIGTERM, R.raise_keyboard_interrupt)
    try:
        schedule(grid, backend, workers, retries=args.retries, poll_s=slurm.poll_s if slurm else 1.0,
                 on_run_end=lambda run: save_to_archive(args.archive, grid, out_dir, [run]))
    except S.SlurmError as err:  # sbatch refused a job: the jobs submitted so far are followed by a rerun
        print(f"error: {err}", file=sys.stderr)
        write_status(grid, out_dir)
        return 2
    except KeyboardInterrupt:
        print("[ablate] interrupted: stopping the runs (each saves a checkpoint); rerun the command to continue",
              file=sys.stderr)
        backend.stop_all()
        write_status(grid, out_dir)
        save_to_archive(args.archive, grid, out_dir)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    status = write_status(grid, out_dir)
    save_to_archive(args.archive, grid, out_dir)
    failed = [run.name for run in grid if run.status == "failed"]
    print(f"[ablate] finished: {len(grid) - len(failed)} done, {len(failed)} failed; status table {status}",
          file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
