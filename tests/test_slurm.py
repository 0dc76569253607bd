"""ablate --backend slurm against a real one-node SLURM (tests/slurm_cluster.py): a grid like the local
backend's, a time-limit warning that saves, requeues and resumes, a rerun that skips, and refused input.

The cluster tests skip, with the reason, where SLURM is not installed or cannot be started (not root, no
network namespace); the input tests need no cluster.
"""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time

import pytest

from curiosity_rl import ablate as A
from tests.slurm_cluster import ClusterUnavailable, SlurmCluster

# The tiny training of tests/test_train.py; ablate adds run.torch_threads / env.sim.nthread from --threads 1.
TINY_SETS = ["--set", "train.num_steps_per_env=4", "--set", "train.actor.hidden_dims=[8]",
             "--set", "train.critic.hidden_dims=[8]", "--set", "train.algorithm.num_mini_batches=1",
             "--set", "train.algorithm.num_learning_epochs=1"]
# Long enough to still be training when the test sends USR1 (at iteration 20; 10 to 50 ms an iteration here).
REQUEUE_ITERATIONS = 1000


def _grid(out, *extra):
    return ["--task", "push_door", "--rewards", "sparse", "--num-envs", "4", "--threads", "1", "--out", str(out),
            *TINY_SETS, *extra]


def _rows(run_dir):
    with open(run_dir / "metrics.csv", newline="") as f:
        return list(csv.DictReader(f))


def _status(out):
    with open(out / "ablation_status.csv", newline="") as f:
        return {r["seed"]: r for r in csv.DictReader(f)}


def _job_record(job_id):
    """scontrol's record of a job (kept MinJobAge after it ends): its state, reason and exit code."""
    shown = subprocess.run(["scontrol", "show", "job", job_id], capture_output=True, text=True)
    return f"--- scontrol show job {job_id}\n{shown.stdout}{shown.stderr}"


def _squeue(*args):
    return subprocess.run(["squeue", "--noheader", *args], capture_output=True, text=True, check=True).stdout


@pytest.fixture(scope="module")
def cluster():
    reason = SlurmCluster.unavailable()
    if reason:
        pytest.skip(reason)
    with pytest.MonkeyPatch.context() as mp:
        slurm = SlurmCluster()
        try:
            slurm.start()
        except ClusterUnavailable as err:
            slurm.stop()
            pytest.skip(str(err))
        except BaseException:
            slurm.stop()
            raise
        mp.setenv("SLURM_CONF", str(slurm.conf))  # for sbatch / squeue here and, exported, in the jobs
        try:
            yield slurm
        finally:
            slurm.stop()


@pytest.fixture(scope="module")
def grids(cluster, tmp_path_factory):
    """The same 2-run grid of 2-iteration trainings through SLURM and on the local backend."""
    root = tmp_path_factory.mktemp("grids")
    started = time.time()
    assert A.main(_grid(root / "slurm", "--seeds", "1-2", "--max-iterations", "2", "--backend", "slurm",
                        "--poll-s", "1")) == 0
    slurm_s = time.time() - started
    assert A.main(_grid(root / "local", "--seeds", "1-2", "--max-iterations", "2", "--workers", "2")) == 0
    return root, slurm_s


def test_grid_through_slurm_matches_the_local_backend(grids):
    root, _ = grids
    slurm, local = root / "slurm", root / "local"
    for name in ("sparse_seed1", "sparse_seed2"):
        s_dir, l_dir = slurm / "push_door" / name, local / "push_door" / name
        assert sorted(p.name for p in s_dir.iterdir()) == sorted(p.name for p in l_dir.iterdir())
        s_rows, l_rows = _rows(s_dir), _rows(l_dir)
        assert list(s_rows[0]) == list(l_rows[0])  # the same columns
        assert [r["iteration"] for r in s_rows] == [r["iteration"] for r in l_rows] == ["0", "1"]
        log = (slurm / "logs" / "push_door" / f"{name}.log").read_text()
        assert "submitted as slurm job" in log and "=== attempt 1 in slurm job" in log
    s_status, l_status = _status(slurm), _status(local)
    assert sorted(s_status) == sorted(l_status) == ["1", "2"]
    for seed in ("1", "2"):
        assert s_status[seed]["status"] == l_status[seed]["status"] == "done"
        assert s_status[seed]["iterations"] == l_status[seed]["iterations"] == "2"
        assert s_status[seed]["log"].endswith(f"logs/push_door/sparse_seed{seed}.log")
    script = (slurm / "slurm" / "push_door" / "sparse_seed1.sbatch").read_text()
    assert "#SBATCH --signal=B:USR1@120" in script and "#SBATCH --requeue" in script
    assert "#SBATCH --cpus-per-task=1" in script and "curiosity_rl.slurm" in script


def test_rerun_skips_finished_runs_and_submits_nothing(grids, capsys):
    root, _ = grids
    out = root / "slurm"
    before = (out / "push_door" / "sparse_seed1" / "metrics.csv").stat().st_mtime_ns
    jobs = _squeue("--states", "all", "--format", "%i")
    capsys.readouterr()
    assert A.main(_grid(out, "--seeds", "1-2", "--max-iterations", "2", "--backend", "slurm", "--poll-s", "1")) == 0
    assert "2 complete run(s) skipped" in capsys.readouterr().err
    assert A.main(_grid(out, "--seeds", "1-2", "--max-iterations", "2", "--backend", "slurm", "--detach")) == 0
    assert "2 run(s) complete, 0 job(s) already queued or running, 0 submitted" in capsys.readouterr().err
    assert _squeue("--states", "all", "--format", "%i") == jobs  # no job submitted
    assert (out / "push_door" / "sparse_seed1" / "metrics.csv").stat().st_mtime_ns == before


def test_usr1_warning_saves_requeues_and_resumes(cluster, tmp_path, capsys):
    """What the time-limit warning does, with the warning sent by the test: SLURM may send --signal's USR1 up
    to 60 s earlier than asked (man sbatch), so a short --time cannot time it; #SBATCH --signal=B:USR1@<s> is
    checked in the job script above."""
    out = tmp_path / "grid"
    command = _grid(out, "--seeds", "3", "--max-iterations", str(REQUEUE_ITERATIONS), "--backend", "slurm",
                    "--time", "10", "--poll-s", "1")
    assert A.main([*command, "--detach"]) == 0
    assert "1 submitted" in capsys.readouterr().err
    # A second --detach while the job is queued or running follows it instead of submitting a duplicate.
    assert A.main([*command, "--detach"]) == 0
    assert "1 job(s) already queued or running, 0 submitted" in capsys.readouterr().err
    (job_id,) = _squeue("--format", "%i").split()
    log = out / "logs" / "push_door" / "sparse_seed3.log"
    deadline = time.time() + 240
    warned = released = False
    while time.time() < deadline:
        listed = _squeue("--jobs", job_id, "--format", "%T %r").split()
        if not listed:
            break
        if not warned and f"it 20/{REQUEUE_ITERATIONS}" in log.read_text():
            subprocess.run(["scancel", "--batch", "--signal=USR1", job_id], check=True)  # to the batch shell, as B:
            warned = True
        # SLURM holds a requeued job ~2 minutes (reason BeginTime); start it now.
        if not released and listed == ["PENDING", "BeginTime"]:
            subprocess.run(["scontrol", "update", f"JobId={job_id}", "StartTime=now"], check=True)
            released = True
        time.sleep(1)
    text = log.read_text()
    assert warned and released, (f"warned {warned}, requeued {released}; log:\n{text[-3000:]}\n{_job_record(job_id)}"
                                 f"\n{cluster.log_tail('slurmctld.log', 30)}{cluster.log_tail('slurmd.log', 30)}")
    assert not _squeue("--jobs", job_id, "--format", "%T").strip(), "the resumed job did not finish in time"
    assert "got SIGUSR1" in text and "interrupted: saved model_" in text, text[-3000:]
    assert "requeued; it resumes from its last checkpoint" in text
    assert "--resume" in text and "resuming" in text and "(restart 1)" in text
    run_dir = out / "push_door" / "sparse_seed3"
    assert [int(r["iteration"]) for r in _rows(run_dir)] == list(range(REQUEUE_ITERATIONS))  # each row once
    # Collecting: the same command without --detach finds the run complete.
    assert A.main(command) == 0
    assert "1 complete run(s) skipped" in capsys.readouterr().err
    assert _status(out)["3"]["status"] == "done"


def test_job_script_survives_a_usr1_before_the_job_loop_has_its_handler(tmp_path):
    """The job script's lines before its exec, then a Python that gets USR1 before it has a handler: alive."""
    from curiosity_rl import slurm as S

    args = A.build_parser().parse_args(_grid(tmp_path, "--seeds", "1", "--backend", "slurm"))
    args.threads = 1
    (run,) = A.build_grid(args)
    script = S.job_script(run, S.SlurmOptions(), retries=1).splitlines()
    prologue = script[:next(i for i, line in enumerate(script) if line.startswith("exec "))]
    early = "import os, signal; os.kill(os.getpid(), signal.SIGUSR1); print('alive')"
    probe = tmp_path / "probe.sh"
    probe.write_text("\n".join([*prologue, f"exec {sys.executable} -c \"{early}\"", ""]))
    done = subprocess.run(["bash", str(probe)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "alive", (done.returncode, done.stdout, done.stderr)
    # The same Python without the script's prologue dies of the signal: the probe can fail.
    bare = subprocess.run([sys.executable, "-c", early], capture_output=True, text=True, timeout=60)
    assert bare.returncode == -signal.SIGUSR1


def test_failed_train_is_retried_in_the_job_then_reported(cluster, tmp_path, capsys):
    out = tmp_path / "grid"
    # num_envs 0 passes the config but fails when the env is built.
    assert A.main(_grid(out, "--seeds", "1", "--max-iterations", "2", "--backend", "slurm", "--poll-s", "1",
                        "--set", "env.num_envs=0")) == 1
    err = capsys.readouterr().err
    assert "after 2 attempts" in err and "num_envs must be >= 1" in err  # the log's tail
    assert "retrying from its last checkpoint" in (out / "logs" / "push_door" / "sparse_seed1.log").read_text()
    assert _status(out)["1"]["status"] == "failed"


def test_sbatch_refusal_comes_before_anything_is_written(cluster, tmp_path, capsys):
    out = tmp_path / "grid"
    assert A.main(_grid(out, "--seeds", "1", "--backend", "slurm", "--partition", "nosuch")) == 2
    assert "sbatch refuses the job script" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("flags,message", [
    (["--partition", "gpu"], "--partition apply to --backend slurm only"),
    (["--detach", "--time", "10"], "--time, --detach apply to --backend slurm only"),
    (["--slurm-arg", "account=rl"], "--slurm-arg apply to --backend slurm only"),
    (["--backend", "slurm", "--time", "1h"], "--time: '1h' is not a SLURM time limit"),
    (["--backend", "slurm", "--time", "0"], "is no time at all"),
    (["--backend", "slurm", "--mem", "16GB"], "--mem: '16GB' is not a size"),
    (["--backend", "slurm", "--slurm-arg", "account"], "is not KEY=VALUE"),
    (["--backend", "slurm", "--slurm-arg", "J=x"], "is not KEY=VALUE"),
    (["--backend", "slurm", "--slurm-arg", "job-name=mine"], "ablate sets --job-name itself"),
    (["--backend", "slurm", "--slurm-arg", "output=x.log"], "ablate sets --output itself"),
    (["--backend", "slurm", "--slurm-arg", "time=10"], "use --time instead"),
    (["--backend", "slurm", "--slurm-arg", "comment=a b"], "may not contain whitespace"),
    (["--backend", "slurm", "--time", "2", "--signal-s", "120"], "must be shorter than the time limit"),
    (["--backend", "slurm", "--time", "2", "--signal-s", "60"], "up to 60 s earlier than asked"),
    (["--backend", "slurm", "--workers", "4"], "--workers applies to the local and ray backends"),
])
def test_bad_input_is_refused_before_anything_is_written(tmp_path, capsys, flags, message):
    out = tmp_path / "grid"
    assert A.main(_grid(out, "--seeds", "1", *flags)) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_no_sbatch_on_path_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    out = tmp_path / "grid"
    assert A.main(_grid(out, "--seeds", "1", "--backend", "slurm")) == 2
    assert "sbatch, squeue, scancel not found on PATH" in capsys.readouterr().err
    assert not out.exists()


def test_job_script_is_readable_and_quotes_the_train_command(tmp_path):
    from curiosity_rl import slurm as S

    args = A.build_parser().parse_args(_grid(tmp_path, "--seeds", "1", "--backend", "slurm"))
    args.threads = 1
    (run,) = A.build_grid(args)
    opts = S.SlurmOptions(partition="gpu", time="4:00:00", mem="16G", extra=[("account", "rl"), ("exclusive", "")])
    script = S.job_script(run, opts, retries=1)
    for line in ("#SBATCH --partition=gpu", "#SBATCH --time=4:00:00", "#SBATCH --mem=16G",
                 "#SBATCH --account=rl", "#SBATCH --exclusive", f"#SBATCH --job-name={S.job_name(run)}"):
        assert line in script.splitlines()
    assert "'train.actor.hidden_dims=[8]'" in script  # shell-quoted
    assert S.parse_time("1-12") == 129600 and S.parse_time("90") == 5400 and S.parse_time("1:30") == 90
