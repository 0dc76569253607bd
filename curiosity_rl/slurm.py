"""The SLURM backend of `python -m curiosity_rl.ablate ... --backend slurm`: one sbatch job per grid point.

sbatch, squeue and scancel are called directly (no submitit: it needs SLURM accounting, sacct, which small
clusters and test clusters lack). Each grid point gets a readable job script `<out>/slurm/<task>/<run>.sbatch`
whose one command is this module's job loop around the same `python -m curiosity_rl.train` command the
local backend runs; its output goes to the same `<out>/logs/<task>/<run>.log`.

The job loop (`python -m curiosity_rl.slurm --state ... -- <train args>`) makes a job loss-free:
- USR1, sent to the batch shell only `--signal-s` seconds before the time limit (SLURM may send it up to 60 s
  earlier; the job script ignores it until the loop's handler is installed), is forwarded to train.py as
  SIGTERM (train.py saves `model_<it>.pt` and exits 130); SIGTERM, which SLURM sends to every process of the
  job on preemption, is not forwarded (train.py has it already). Either way the loop then requeues the job with
  `scontrol requeue Incomplete $SLURM_JOB_ID` (a cancelled job is no longer incomplete and stays cancelled),
  and the requeued job runs train.py with --resume.
- SIGINT (what `ablate` sends with `scancel --batch` when it is stopped) stops train.py the same way, without
  a requeue.
- A train.py that fails (non-zero, not interrupted) is retried with --resume `--retries` times, then the job
  records `failed` with its log's tail.
The loop writes its verdict to `<out>/slurm/<task>/<run>.state.json`, which the launcher reads.
"""

from __future__ import annotations

import argparse
import json
import os
import pwd
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from hashlib import sha1
from pathlib import Path

INTERRUPTED_CODES = (130, -signal.SIGINT, -signal.SIGTERM)  # train.py exits 130 after saving a checkpoint
TOOLS = ("sbatch", "squeue", "scancel")
# Job states after which a job never runs again; any other state squeue shows counts as queued or running.
FINISHED_STATES = {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL",
                   "DEADLINE", "OUT_OF_MEMORY", "SPECIAL_EXIT", "REVOKED"}
# sbatch options the job script sets itself (or that would break one job per grid point).
# How much earlier than --signal=B:USR1@<s> asks SLURM may send it ("resolution of event handling", man sbatch).
SIGNAL_EARLY_S = 60
RESERVED = {"job-name", "output", "error", "open-mode", "signal", "requeue", "no-requeue", "chdir", "parsable",
            "wrap", "array", "ntasks", "nodes", "input"}
DEDICATED = {"partition": "--partition", "time": "--time", "cpus-per-task": "--cpus-per-task",
             "gpus-per-task": "--gpus-per-task", "mem": "--mem"}
TIME_FORMATS = "minutes, minutes:seconds, hours:minutes:seconds, days-hours, days-hours:minutes or " \
               "days-hours:minutes:seconds (e.g. 90, 4:00:00, 1-12)"


class SlurmError(ValueError):
    """A SLURM request that cannot run, with what is accepted."""


@dataclass
class SlurmOptions:
    partition: str | None = None
    time: str | None = None
    cpus_per_task: int = 1
    gpus_per_task: str | None = None
    mem: str | None = None
    extra: list[tuple[str, str]] = field(default_factory=list)
    signal_s: int = 120
    poll_s: float = 30.0
    detach: bool = False


# ---------------------------------------------------------------------------------------------- options
def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("--backend slurm (one sbatch job per run)")
    group.add_argument("--partition", default=None)
    group.add_argument("--time", default=None, help=f"job time limit: {TIME_FORMATS}")
    group.add_argument("--cpus-per-task", type=int, default=None, help="default: --threads")
    group.add_argument("--gpus-per-task", default=None, help="e.g. 1 or a100:1")
    group.add_argument("--mem", default=None, help="memory per job, e.g. 16G or 4000M")
    group.add_argument("--slurm-arg", action="append", default=[], metavar="KEY=VALUE",
                       help="any other sbatch option as --KEY=VALUE, e.g. account=rl or qos=long (repeatable)")
    group.add_argument("--signal-s", type=int, default=None,
                       help="seconds before the time limit at which a job saves and requeues itself (default 120)")
    group.add_argument("--detach", action="store_true",
                       help="submit the missing jobs and exit; the same command later collects them")
    group.add_argument("--poll-s", type=float, default=None, help="seconds between squeue polls (default 30)")


def check_args(args: argparse.Namespace) -> SlurmOptions | None:
    """The validated SLURM options of --backend slurm (None for another backend, which must not get any);
    sets --threads from --cpus-per-task where it was not given."""
    given = [flag for flag, value in (("--partition", args.partition), ("--time", args.time),
                                      ("--cpus-per-task", args.cpus_per_task), ("--gpus-per-task", args.gpus_per_task),
                                      ("--mem", args.mem), ("--slurm-arg", args.slurm_arg or None),
                                      ("--signal-s", args.signal_s), ("--detach", args.detach or None),
                                      ("--poll-s", args.poll_s)) if value is not None]
    if args.backend != "slurm":
        if given:
            raise SlurmError(f"{', '.join(given)} apply to --backend slurm only (got --backend {args.backend})")
        return None
    if args.workers != 1:
        raise SlurmError("--workers applies to the local and ray backends; on SLURM every run is its own job "
                         "and the cluster decides how many run at once")
    if args.threads is None:
        args.threads = args.cpus_per_task or 1
    opts = SlurmOptions(partition=_checked("--partition", args.partition, r"[A-Za-z0-9_.,-]+", "a partition name"),
                        time=args.time, cpus_per_task=args.cpus_per_task or args.threads,
                        gpus_per_task=_checked("--gpus-per-task", args.gpus_per_task, r"([A-Za-z0-9_.-]+:)?[0-9]+",
                                               "a count or type:count, e.g. 1 or a100:1"),
                        mem=_checked("--mem", args.mem, r"[0-9]+[KMGTkmgt]?",
                                     "a size in megabytes or with a unit K, M, G or T, e.g. 4000, 16G"),
                        extra=parse_slurm_args(args.slurm_arg),
                        signal_s=120 if args.signal_s is None else args.signal_s,
                        poll_s=30.0 if args.poll_s is None else args.poll_s, detach=args.detach)
    if opts.cpus_per_task < 1:
        raise SlurmError(f"--cpus-per-task must be >= 1, got {opts.cpus_per_task}")
    if not 1 <= opts.signal_s <= 65535:
        raise SlurmError(f"--signal-s must be between 1 and 65535 seconds, got {opts.signal_s}")
    if opts.poll_s <= 0:
        raise SlurmError(f"--poll-s must be > 0, got {opts.poll_s}")
    if opts.time is not None and opts.signal_s + SIGNAL_EARLY_S >= parse_time(opts.time):
        raise SlurmError(f"--signal-s {opts.signal_s} plus {SIGNAL_EARLY_S} s must be shorter than the time limit "
                         f"--time {opts.time} ({parse_time(opts.time)} s): SLURM may send the warning up to "
                         f"{SIGNAL_EARLY_S} s earlier than asked (man sbatch), before the job has started training")
    missing = [tool for tool in TOOLS if shutil.which(tool) is None]
    if missing:
        raise SlurmError(f"--backend slurm: {', '.join(missing)} not found on PATH; run on a machine with the "
                         "SLURM client commands (a cluster's login node)")
    return opts


def _checked(flag: str, value: str | None, pattern: str, accepted: str) -> str | None:
    if value is not None and not re.fullmatch(pattern, value):
        raise SlurmError(f"{flag}: {value!r} is not {accepted}")
    return value


def parse_time(text: str) -> int:
    """A SLURM time limit in seconds: '90' -> 5400, '4:00:00' -> 14400, '1-12' -> 129600."""
    match = re.fullmatch(r"(?:(\d+)-)?(\d+)(?::(\d+))?(?::(\d+))?", text.strip())
    if not match:
        raise SlurmError(f"--time: {text!r} is not a SLURM time limit; accepted: {TIME_FORMATS}")
    days, first, second, third = (int(v) if v is not None else None for v in match.groups())
    if days is not None:  # days-hours[:minutes[:seconds]]
        seconds = days * 86400 + first * 3600 + (second or 0) * 60 + (third or 0)
    elif third is not None:  # hours:minutes:seconds
        seconds = first * 3600 + second * 60 + third
    else:  # minutes[:seconds]
        seconds = first * 60 + (second or 0)
    if seconds <= 0:
        raise SlurmError(f"--time: {text!r} is no time at all; accepted: {TIME_FORMATS}")
    return seconds


def parse_slurm_args(items: list[str]) -> list[tuple[str, str]]:
    """['account=rl', 'exclusive='] -> [('account', 'rl'), ('exclusive', '')]; an empty VALUE is a bare flag."""
    pairs = []
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip().lstrip("-")
        if not sep or not re.fullmatch(r"[a-z][a-z0-9-]+", key):
            raise SlurmError(f"--slurm-arg: {item!r} is not KEY=VALUE with KEY a long sbatch option name "
                             "(e.g. account=rl, qos=long, constraint=a100)")
        if key in DEDICATED:
            raise SlurmError(f"--slurm-arg {key}: use {DEDICATED[key]} instead")
        if key in RESERVED:
            raise SlurmError(f"--slurm-arg {key}: ablate sets --{key} itself; not accepted: "
                             f"{', '.join(sorted(RESERVED))}")
        if re.search(r"\s", value):
            raise SlurmError(f"--slurm-arg {key}: the value {value!r} may not contain whitespace "
                             "(it becomes a #SBATCH line)")
        pairs.append((key, value))
    return pairs


# ---------------------------------------------------------------------------------------------- job files
def job_name(run) -> str:
    """Unique per run directory: two grids with other --out never share one."""
    digest = sha1(str(run.run_dir.resolve()).encode()).hexdigest()[:8]
    return f"ablate-{run.task}-{run.run_dir.name}-{digest}"


def job_files(run) -> tuple[Path, Path]:
    """(job script, state file) of a run: <out>/slurm/<task>/<run>.sbatch and .state.json."""
    base = run.run_dir.parent.parent / "slurm" / run.task / run.run_dir.name
    return base.with_suffix(".sbatch"), base.with_suffix(".state.json")


def job_script(run, opts: SlurmOptions, retries: int) -> str:
    """The job script of one grid point: #SBATCH lines, then the job loop around its train command."""
    _, state = job_files(run)
    lines = ["#!/bin/bash",
             f"# {run.name}: one run of a `python -m curiosity_rl.ablate --backend slurm` grid. Loss-free: USR1",
             f"# {opts.signal_s} s before the time limit (or SIGTERM on preemption) saves a checkpoint and",
             "# requeues the job, which then resumes; a failed train.py is retried with --resume.",
             f"#SBATCH --job-name={job_name(run)}",
             f"#SBATCH --output={run.log_path.resolve()}",
             "#SBATCH --open-mode=append",
             f"#SBATCH --chdir={Path.cwd()}",
             f"#SBATCH --signal=B:USR1@{opts.signal_s}",
             "#SBATCH --requeue",
             "#SBATCH --nodes=1",
             "#SBATCH --ntasks=1",
             f"#SBATCH --cpus-per-task={opts.cpus_per_task}"]
    for key, value in (("partition", opts.partition), ("time", opts.time), ("gpus-per-task", opts.gpus_per_task),
                       ("mem", opts.mem), *opts.extra):
        if value is not None:
            lines.append(f"#SBATCH --{key}={value}" if value != "" else f"#SBATCH --{key}")
    command = [sys.executable, "-m", "curiosity_rl.slurm", "--state", str(state.resolve()),
               "--run", str(run.run_dir.resolve()), "--log", str(run.log_path.resolve()),
               "--retries", str(retries), "--", *run.train_args]
    # SLURM may send the warning up to 60 s early (man sbatch): ignored until the job loop has its handler
    # (the ignore survives exec), an early USR1 cannot kill the job before anything is saved.
    lines += ["", f"export OMP_NUM_THREADS={run.threads}", "trap '' USR1",
              "exec " + " \\\n    ".join(_option_lines(command)), ""]
    return "\n".join(lines)


def _option_lines(command: list[str]) -> list[str]:
    """['python', '-m', 'x', '--a', '1', '--b'] -> ['python -m x', '--a 1', '--b']: one option a line."""
    groups: list[list[str]] = [command[:3]]
    for token in command[3:]:
        if token.startswith("-") or len(groups[-1]) > 1 or not groups[-1][0].startswith("-"):
            groups.append([token])
        else:
            groups[-1].append(token)
    return [shlex.join(group) for group in groups]


def read_state(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def write_state(path: Path, **state) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(dict(state, updated=time.strftime("%Y-%m-%d %H:%M:%S")), indent=1))
    tmp.replace(path)  # the launcher never reads half a file


# ---------------------------------------------------------------------------------------------- launcher side
def _slurm(*command: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(list(command), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(list(command), 124, "", f"{command[0]} timed out after {timeout:.0f} s")


class SlurmBackend:
    """ablate's backend interface (start / poll / stop_all) over sbatch, squeue and scancel."""

    def __init__(self, opts: SlurmOptions, retries: int, grid: list):
        self.opts, self.retries = opts, retries
        self.jobs: dict[str, str] = {}  # run name -> job id
        self.queue: dict[str, tuple[str, str]] = {}  # job name -> (job id, state) of the jobs squeue lists
        self.listed_at = 0.0
        self.refresh()  # fails before anything is submitted when the controller does not answer
        if grid:
            self.check(grid[0])

    def check(self, run) -> None:
        """`sbatch --test-only` of a run's job script, read from stdin: an unknown partition or account, or
        more memory or CPUs than a node has, is refused before anything is written or submitted."""
        try:
            done = subprocess.run(["sbatch", "--test-only"], input=job_script(run, self.opts, self.retries),
                                  capture_output=True, text=True, timeout=60)
        except subprocess.TimeoutExpired:
            raise SlurmError("sbatch --test-only timed out after 60 s: is slurmctld answering?") from None
        if done.returncode != 0:
            raise SlurmError(f"sbatch refuses the job script of {run.name}: {(done.stderr or done.stdout).strip()}")

    def refresh(self) -> None:
        """This user's queued and running jobs, from squeue."""
        user = pwd.getpwuid(os.getuid()).pw_name
        done = _slurm("squeue", "--noheader", "--user", user, "--format", "%i|%j|%T")
        if done.returncode != 0:
            raise SlurmError(f"squeue failed (exit {done.returncode}): {(done.stderr or done.stdout).strip()}")
        self.queue = {}
        for line in done.stdout.splitlines():
            job_id, name, state = (line.split("|") + ["", ""])[:3]
            if state.strip() not in FINISHED_STATES:
                self.queue[name.strip()] = (job_id.strip(), state.strip())
        self.listed_at = time.time()

    def queued(self, run) -> tuple[str, str] | None:
        """(job id, state) of the run's job while it is queued or running."""
        return self.queue.get(job_name(run))

    def start(self, run, out=None) -> None:
        """Submit the run's job, unless one of the same name is queued or running: then follow that one."""
        out = out or sys.stderr
        existing = self.queued(run)
        if existing:
            self.jobs[run.name] = existing[0]
            print(f"[ablate] {run.name}: job {existing[0]} is already {existing[1].lower()}; not submitting "
                  "another", file=out)
            return
        script, _ = job_files(run)
        script.parent.mkdir(parents=True, exist_ok=True)
        run.log_path.parent.mkdir(parents=True, exist_ok=True)
        script.write_text(job_script(run, self.opts, self.retries))
        done = _slurm("sbatch", "--parsable", str(script))
        if done.returncode != 0:
            raise SlurmError(f"sbatch {script} failed (exit {done.returncode}): "
                             f"{(done.stderr or done.stdout).strip()}")
        job_id = done.stdout.strip().split(";")[0]
        self.jobs[run.name] = job_id
        self.queue[job_name(run)] = (job_id, "PENDING")
        with run.log_path.open("a") as log:
            log.write(f"=== submitted as slurm job {job_id} at {time.strftime('%Y-%m-%d %H:%M:%S')}: {script}\n")

    def poll(self, run) -> int | None:
        """None while the run's job is queued or running; then its exit: 0 done, 130 stopped, else failed."""
        if time.time() - self.listed_at > 0.5:  # one squeue per scheduling round, not one per run
            try:
                self.refresh()
            except SlurmError as err:  # a busy controller: ask again next round
                print(f"[ablate] {err}; retrying", file=sys.stderr)
                return None
        job_id = self.jobs[run.name]
        if self.queued(run) and self.queued(run)[0] == job_id:
            return None
        del self.jobs[run.name]
        state = read_state(job_files(run)[1])
        if state.get("job_id") == job_id and state.get("state") == "done":
            return 0
        if state.get("job_id") == job_id and state.get("state") == "failed":
            run.attempts = max(run.attempts, int(state.get("train_attempts", 1)), self.retries + 1)  # retried in-job
            return int(state.get("rc") or 1)
        if state.get("job_id") == job_id and state.get("state") == "stopped":
            return 130
        with run.log_path.open("a") as log:  # killed, timed out without the warning, cancelled, node failure
            log.write(f"slurm job {job_id} ended without finishing the run (last recorded state: "
                      f"{state.get('state', 'none')}); see `scontrol show job {job_id}` while SLURM remembers it\n")
        return 1

    def stop_all(self, timeout_s: float = 120.0) -> None:
        """Running jobs get SIGINT in their batch shell (train.py saves; no requeue); queued ones are cancelled."""
        self.refresh()
        running = [job_id for job_id, state in self.queue.values() if job_id in self.jobs.values()
                   and state not in ("PENDING",)]
        pending = [job_id for job_id, state in self.queue.values() if job_id in self.jobs.values()
                   and state == "PENDING"]
        if running:
            _slurm("scancel", "--batch", "--signal=INT", *running)
        if pending:
            _slurm("scancel", *pending)
        deadline = time.time() + timeout_s
        while time.time() < deadline and any(job_id in self.jobs.values() for job_id, _ in self.queue.values()):
            time.sleep(1.0)
            self.refresh()


def submit_detached(grid: list, backend: SlurmBackend, out=None) -> None:
    """--detach: report what finished since the last call, submit what is missing or failed, and return."""
    out = out or sys.stderr
    submitted = following = 0
    for run in grid:
        if run.is_complete():
            run.status = "done"
            continue
        state = read_state(job_files(run)[1])
        if not backend.queued(run) and state.get("state") == "failed":
            from curiosity_rl.ablate import log_tail
            print(f"[ablate] {run.name} failed in job {state.get('job_id')} (exit {state.get('rc')}); "
                  f"submitting it again. Log {run.log_path}:\n{log_tail(run.log_path)}", file=out)
        queued = backend.queued(run)
        backend.start(run, out=out)
        if queued:
            following += 1
        else:
            submitted, run.attempts = submitted + 1, 1
        run.status = "running" if queued and queued[1] != "PENDING" else "pending"
    done = sum(run.status == "done" for run in grid)
    print(f"[ablate] {done} run(s) complete, {following} job(s) already queued or running, {submitted} submitted; "
          "rerun the same command to collect", file=out)


# ---------------------------------------------------------------------------------------------- the job's loop
class _JobLoop:
    """Runs train.py inside the job, forwarding the stop signals once, and records the outcome."""

    def __init__(self, state_path: Path, run_dir: Path, log: Path, retries: int, train_args: list[str]):
        self.state_path, self.run_dir, self.log, self.retries = state_path, run_dir, log, retries
        self.train_args = train_args
        self.job_id = os.environ.get("SLURM_JOB_ID", "")
        previous = read_state(state_path)
        # Train attempts count across requeues of the same job.
        self.attempts = int(previous.get("train_attempts", 0)) if previous.get("job_id") == self.job_id else 0
        self.stop_signal: int | None = None
        self.forwarded = False
        self.child: subprocess.Popen | None = None

    def on_signal(self, signum, frame) -> None:
        if self.stop_signal is None:
            self.stop_signal = signum
            print(f"[slurm job {self.job_id}] got {signal.Signals(signum).name}", flush=True)
        self.forward()

    def forward(self) -> None:
        """USR1 and SIGINT reach the batch shell only: pass them on to train.py as one SIGTERM. SIGTERM (time
        limit, preemption, scancel) reaches every process of the job, train.py too, and a second SIGTERM would
        interrupt its checkpoint save."""
        if (self.stop_signal in (signal.SIGUSR1, signal.SIGINT) and not self.forwarded and self.child is not None
                and self.child.poll() is None):
            self.forwarded = True
            self.child.send_signal(signal.SIGTERM)

    def record(self, state: str, rc: int | None = None, tail: str = "") -> None:
        write_state(self.state_path, job_id=self.job_id, state=state, rc=rc, train_attempts=self.attempts,
                    restarts=int(os.environ.get("SLURM_RESTART_COUNT", "0")), tail=tail)

    def command(self) -> list[str]:
        from curiosity_rl import run_dir as R

        resume = ["--resume"] if (self.run_dir / R.CONFIG_FILE).exists() else []
        return [sys.executable, "-m", "curiosity_rl.train", *self.train_args, *resume]

    def run(self) -> int:
        for signum in (signal.SIGUSR1, signal.SIGTERM, signal.SIGINT):
            signal.signal(signum, self.on_signal)
        failures = 0
        while self.stop_signal is None:
            self.attempts += 1
            self.record("running")
            command = self.command()
            print(f"=== attempt {self.attempts} in slurm job {self.job_id} (restart "
                  f"{os.environ.get('SLURM_RESTART_COUNT', '0')}) at {time.strftime('%Y-%m-%d %H:%M:%S')}: "
                  f"{' '.join(command[1:])}", flush=True)
            self.child, self.forwarded = subprocess.Popen(command), False
            self.forward()  # a signal that came while train.py was being started
            rc = self.child.wait()
            if self.stop_signal is not None or rc in INTERRUPTED_CODES:
                return self.interrupted(rc)
            if rc == 0:
                self.record("done", rc)
                return 0
            failures += 1
            if failures > self.retries:
                from curiosity_rl.ablate import log_tail

                print(f"[slurm job {self.job_id}] train.py failed (exit {rc}) {failures} time(s); giving up",
                      flush=True)
                sys.stdout.flush()
                self.record("failed", rc, tail=log_tail(self.log))
                return 1
            print(f"[slurm job {self.job_id}] train.py failed (exit {rc}); retrying from its last checkpoint",
                  flush=True)
        return self.interrupted(None)

    def interrupted(self, rc: int | None) -> int:
        """Stopped by a signal: requeue unless ablate asked for a stop (SIGINT)."""
        if self.stop_signal == signal.SIGINT:
            self.record("stopped", rc)
            print(f"[slurm job {self.job_id}] stopped (train.py exit {rc}); not requeued", flush=True)
            return 130
        self.record("requeued", rc)
        # Incomplete: only a job that still runs (a time-limit warning, a preemption) goes back to the queue;
        # one cancelled with scancel stays cancelled.
        done = _slurm("scontrol", "requeue", "Incomplete", self.job_id, timeout=30)
        print(f"[slurm job {self.job_id}] train.py exit {rc}; scontrol requeue: "
              + ("requeued; it resumes from its last checkpoint" if done.returncode == 0
                 else f"refused ({(done.stderr or done.stdout).strip()})"), flush=True)
        return 130


def job_main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.slurm",
                                     description="The loop inside one ablate SLURM job (see the module doc).")
    parser.add_argument("--state", required=True, help="the run's state file")
    parser.add_argument("--run", required=True, help="the run directory (resumed when it holds a config.yaml)")
    parser.add_argument("--log", required=True, help="the job's output file, for the tail of a failure")
    parser.add_argument("--retries", type=int, default=1)
    parser.add_argument("train_args", nargs=argparse.REMAINDER, help="-- then train.py's arguments")
    args = parser.parse_args(argv)
    train_args = args.train_args[1:] if args.train_args[:1] == ["--"] else args.train_args
    return _JobLoop(Path(args.state), Path(args.run), Path(args.log), args.retries, train_args).run()


if __name__ == "__main__":
    sys.exit(job_main())
