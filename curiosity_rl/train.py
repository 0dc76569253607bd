"""Train PPO (+ RND) on a task: `python -m curiosity_rl.train --task push_door`.

The config is resolved in this order: the task's YAML, the reward formulation's overlay (sparse / dense),
the profile (cpu / gpu), `--overlay` files, `--cw`, `--num-envs`, `--seed`, `--max-iterations`, then every
`--set key=value`. The resolved config is written to the run directory, which is named
`<run-dir>/<task>/<reward>[_cw<w>]_seed<s>/`. `--resume` continues a run from its last checkpoint.
"""

from __future__ import annotations

import argparse
import copy
import os
import re
import signal
import sys
from pathlib import Path

import torch
import yaml

from curiosity_rl.config import EXPERIMENTS_DIR, ConfigError, fill_legacy_values, load_task_config
from curiosity_rl.csv_logging import CsvLogWriter, ProgressLogger
from curiosity_rl.envs import REGISTRY, make
from curiosity_rl.rnd import obs_groups_for, rnd_cfg_from_yaml

REWARDS = ("curiosity", "sparse", "dense")
PROFILES = ("cpu", "gpu")
CONFIG_FILE = "config.yaml"
DEFAULT_CW = 100.0


def reward_overlays(task: str, reward: str) -> list[Path]:
    """Overlay files of a reward formulation for a task."""
    if reward == "curiosity":
        return []
    if reward == "sparse":
        return [EXPERIMENTS_DIR / "rewards" / "sparse.yaml"]
    kind = load_task_config(task)["env"]["task"]["kind"]
    return [EXPERIMENTS_DIR / "rewards" / f"dense_{kind}.yaml"]


def resolve_config(args: argparse.Namespace) -> dict:
    """The full experiment config of a command line."""
    if args.reward != "curiosity" and args.cw is not None:
        raise ConfigError(f"--cw sets the intrinsic reward weight and applies to --reward curiosity only, "
                          f"not to --reward {args.reward}")
    overlays = reward_overlays(args.task, args.reward) + [EXPERIMENTS_DIR / "profiles" / f"{args.profile}.yaml"]
    overlays += [Path(p) for p in args.overlay]
    overrides = []
    if args.reward == "curiosity":
        overrides.append(f"rnd.weight={args.cw if args.cw is not None else DEFAULT_CW}")
    for flag, key in (("num_envs", "env.num_envs"), ("seed", "env.seed"), ("max_iterations", "run.max_iterations")):
        if getattr(args, flag) is not None:
            overrides.append(f"{key}={getattr(args, flag)}")
    return load_task_config(args.task, overlays=overlays, overrides=overrides + list(args.set))


def run_name(reward: str, cfg: dict) -> str:
    """Deterministic run name: <reward>[_cw<w>]_seed<s>."""
    cw = f"_cw{cfg['rnd']['weight']:g}" if reward == "curiosity" else ""
    return f"{reward}{cw}_seed{cfg['env']['seed']}"


def train_cfg_for_rsl_rl(cfg: dict) -> dict:
    """rsl_rl's runner dict: our `train` section plus obs_groups, rnd_cfg and the CSV logger (a deep copy,
    since rsl_rl edits the dicts it is given)."""
    train = copy.deepcopy(cfg["train"])
    train["obs_groups"] = obs_groups_for(cfg["rnd"])
    rnd_cfg = rnd_cfg_from_yaml(cfg["rnd"])
    if rnd_cfg is not None:
        train["algorithm"]["rnd_cfg"] = rnd_cfg
    train["logger"] = {"class_name": "curiosity_rl.csv_logging:CsvLogWriter"}
    train["run_name"] = ""
    return train


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the highest iteration number in a run directory."""
    found = [(int(m.group(1)), p) for p in run_dir.glob("model_*.pt") if (m := re.fullmatch(r"model_(\d+)\.pt", p.name))]
    return max(found)[1] if found else None


def _config_differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    keys = sorted(set(a) | set(b))
    diffs = []
    for key in keys:
        dotted = f"{prefix}{key}"
        if isinstance(a.get(key), dict) and isinstance(b.get(key), dict):
            diffs += _config_differences(a[key], b[key], dotted + ".")
        elif a.get(key) != b.get(key):
            diffs.append(f"{dotted}: {a.get(key)!r} (run) vs {b.get(key)!r} (command line)")
    return diffs


def _fill_missing_keys(saved: dict, cfg: dict, prefix: str = "") -> list[str]:
    """Add to a run's saved config the keys that were introduced after it started (each new key's default
    keeps the earlier behaviour); returns their dotted names."""
    added = []
    for key, value in cfg.items():
        if key not in saved:
            saved[key] = copy.deepcopy(value)
            added.append(f"{prefix}{key}")
        elif isinstance(value, dict) and isinstance(saved[key], dict):
            added += _fill_missing_keys(saved[key], value, f"{prefix}{key}.")
    return added


# Settings that say how long and on what a run executes, not what it learns: a resumed run may change them
# (a longer budget, another thread count under the ablation launcher, another device).
EXECUTION_KEYS = (("run", "max_iterations"), ("run", "torch_threads"), ("run", "device"), ("env", "sim", "nthread"))


def _without_execution_keys(cfg: dict) -> dict:
    cfg = copy.deepcopy(cfg)
    for *parents, key in EXECUTION_KEYS:
        section = cfg
        for parent in parents:
            section = section.get(parent, {})
        section.pop(key, None)
    return cfg


def prepare_run_dir(run_dir: Path, cfg: dict, resume: bool) -> Path | None:
    """Create or check the run directory; returns the checkpoint to resume from, if any."""
    saved_path = run_dir / CONFIG_FILE
    checkpoint = latest_checkpoint(run_dir) if run_dir.exists() else None
    if not resume:
        if saved_path.exists() or checkpoint is not None:
            raise FileExistsError(f"{run_dir} already holds a run; pass --resume to continue it, or choose "
                                  f"another --run-dir or --seed (results are never overwritten)")
        run_dir.mkdir(parents=True, exist_ok=True)
        saved_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
        return None
    if not saved_path.exists():
        raise FileNotFoundError(f"--resume: no run to resume in {run_dir} (no {CONFIG_FILE})")
    saved = yaml.safe_load(saved_path.read_text())
    legacy = fill_legacy_values(saved)
    added = _fill_missing_keys(saved, cfg)
    if added:
        print(f"note: {run_dir} predates the config keys {added}; it continues with today's values")
    diffs = _config_differences(_without_execution_keys(saved), _without_execution_keys(cfg))
    if diffs:
        hint = (f"\n(the run predates {legacy}, whose values for older runs differ from today's defaults: pass "
                f"them with --set or the overlay in experiments/ablations/)" if legacy else "")
        raise ConfigError("--resume: the command line resolves to a different config than the run's:\n  "
                          + "\n  ".join(diffs) + hint)
    if saved != cfg:  # only execution settings differ: record the ones this continuation uses
        saved_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return checkpoint


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def train(args: argparse.Namespace) -> Path:
    """Run (or resume) one training run; returns its directory."""
    if args.task not in REGISTRY:
        raise ValueError(f"unknown task {args.task!r}; known tasks: {sorted(REGISTRY)}")
    cfg = resolve_config(args)
    run_dir = Path(args.run_dir) / args.task / run_name(args.reward, cfg)
    checkpoint = prepare_run_dir(run_dir, cfg, args.resume)

    from rsl_rl.runners import OnPolicyRunner  # import here: keeps `--help` fast

    torch.set_num_threads(int(cfg["run"]["torch_threads"]))
    torch.manual_seed(int(cfg["env"]["seed"]))
    device = args.device or cfg["run"]["device"]
    env = make(args.task, cfg=cfg, device="cpu")
    train_cfg = train_cfg_for_rsl_rl(cfg)
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(run_dir), device=device)
    writer_probe = CsvLogWriter(str(run_dir))
    start = 0
    if checkpoint is not None:
        runner.load(str(checkpoint), map_location=device)
        start = runner.current_learning_iteration + 1
        dropped = writer_probe.truncate_after(runner.current_learning_iteration)
        print(f"resuming {run_dir} from {checkpoint.name} at iteration {start}"
              + (f" ({dropped} metrics rows after that checkpoint were dropped)" if dropped else ""))
        runner.current_learning_iteration = start
        env.set_learning_iteration(start)
    elif args.resume:  # the run stopped before its first checkpoint: start it again from iteration 0
        dropped = writer_probe.truncate_after(-1)
        print(f"resuming {run_dir}: no checkpoint yet, starting at iteration 0"
              + (f" ({dropped} metrics rows of the lost attempt were dropped)" if dropped else ""))
    runner.logger = ProgressLogger(str(run_dir), train_cfg, env.cfg, env.num_envs, runner.is_distributed,
                                   runner.gpu_world_size, runner.gpu_global_rank, device,
                                   label=f"[{args.task} {run_dir.name}]", wall_offset_s=writer_probe.last_wall_s())
    total = int(cfg["run"]["max_iterations"])
    remaining = total - start
    if remaining <= 0:
        print(f"{run_dir} has already run {start} of {total} iterations")
    else:
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            # Also on resume: the env starts with every episode at step 0, and without spreading them the
            # first 8 s after a resume would log only the episodes that failed early.
            runner.learn(num_learning_iterations=remaining,
                         init_at_random_ep_len=bool(cfg["run"]["init_at_random_ep_len"]))
        except KeyboardInterrupt:
            path = run_dir / f"model_{runner.current_learning_iteration}.pt"
            runner.save(str(path))
            print(f"interrupted: saved {path.name}; continue with --resume", file=sys.stderr)
            raise
        finally:
            signal.signal(signal.SIGTERM, previous)
    runner.export_policy_to_onnx(str(run_dir), "policy.onnx")
    return run_dir


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.train", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", required=True, choices=sorted(REGISTRY))
    parser.add_argument("--reward", default="curiosity", choices=REWARDS,
                        help="curiosity: sparse task reward + RND; sparse: no RND; dense: A.3.1's dense terms, no RND")
    parser.add_argument("--cw", type=float, default=None, help=f"intrinsic reward weight (default {DEFAULT_CW:g})")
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
