"""Train PPO (+ RND) on a task: `python -m curiosity_rl.train --task push_door`.

The config is resolved in this order: the task's YAML, the reward formulation's overlay (sparse / dense),
the profile (cpu / gpu), `--overlay` files, `--cw`, `--num-envs`, `--seed`, `--max-iterations`, then every
`--set key=value`. The resolved config is written to the run directory, which is named
`<run-dir>/<task>/<reward>[_cw<w>]_seed<s>/`. `--resume` continues a run from its last checkpoint;
`--fork-from <run>/model_<it>.pt` starts a new run from another run's checkpoint under a changed config (a
fine-tuning phase, an ablation from a shared discovery phase), going on from that iteration.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import warnings
from pathlib import Path

import torch

from curiosity_rl import run_dir as R
from curiosity_rl.config import EXPERIMENTS_DIR, ConfigError
from curiosity_rl.csv_logging import (
    METRICS_FILE,
    CsvLogWriter,
    ProgressLogger,
    check_rows_before,
    inflate_metrics,
    logged_column,
)
from curiosity_rl.distributed import apply_to_config, current_rank, rank_device
from curiosity_rl.envs import REGISTRY, make
from curiosity_rl.envs.registry import load_config
from curiosity_rl.exploration import ExplorationRecorder
from curiosity_rl.exploration import check_settings as check_exploration_settings
from curiosity_rl.slim_checkpoint import moments_dropped

REWARDS = ("curiosity", "sparse", "dense")
PROFILES = ("cpu", "gpu")


def reward_overlays(task: str, reward: str) -> list[Path]:
    """Overlay files of a reward formulation for a task: the dense baseline of a task kind is
    experiments/rewards/dense_<env.task.kind>.yaml, which a task without one lacks."""
    if reward == "curiosity":
        return []
    if reward == "sparse":
        return [EXPERIMENTS_DIR / "rewards" / "sparse.yaml"]
    kind = load_config(task)["env"]["task"]["kind"]
    dense = EXPERIMENTS_DIR / "rewards" / f"dense_{kind}.yaml"
    if not dense.is_file():
        raise ConfigError(f"--reward dense: the {task} task (kind {kind!r}) has no dense baseline {dense}")
    return [dense]


def resolve_config(args: argparse.Namespace) -> dict:
    """The full experiment config of a command line."""
    if args.reward != "curiosity" and args.cw is not None:
        raise ConfigError(f"--cw sets the intrinsic reward weight and applies to --reward curiosity only, "
                          f"not to --reward {args.reward}")
    overlays = reward_overlays(args.task, args.reward) + [EXPERIMENTS_DIR / "profiles" / f"{args.profile}.yaml"]
    overlays += [Path(p) for p in args.overlay]
    overrides = []
    if args.cw is not None:  # otherwise the task YAML's rnd.weight (Table 1: 100)
        overrides.append(f"rnd.weight={args.cw}")
    for flag, key in (("num_envs", "env.num_envs"), ("seed", "env.seed"), ("max_iterations", "run.max_iterations")):
        if getattr(args, flag) is not None:
            overrides.append(f"{key}={getattr(args, flag)}")
    return load_config(args.task, overlays=overlays, overrides=overrides + list(args.set))


def train(args: argparse.Namespace) -> Path:
    """Run (or resume) one training run; returns its directory."""
    if args.task not in REGISTRY:
        raise ValueError(f"unknown task {args.task!r}; known tasks: {sorted(REGISTRY)}")
    cfg = resolve_config(args)
    check_exploration_settings(cfg["run"]["exploration"])
    rank = current_rank()
    run_dir = R.run_path(args.run_dir, args.task, args.reward, cfg)  # named by the launch's seed, for every rank
    device = rank_device(args.device or cfg["run"]["device"], rank, torch.cuda.is_available())
    fork = None
    if args.fork_from is not None:
        if args.resume:
            raise ConfigError("--fork-from starts a new run from another run's checkpoint and --resume continues "
                              "a run: pass one of them")
        fork = R.check_fork(args.fork_from, cfg)  # (iteration, config differences)
    if rank.writes:
        checkpoint = R.check_run_dir(run_dir, cfg, args.resume)
    else:  # rank 0 checks and writes the run directory; the others only read the checkpoint to resume from
        checkpoint = R.latest_checkpoint(run_dir) if args.resume and run_dir.exists() else None
    if rank.writes and checkpoint is not None:
        check_rows_before(run_dir / METRICS_FILE, R.checkpoint_iteration(checkpoint))
    if fork is not None:
        checkpoint = Path(args.fork_from)
    cfg = apply_to_config(cfg, rank)

    from rsl_rl.runners import OnPolicyRunner  # import here: keeps `--help` fast

    torch.set_num_threads(int(cfg["run"]["torch_threads"]))
    torch.manual_seed(int(cfg["env"]["seed"]))
    # The env and the runner are built before anything is written: a config they refuse leaves no run
    # directory behind that a corrected command would then have to --resume.
    # The torch namespace hands PPO the simulation's own tensors: the env lives on PPO's device (warp on a GPU).
    env_device = device if cfg["env"]["sim"]["namespace"] == "torch" else "cpu"
    env = make(args.task, cfg=cfg, device=env_device)
    train_cfg = R.runner_cfg(cfg)
    runner = OnPolicyRunner(env, train_cfg, log_dir=None, device=device)  # its logger is replaced below
    save_atomically(runner)
    if checkpoint is not None:  # loaded before anything is written: networks of other shapes are refused here
        R.check_checkpoint_readable(checkpoint)
        try:
            runner.load(str(checkpoint), map_location=device)
        except RuntimeError as err:
            raise ConfigError(f"{checkpoint} does not fit this config's networks (train.actor, train.critic, "
                              f"rnd): {' '.join(str(err).split())[:300]}") from err
        if moments_dropped(checkpoint):
            print(f"note: {checkpoint} was kept without Adam's moments (an archived finished run); the "
                  "optimizers start them again from zero, the networks and learning rate are the checkpoint's")
    recorder = None
    if rank.writes and cfg["run"]["exploration"]["enabled"]:  # checks the settings and a continued file
        start_at = runner.current_learning_iteration + 1 if checkpoint is not None else 0
        recorder = ExplorationRecorder(run_dir, env, runner.alg.rnd, train_cfg["algorithm"].get("rnd_cfg"),
                                       train_cfg["num_steps_per_env"], cfg["run"]["exploration"],
                                       seed=int(cfg["env"]["seed"]), start_iteration=start_at,
                                       fork_source=Path(args.fork_from).parent if fork is not None else None)
    if rank.writes:
        if args.resume:
            inflate_metrics(run_dir)  # an archived run (metrics.columns.xz) appends to a plain file again
        R.write_config(run_dir, cfg)
        if recorder is not None:
            recorder.write_initial()
        if fork is not None:
            R.write_fork(run_dir, checkpoint, *fork)
            print(f"forked {run_dir} from {checkpoint} (iteration {fork[0]}); config differences: "
                  + ("; ".join(fork[1]) or "none"))
    writer_probe = CsvLogWriter(str(run_dir)) if rank.writes else None
    start = 0
    if checkpoint is not None:
        start = runner.current_learning_iteration + 1
        dropped = writer_probe.truncate_after(runner.current_learning_iteration) if writer_probe else 0
        print(f"resuming {run_dir} from {checkpoint.name} at iteration {start}"
              + (f" ({dropped} metrics rows after that checkpoint were dropped)" if dropped else ""))
        runner.current_learning_iteration = start
        # A gated reward schedule replays the logged success of the iterations before `start`.
        env.set_learning_iteration(start, logged_column(run_dir / METRICS_FILE, "Metrics/success_rate"))
    elif args.resume:  # the run stopped before its first checkpoint: start it again from iteration 0
        dropped = writer_probe.truncate_after(-1) if writer_probe else 0
        print(f"resuming {run_dir}: no checkpoint yet, starting at iteration 0"
              + (f" ({dropped} metrics rows of the lost attempt were dropped)" if dropped else ""))
    env.activate_spawn_curriculum()  # training resets may follow spawn.standup_demos; evaluation never does
    runner.logger = ProgressLogger(str(run_dir), train_cfg, env.cfg, env.num_envs, rank.distributed,
                                   rank.world_size, rank.rank, device,  # ranks > 0 neither log nor save
                                   label=f"[{args.task} {run_dir.name}]",
                                   wall_offset_s=writer_probe.last_wall_s() if writer_probe else 0.0,
                                   recorder=recorder)
    total = int(cfg["run"]["max_iterations"])
    remaining = total - start
    if remaining <= 0:
        print(f"{run_dir} has already run {start} of {total} iterations")
    else:
        stop_signals = R.StopSignals()
        runner.logger.stop_signals = stop_signals
        previous = {sig: signal.signal(sig, stop_signals) for sig in (signal.SIGTERM, signal.SIGINT)}
        try:
            # Also on resume: the env starts with every episode at step 0, and without spreading them the
            # first 8 s after a resume would log only the episodes that failed early.
            runner.learn(num_learning_iterations=remaining,
                         init_at_random_ep_len=bool(cfg["run"]["init_at_random_ep_len"]))
        except KeyboardInterrupt:
            if rank.writes:
                save_on_interrupt(runner, run_dir)
            raise
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    if rank.writes:
        export_policy(runner, run_dir)
    return run_dir


def export_policy(runner, run_dir: Path) -> None:
    """Write the final policy as ONNX. torch 2.13's exporter deep-copies its own pytree specs and so warns
    about its own deprecated `LeafSpec` check, once per export; nothing here calls it, so only that warning is
    silenced."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"`isinstance\(treespec, LeafSpec\)` is deprecated",
                                category=FutureWarning)
        runner.export_policy_to_onnx(str(run_dir), R.POLICY_FILE)


def save_atomically(runner) -> None:
    """Make the runner's saves write `<path>.tmp` and rename it into place: rsl_rl writes its periodic
    model_<it>.pt in place, and a kill mid-write would leave a truncated file as the run's latest checkpoint,
    which --resume would then refuse as corrupt."""
    write = runner.save

    def save(path: str, *args, **kwargs) -> None:
        tmp = f"{path}.tmp"
        write(tmp, *args, **kwargs)
        os.replace(tmp, path)

    runner.save = save


def save_on_interrupt(runner, run_dir: Path) -> None:
    """Save the weights of the last iteration this process completed, as model_<it>.pt beside its metrics
    row; an interrupt before the first iteration ended has nothing new to save."""
    last = runner.logger.last_logged_iteration
    if last is None:
        found = R.latest_checkpoint(run_dir)
        print("interrupted before the first iteration ended: nothing new to save; --resume goes on from "
              + (found.name if found else "iteration 0"), file=sys.stderr)
        return
    path = R.checkpoint_path(run_dir, runner.current_learning_iteration)
    # A second stop signal (SLURM signals every process of a job) must not cut the save short.
    previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        runner.save(str(path))  # written aside and renamed (save_atomically)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print(f"interrupted: saved {path.name}; continue with --resume", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.train", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", required=True, choices=sorted(REGISTRY))
    parser.add_argument("--reward", default="curiosity", choices=REWARDS,
                        help="curiosity: sparse task reward + RND; sparse: no RND; dense: A.3.1's dense terms, no RND")
    parser.add_argument("--cw", type=float, default=None,
                        help="intrinsic reward weight (default: the task YAML's rnd.weight, Table 1's 100)")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--num-envs", type=int, default=None)
    parser.add_argument("--max-iterations", type=int, default=None, help="default: run.max_iterations (2000)")
    parser.add_argument("--profile", default="cpu", choices=PROFILES)
    parser.add_argument("--run-dir", default="runs", help="root of the run directories")
    parser.add_argument("--overlay", action="append", default=[], help="extra YAML overlay (repeatable)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="dotted override, e.g. --set env.sim.decimation=2 (repeatable)")
    parser.add_argument("--device", default=None, help="torch device of PPO (default: the profile's)")
    parser.add_argument("--resume", action="store_true", help="continue the run from its last checkpoint")
    parser.add_argument("--fork-from", default=None, metavar="CHECKPOINT",
                        help="start this new run from another run's model_<it>.pt (its metrics up to <it> are "
                             "copied; fork.yaml records the source and the config differences)")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        run_dir = train(args)
    except (ConfigError, FileExistsError, FileNotFoundError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    print(f"run directory: {run_dir}")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MUJOCO_GL", "egl")
    sys.exit(main())
