"""Roll out a policy and film it: `python -m curiosity_rl.play --run runs/push_door/curiosity_cw100_seed1
--video out.mp4 [--rerun out.rrd]`.

The policy's mean action drives one env built from the run's config (its randomisation included); the
camera follows the robot. `--random-policy` shows a scene without a checkpoint (`--task` picks it when there
is no `--run`). Rendering is offscreen: MUJOCO_GL=egl by default, osmesa as the fallback.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def _progress(done: int, total: int, start: float, label: str) -> None:
    """A progress bar on a terminal; one line per tenth of the rollout in a log file."""
    tty = sys.stderr.isatty()
    if not tty and done < total and done % max(1, total // 10):
        return
    width = 30
    filled = int(width * done / max(total, 1))
    rate = done / max(time.perf_counter() - start, 1e-9)
    eta = (total - done) / rate if rate > 0 else 0.0
    line = (f"{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} steps, "
            f"{rate:5.1f} steps/s, ETA {eta:4.0f} s")
    sys.stderr.write(("\r" + line + ("\n" if done >= total else "")) if tty else line + "\n")
    sys.stderr.flush()


def play(args: argparse.Namespace) -> dict:
    """Run the rollout; returns a summary (episodes, successes, frames, paths)."""
    if args.video is None and args.rerun is None:
        raise ValueError("nothing to write: give --video out.mp4 and/or --rerun out.rrd")
    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    if args.fps <= 0:
        raise ValueError(f"--fps must be > 0, got {args.fps}")
    if args.video is not None:
        from curiosity_rl.video import select_gl_backend

        select_gl_backend()  # must run before mujoco is imported

    from curiosity_rl.rerun_log import RerunRecorder
    from curiosity_rl.rollout import open_rollout
    from curiosity_rl.video import FollowCamera, SimView, VideoWriter, draw_overlay

    env, policy, cfg = open_rollout(args.run, args.task, 1, args.seed, args.checkpoint, args.random_policy,
                                    args.set)
    steps_per_episode = env.max_episode_length if args.max_steps is None else min(args.max_steps,
                                                                                  env.max_episode_length)
    total_steps = steps_per_episode * args.episodes
    view = SimView(env.sim, 0)
    camera = writer = recorder = None
    if args.video is not None:
        camera = FollowCamera(view, env.base_id, width=args.width, height=args.height, azimuth=args.azimuth,
                              distance=args.distance, elevation=args.elevation)
        writer = VideoWriter(args.video, fps=args.fps)
    if args.rerun is not None:
        recorder = RerunRecorder(args.rerun, env.model, app_id=f"curiosity_rl_{env.env_cfg['task']['kind']}")

    obs = env.reset()
    successes, episode_task = [], 0.0
    episode, step_in_episode, next_frame_time = 0, 0, 0.0
    start = time.perf_counter()
    label = "random policy" if args.random_policy else Path(str(policy.checkpoint)).name
    for step in range(total_steps):
        t = step_in_episode * env.step_dt
        intrinsic = policy.intrinsic_reward(obs)
        actions = policy(obs)
        view.update()
        # Frames at the video's rate: the policy step closest to each 1/fps tick.
        if writer is not None and t + 1e-9 >= next_frame_time:
            lines = [f"episode {episode + 1}/{args.episodes}  t {t:5.2f} s",
                     f"task reward {episode_task:6.2f}",
                     f"success {'yes' if bool(env.step_success[0]) else 'no'}"]
            if intrinsic is not None:
                lines.append(f"intrinsic {float(intrinsic[0]):.3f}")
            frame = camera.render()
            writer.append(frame if args.no_overlay else draw_overlay(frame, lines))
            next_frame_time += 1.0 / args.fps
        if recorder is not None:
            scalars = {"task_reward": float(env.rewards.last_group_rewards["task"][0]) / env.step_dt,
                       "success": float(env.step_success[0]), **env.monitor(0)}
            if intrinsic is not None:
                scalars["intrinsic_reward"] = float(intrinsic[0])
            recorder.log_step(t, view.data.xpos, view.data.xquat, scalars, fov=env.camera_view(0))
        obs, _, dones, _ = env.step(actions)
        episode_task += float(env.rewards.last_group_rewards["task"][0])
        step_in_episode += 1
        if bool(dones[0]) or step_in_episode >= steps_per_episode:
            successes.append(bool(env.step_success[0]))
            if recorder is not None:
                recorder.log_event(step_in_episode * env.step_dt,
                                   f"episode {episode + 1} ends: {'success' if successes[-1] else 'no success'}")
            episode += 1
            if not bool(dones[0]):  # cut short by --max-steps: start the next episode from a fresh reset
                obs = env.reset()
            step_in_episode, next_frame_time, episode_task = 0, 0.0, 0.0
            if episode >= args.episodes:
                _progress(total_steps, total_steps, start, label)
                break
        _progress(step + 1, total_steps, start, label)
    if writer is not None:
        writer.close()
        camera.close()
    if recorder is not None:
        recorder.close()
    summary = {"episodes": len(successes), "successes": int(sum(successes)),
               "frames": writer.frames if writer is not None else 0,
               "video": str(args.video) if args.video else None, "rerun": str(args.rerun) if args.rerun else None}
    return summary


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.play", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", default=None, help="training run directory (config.yaml, model_<it>.pt)")
    parser.add_argument("--checkpoint", default=None, help="checkpoint file in the run (default: the latest)")
    parser.add_argument("--task", default=None, help="scene to show without --run (with --random-policy)")
    parser.add_argument("--random-policy", action="store_true", help="actions ~ N(0, 1), no checkpoint needed")
    parser.add_argument("--video", default=None, help="mp4 file to write")
    parser.add_argument("--rerun", default=None, help="rerun recording (.rrd) to write; open with `rerun FILE`")
    parser.add_argument("--episodes", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0, help="seed of the rollout's randomisation")
    parser.add_argument("--max-steps", type=int, default=None, help="cap on policy steps per episode")
    parser.add_argument("--fps", type=float, default=30.0, help="video frame rate (the policy runs at 50 Hz)")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    parser.add_argument("--azimuth", type=float, default=90.0, help="camera azimuth around the robot, degrees")
    parser.add_argument("--distance", type=float, default=4.5, help="camera distance from the robot, m")
    parser.add_argument("--elevation", type=float, default=-65.0,
                        help="camera elevation, degrees (negative: from above)")
    parser.add_argument("--no-overlay", action="store_true", help="frames without the text overlay")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="dotted override of the run's config, e.g. env.noise.enabled=false")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from curiosity_rl.video import RenderError

    try:
        summary = play(args)
    except (RenderError, ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"{summary['episodes']} episode(s), {summary['successes']} successful"
          + (f"; {summary['frames']} frames -> {summary['video']}" if summary["video"] else "")
          + (f"; recording -> {summary['rerun']} (open with: rerun {summary['rerun']})" if summary["rerun"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
