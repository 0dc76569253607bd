"""Diagnose every finished run of a grid at its final checkpoint, for the report's "where we differ":

    python tools/diagnose_grid.py --runs runs/fig4 --out docs/results/fig4/diagnose

For each finished run under --runs (ablate's layout: metrics rows = max_iterations) it runs
`python -m curiosity_rl.diagnose` with the policy's mean action into <out>/<task>/<run>/ (summary.txt,
episodes.csv, collisions.csv, hinge.png for the doors). A run whose summary.txt already names its final
checkpoint and the same episodes and seed is skipped, so the command can be rerun as the grid grows. Run it
on the grid's --out, not on the archive: the archive keeps a finished run's checkpoint only for the best run
of its formulation, and a finished run without its final checkpoint is reported and left out.

With --strip, each finished run without a `strip.png` also gets one: 4 frames (at 1, 3, 5 and 7.5 s) of
`python -m curiosity_rl.play --episodes 2` at the final checkpoint with the same rollout seed. A strip already
there is kept, also with --force (the figures' pages link them).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from curiosity_rl import diagnose  # noqa: E402
from curiosity_rl import run_dir as R  # noqa: E402
from curiosity_rl.grid_archive import ArchiveError, runs_under  # noqa: E402

STRIP_FILE = "strip.png"
STRIP_TIMES_S = (1.0, 3.0, 5.0, 7.5)
STRIP_EPISODES = 2
STRIP_MAX_STEPS: int | None = None  # policy steps per played episode (None: whole episodes; tests shorten it)


def final_checkpoint(run: Path, max_iterations: int) -> Path | None:
    """The run's last checkpoint when it is its final one (rsl_rl saves model_<max_iterations - 1> ... or
    model_<max_iterations> at the end), else None."""
    latest = R.latest_checkpoint(run)
    if latest is None:
        return None
    iteration = int(latest.stem.split("_")[-1])
    return latest if iteration >= max_iterations - 1 else None


def is_current(summary: Path, header: str) -> bool:
    return summary.is_file() and summary.read_text().startswith(header)


def draw_strip(run: Path, checkpoint: Path, target: Path, seed: int) -> str:
    """Render `play --episodes 2` at `checkpoint` and write its frame strip to target/strip.png; returns a
    line for the log."""
    from curiosity_rl import play
    from curiosity_rl.figures import save_array
    from frame_strip import frame_strip  # tools/, beside this script

    with tempfile.TemporaryDirectory() as tmp:
        video = Path(tmp) / "play.mp4"
        limit = [] if STRIP_MAX_STEPS is None else ["--max-steps", str(STRIP_MAX_STEPS)]
        code = play.main(["--run", str(run), "--checkpoint", checkpoint.name, "--video", str(video),
                          "--episodes", str(STRIP_EPISODES), "--seed", str(seed), *limit])
        if code != 0:
            return f"FAILED (play exit {code}) strip of {run}"
        try:
            strip = frame_strip(str(video), list(STRIP_TIMES_S))
        except ValueError as err:  # e.g. both episodes ended before the last frame's time
            return f"FAILED strip of {run}: {err}"
    target.mkdir(parents=True, exist_ok=True)
    save_array(strip, target / STRIP_FILE)
    return f"drew {target / STRIP_FILE}"


def diagnose_grid(runs: Path, out: Path, episodes: int, seed: int, force: bool = False,
                  strip: bool = False) -> list[str]:
    """Diagnose each finished run not yet diagnosed at its final checkpoint (every finished run with
    `force`, e.g. after diagnose records more per episode), and with `strip` draw the frame strip of each
    finished run that has none; returns a line per run and strip."""
    lines = []
    for state in runs_under(runs):
        if not state.finished:
            continue
        ckpt = final_checkpoint(state.path, state.max_iterations)
        if ckpt is None:
            lines.append(f"skipped {state.rel}: finished, but its final checkpoint is not here")
            continue
        target = out / state.rel
        header = f"{diagnose.summary_header(f'{state.path}, {ckpt.name}', False, seed)}\n{episodes} episodes:"
        if not force and is_current(target / diagnose.SUMMARY_FILE, header):
            lines.append(f"up to date {state.rel}")
        else:
            code = diagnose.main(["--run", str(state.path), "--checkpoint", ckpt.name, "--episodes",
                                  str(episodes), "--seed", str(seed), "--out", str(target)])
            lines.append(f"{'diagnosed' if code == 0 else f'FAILED (exit {code})'} {state.rel} at {ckpt.name}")
        if strip and not (target / STRIP_FILE).exists():
            lines.append(draw_strip(state.path, ckpt, target, seed))
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python tools/diagnose_grid.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=Path, required=True, help="the grid's --out (e.g. runs/fig4)")
    parser.add_argument("--out", type=Path, required=True, help="e.g. docs/results/fig4/diagnose")
    parser.add_argument("--episodes", type=int, default=256, help="one per env")
    parser.add_argument("--seed", type=int, default=777, help="the rollouts' seed (not a training seed)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (MuJoCo's: the run's config)")
    parser.add_argument("--force", action="store_true", help="diagnose again the runs already diagnosed (their "
                        "other files, e.g. a frame strip, are kept)")
    parser.add_argument("--strip", action="store_true", help=f"also draw {STRIP_FILE} for each finished run "
                        "that has none (renders offscreen: MUJOCO_GL=egl)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        print(f"error: --episodes must be >= 1, got {args.episodes}", file=sys.stderr)
        return 2
    import torch

    torch.set_num_threads(args.threads)
    try:
        lines = diagnose_grid(args.runs, args.out, args.episodes, args.seed, args.force, args.strip)
    except ArchiveError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for line in lines:
        print(line, file=sys.stderr)
    return 1 if any(line.startswith("FAILED") for line in lines) else 0


if __name__ == "__main__":
    sys.exit(main())
