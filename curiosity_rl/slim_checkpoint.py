"""Checkpoints kept without Adam's moments, for archives of finished runs.

Two thirds of a checkpoint are the optimizers' per-parameter moments (exp_avg, exp_avg_sq), which only
training on needs; play, evaluate, diagnose and explore read the networks, the RND target and predictor, and
the iteration. A slim checkpoint keeps all of that and each optimizer's param_groups (the adaptive learning
rate lives there), drops the moments, and says so under `optimizer_moments_dropped`. rsl_rl loads it as it
is (Adam restarts an empty state from zero); train.py says so when it resumes or forks from one.
"""

from __future__ import annotations

import os
from pathlib import Path

import torch

MOMENTS_DROPPED = "optimizer_moments_dropped"
OPTIMIZER_KEYS = ("optimizer_state_dict", "rnd_optimizer_state_dict")


def without_moments(checkpoint: dict) -> dict:
    """The checkpoint with each optimizer's state emptied (param_groups kept) and the mark set."""
    slim = dict(checkpoint)
    for key in OPTIMIZER_KEYS:
        if isinstance(slim.get(key), dict):
            slim[key] = {**slim[key], "state": {}}
    slim[MOMENTS_DROPPED] = True
    return slim


def write_without_moments(source: str | Path, target: str | Path) -> int:
    """Write `source` without its moments to `target` (atomically; may be the same file); returns its size."""
    checkpoint = torch.load(str(source), map_location="cpu", weights_only=False)
    target = Path(target)
    tmp = target.with_name(target.name + ".tmp")
    torch.save(without_moments(checkpoint), str(tmp))
    os.replace(tmp, target)
    return target.stat().st_size


def moments_dropped(path: str | Path) -> bool:
    """Whether the checkpoint at `path` was written by write_without_moments."""
    return bool(torch.load(str(path), map_location="cpu", weights_only=False).get(MOMENTS_DROPPED, False))


def main(argv: list[str] | None = None) -> int:
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.slim_checkpoint",
                                     description="Rewrite checkpoints in place without Adam's moments (for play, "
                                                 "evaluate, diagnose, explore; not for resuming a run)")
    parser.add_argument("checkpoints", nargs="+", type=Path, help="model_<it>.pt files")
    args = parser.parse_args(argv)
    bad = [str(p) for p in args.checkpoints if not p.is_file() or p.suffix != ".pt"]
    if bad:  # all refused before any is rewritten
        print(f"error: not checkpoint files (model_<it>.pt): {', '.join(bad)}", file=sys.stderr)
        return 2
    for path in args.checkpoints:
        try:
            if moments_dropped(path):
                print(f"{path}: already without moments ({path.stat().st_size / 1e6:.2f} MB)")
                continue
            before = path.stat().st_size
            after = write_without_moments(path, path)
        except Exception as err:  # noqa: BLE001 - a file torch cannot read is reported, the rest go on
            print(f"error: {path}: {' '.join(str(err).split())[:200]}", file=sys.stderr)
            return 1
        print(f"{path}: {before / 1e6:.2f} -> {after / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
