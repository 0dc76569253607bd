"""What a run directory is: its path and name, its files, its checkpoints, and the rules for starting or
resuming one. Every command (train, play, evaluate, diagnose, ablate, report) goes through here, so that
none imports another's helpers.

    <root>/<task>/<reward>[_cw<w>]_seed<s>/
        config.yaml        the fully resolved config (written once it is type-checked and the env builds)
        metrics.csv        one row per learning iteration (csv_logging)
        model_<it>.pt      rsl_rl checkpoints
        policy.onnx        the final policy, exported when the run reaches its iteration budget
        fork.yaml          only in a run started with `train --fork-from`: the checkpoint it started from
                           and how its config differs from that run's
"""

from __future__ import annotations

import contextlib
import copy
import re
import shutil
from pathlib import Path

import yaml

from curiosity_rl.config import ConfigError, drop_moved_keys, fill_legacy_values
from curiosity_rl.csv_logging import METRICS_FILE

CONFIG_FILE = "config.yaml"
FORK_FILE = "fork.yaml"
POLICY_FILE = "policy.onnx"
CHECKPOINT_PATTERN = re.compile(r"model_(\d+)\.pt")

__all__ = ["CONFIG_FILE", "METRICS_FILE", "POLICY_FILE", "EXECUTION_KEYS", "run_name", "run_path",
           "checkpoint_path", "checkpoints", "latest_checkpoint", "check_run_dir", "check_fork", "write_fork",
           "write_config",
           "runner_cfg", "StopSignals", "check_checkpoint_readable", "CorruptCheckpointError",
           "checkpoint_iteration", "raise_keyboard_interrupt"]


def run_name(reward: str, cfg: dict) -> str:
    """Deterministic run name: <reward>[_cw<w>]_seed<s>."""
    cw = f"_cw{cfg['rnd']['weight']:g}" if reward == "curiosity" else ""
    return f"{reward}{cw}_seed{cfg['env']['seed']}"


def run_path(root: str | Path, task: str, reward: str, cfg: dict) -> Path:
    """<root>/<task>/<run name>."""
    return Path(root) / task / run_name(reward, cfg)


def checkpoint_path(run_dir: str | Path, iteration: int) -> Path:
    return Path(run_dir) / f"model_{int(iteration)}.pt"


def checkpoints(run_dir: str | Path) -> list[tuple[int, Path]]:
    """(iteration, path) of every checkpoint in a run directory, oldest first."""
    found = [(int(m.group(1)), p) for p in Path(run_dir).glob("model_*.pt")
             if (m := CHECKPOINT_PATTERN.fullmatch(p.name))]
    return sorted(found)


def checkpoint_iteration(checkpoint: str | Path) -> int:
    """The iteration of a model_<it>.pt."""
    match = CHECKPOINT_PATTERN.fullmatch(Path(checkpoint).name)
    if match is None:
        raise ValueError(f"{checkpoint} is not named like a checkpoint, model_<iteration>.pt")
    return int(match.group(1))


def latest_checkpoint(run_dir: str | Path) -> Path | None:
    """The checkpoint with the highest iteration number, or None."""
    found = checkpoints(run_dir)
    return found[-1][1] if found else None


# Settings that say how long and on what a run executes, not what it learns: a resumed run may change them
# (a longer budget, another thread count under the ablation launcher, another device).
FINISHED_MARKER = "FINISHED"  # grid_archive: a finished run restored without its checkpoint

EXECUTION_KEYS = (("run", "max_iterations"), ("run", "torch_threads"), ("run", "device"), ("env", "sim", "nthread"),
                  ("run", "exploration"))  # logging only: never changes what is learned


def _without_execution_keys(cfg: dict) -> dict:
    cfg = copy.deepcopy(cfg)
    for *parents, key in EXECUTION_KEYS:
        section = cfg
        for parent in parents:
            section = section.get(parent, {})
        section.pop(key, None)
    return cfg


def _config_differences(a: dict, b: dict, labels: tuple[str, str] = ("run", "command line"),
                        prefix: str = "") -> list[str]:
    diffs = []
    for key in sorted(set(a) | set(b)):
        dotted = f"{prefix}{key}"
        if isinstance(a.get(key), dict) and isinstance(b.get(key), dict):
            diffs += _config_differences(a[key], b[key], labels, dotted + ".")
        elif a.get(key) != b.get(key):
            diffs.append(f"{dotted}: {a.get(key)!r} ({labels[0]}) vs {b.get(key)!r} ({labels[1]})")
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


def check_run_dir(run_dir: Path, cfg: dict, resume: bool) -> Path | None:
    """Check, without writing anything, that `cfg` may start (or, with `resume`, continue) the run in
    `run_dir`; returns the checkpoint to resume from, if any.

    Raises:
        FileExistsError: a new run over an existing one (results are never overwritten).
        FileNotFoundError: --resume of a directory that holds no run.
        ConfigError: --resume with a config that differs from the run's in more than EXECUTION_KEYS.
    """
    saved_path = run_dir / CONFIG_FILE
    checkpoint = latest_checkpoint(run_dir) if run_dir.exists() else None
    if not resume:
        if saved_path.exists() or checkpoint is not None:
            raise FileExistsError(f"{run_dir} already holds a run; pass --resume to continue it, or choose "
                                  f"another --run-dir or --seed (results are never overwritten)")
        return None
    if not saved_path.exists():
        raise FileNotFoundError(f"--resume: no run to resume in {run_dir} (no {CONFIG_FILE})")
    if checkpoint is None and (run_dir / FINISHED_MARKER).exists():
        raise ConfigError(f"--resume: {run_dir} finished and was restored from a grid archive that kept no checkpoint "
                          f"of it ({FINISHED_MARKER}); there is nothing to continue from: train it again under "
                          f"another --run-dir to go further")
    saved = yaml.safe_load(saved_path.read_text())
    dropped = drop_moved_keys(saved, cfg, str(saved_path))
    if dropped:
        print(f"note: {run_dir} predates the task registry and carries other tasks' settings at their defaults, "
              f"dropped: {dropped}")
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
    return checkpoint


class CorruptCheckpointError(ValueError):
    """A checkpoint file torch cannot read (truncated by a kill mid-write, or not a checkpoint)."""


def check_checkpoint_readable(checkpoint: str | Path) -> None:
    """Raise CorruptCheckpointError, naming the file, if torch cannot load it; before its networks are
    compared with a config, so that a broken file is not reported as a config mismatch."""
    import torch

    try:
        torch.load(str(checkpoint), map_location="cpu", weights_only=False)
    except Exception as err:  # torch raises RuntimeError, EOFError, UnpicklingError, ... for broken files
        raise CorruptCheckpointError(
            f"{checkpoint} is corrupt or unreadable (torch.load: {' '.join(str(err).split())[:200]}); it may be a "
            f"partly written file: delete it to go on from the run's previous checkpoint") from err


def check_fork(checkpoint: str | Path, cfg: dict) -> tuple[int, dict]:
    """Check, without writing anything, that a new run with `cfg` may start from `checkpoint`, a
    model_<it>.pt inside another run's directory; returns its iteration and how the configs differ.

    A fork continues a run's learning under a changed config (a fine-tuning phase, an ablation from a
    shared discovery phase): its iteration counter, and with it the reward schedule, goes on from the
    checkpoint's. The network shapes are checked when the runner loads the checkpoint.
    """
    checkpoint = Path(checkpoint)
    match = CHECKPOINT_PATTERN.fullmatch(checkpoint.name)
    if match is None:
        raise ConfigError(f"--fork-from: {checkpoint} is not named like a checkpoint, model_<iteration>.pt")
    if not checkpoint.is_file():
        found = ", ".join(p.name for _, p in checkpoints(checkpoint.parent)) or "none"
        raise FileNotFoundError(f"--fork-from: no {checkpoint.name} in {checkpoint.parent} "
                                f"(checkpoints there: {found})")
    source_config = checkpoint.parent / CONFIG_FILE
    if not source_config.is_file():
        raise FileNotFoundError(f"--fork-from: {checkpoint.parent} holds no {CONFIG_FILE}; a fork starts from a "
                                f"checkpoint inside a run directory")
    source = yaml.safe_load(source_config.read_text())
    task, source_task = cfg["env"]["task"]["name"], source["env"]["task"]["name"]
    if task != source_task:
        raise ConfigError(f"--fork-from: {checkpoint} is of a {source_task} run; this command trains {task}")
    drop_moved_keys(source, cfg, str(source_config))
    fill_legacy_values(source)
    _fill_missing_keys(source, cfg)
    iteration = int(match.group(1))
    if int(cfg["run"]["max_iterations"]) <= iteration + 1:
        raise ConfigError(f"--fork-from: the fork goes on from iteration {iteration + 1}; --max-iterations "
                          f"(now {cfg['run']['max_iterations']}) must be more than that")
    return iteration, _config_differences(_without_execution_keys(source), _without_execution_keys(cfg),
                                          labels=("source", "command line"))


def write_fork(run_dir: Path, checkpoint: str | Path, iteration: int, differences: list[str]) -> Path:
    """Start a forked run directory: the source run's metrics up to the checkpoint's iteration, the
    checkpoint itself (so that --resume works as in any run) and fork.yaml; returns the copied checkpoint."""
    from curiosity_rl.csv_logging import copy_metrics_upto

    checkpoint = Path(checkpoint)
    run_dir.mkdir(parents=True, exist_ok=True)
    copy_metrics_upto(checkpoint.parent, run_dir, iteration)  # the rows a resume from the checkpoint keeps
    copied = checkpoint_path(run_dir, iteration)
    shutil.copyfile(checkpoint, copied)
    record = {"forked_from": _portable_path(checkpoint), "iteration": iteration,
              "config_differences": differences}
    (run_dir / FORK_FILE).write_text(yaml.safe_dump(record, sort_keys=False))
    return copied


def _portable_path(path: Path) -> str:
    """`path` relative to the working directory (the repository root, in the documented commands) when it
    lies under it, so that a fork record copied to another machine still names its source; else absolute."""
    resolved = path.resolve()
    try:
        return str(resolved.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(resolved)


def write_config(run_dir: Path, cfg: dict) -> None:
    """Record the resolved config (a new run's, or the execution settings a continuation uses)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / CONFIG_FILE
    text = yaml.safe_dump(cfg, sort_keys=False)
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(".yaml.tmp")
        tmp.write_text(text)
        tmp.replace(path)  # a run's config is never left half-written


def runner_cfg(cfg: dict) -> dict:
    """rsl_rl's OnPolicyRunner dict of a run: the `train` section plus obs_groups, rnd_cfg and the CSV
    logger (a deep copy, since rsl_rl edits the dicts it is given). Our own `train.critic_obs` becomes
    obs_groups["critic"] (a config without the key: the privileged critic group, as before the key existed).

    Raises:
        ValueError: an unknown train.critic_obs or rnd.state, naming the accepted values.
    """
    from curiosity_rl.rnd import obs_groups_for, rnd_cfg_from_yaml

    train = copy.deepcopy(cfg["train"])
    critic_obs = train.pop("critic_obs", "critic")
    train["obs_groups"] = obs_groups_for(cfg["rnd"], critic_obs)
    rnd_cfg = rnd_cfg_from_yaml(cfg["rnd"])
    if rnd_cfg is not None:
        train["algorithm"]["rnd_cfg"] = rnd_cfg
    train["logger"] = {"class_name": "curiosity_rl.csv_logging:CsvLogWriter"}
    train["run_name"] = ""
    return train


class StopSignals:
    """SIGTERM / SIGINT handler: stop like Ctrl-C, so that the run saves a checkpoint on the way out; a
    signal that arrives while an iteration's metrics row is being written (`with stop_signals.held():`)
    waits until the row is complete, so a checkpoint is never saved without its row."""

    def __init__(self):
        self.holding = False
        self.pending: int | None = None

    def __call__(self, signum, frame):
        if self.holding:
            self.pending = signum
        else:
            raise KeyboardInterrupt(f"signal {signum}")

    @contextlib.contextmanager
    def held(self):
        self.holding = True
        try:
            yield
        finally:
            self.holding = False
            if self.pending is not None:
                signum, self.pending = self.pending, None
                raise KeyboardInterrupt(f"signal {signum}")


def raise_keyboard_interrupt(signum, frame):
    """SIGTERM handler of the launchers: stop like Ctrl-C."""
    raise KeyboardInterrupt(f"signal {signum}")
