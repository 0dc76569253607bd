"""How long the package stays unsupported, with the package termination switched off.

The package termination (A.1) ends an episode at the first policy step in which the package touches neither
the table nor a front wheel away from the bin. This probe rolls a trained policy out with that termination
off and measures each stretch of consecutive unsupported steps: how long it lasts and how it ends (the
package back on the table or a wheel, in the near-bin zone, or the episode's end). Short stretches that end
supported are hops of a knocked package, not throws; a package dropped off the table falls for 0.38 s.

    python benchmarks/package_support.py --run runs/pkg_default/package/curiosity_cw100_seed2 --checkpoint model_700.pt
    python benchmarks/package_support.py --run ... --at-termination   # the package where the termination fires

Actions are sampled as in training (`--mean` for the policy's mean). One thread; 256 episodes take ~30 s.
"""

from __future__ import annotations

import argparse
import collections
import sys

import numpy as np

from curiosity_rl.rollout import RunError, open_rollout

LIMITS = (1, 2, 3, 5, 10, 20)


class StretchRecorder:
    """A step observer: lengths of the unsupported stretches of each env's first episode, and how each ended."""

    def __init__(self, num_envs: int):
        self.current = np.zeros(num_envs, dtype=np.int64)
        self.first_seen = np.zeros(num_envs, dtype=bool)
        self.finished = np.zeros(num_envs, dtype=bool)
        self.lengths: list[int] = []
        self.first_lengths: list[int] = []
        self.endings: collections.Counter = collections.Counter()

    def _close(self, ids: np.ndarray, ending) -> None:
        for i in ids:
            self.lengths.append(int(self.current[i]))
            self.endings[ending[i] if isinstance(ending, np.ndarray) else ending] += 1
            if not self.first_seen[i]:
                self.first_lengths.append(int(self.current[i]))
                self.first_seen[i] = True
        self.current[ids] = 0

    def __call__(self, env, state, terminations, time_outs, done_ids) -> None:
        live = ~self.finished
        unsupported = ~state["package_supported"] & ~state["package_near_bin"] & live
        back = live & (self.current > 0) & ~unsupported
        ending = np.where(state["package_near_bin"], "near the bin", "supported again")
        self._close(np.flatnonzero(back), ending)
        self.current[unsupported] += 1
        done = np.asarray(done_ids, dtype=np.int64)
        done = done[~self.finished[done]]
        self._close(done[self.current[done] > 0], "episode end")
        self.finished[done] = True


class TerminationRecorder:
    """A step observer, termination on: the package's state, and what it touches right after the step, at
    each env's first package termination."""

    def __init__(self, env):
        import mujoco

        from curiosity_rl.diagnose import partner_name

        self.env, self.mujoco, self.partner_name = env, mujoco, partner_name
        self.model = env.model
        self.data = mujoco.MjData(self.model)
        self.finished = np.zeros(env.num_envs, dtype=bool)
        self.rows: list[tuple[float, float, float]] = []  # height above the start, vertical, horizontal speed
        self.touching: collections.Counter = collections.Counter()

    def __call__(self, env, state, terminations, time_outs, done_ids) -> None:
        m, d = self.model, self.data
        for sim in np.asarray(done_ids, dtype=np.int64):
            if self.finished[sim]:
                continue
            self.finished[sim] = True
            if not terminations["package_unsupported"][sim]:
                continue
            vel = state["package_vel"][sim]
            self.rows.append((float(state["package_pos"][sim, 2] - env.package_qpos0[2]), float(vel[2]),
                              float(np.linalg.norm(vel[:2]))))
            env.sim.env_model_and_data(int(sim), m, d)
            self.mujoco.mj_forward(m, d)  # the contacts of the state after the step (the sensors lag a substep)
            touched = set()
            for con in d.contact[: d.ncon]:
                bodies = m.geom_bodyid[con.geom1], m.geom_bodyid[con.geom2]
                if env.package_id in bodies:
                    other = con.geom2 if bodies[0] == env.package_id else con.geom1
                    touched.add(m.geom(other).name or self.partner_name(m, other))
            self.touching.update(touched or {"nothing"})


def termination_report(rec: TerminationRecorder, episodes: int) -> str:
    rows = np.array(rec.rows).reshape(-1, 3)
    lines = [f"{episodes} episodes, {len(rows)} ended by the package termination"]
    for name, col in zip(("height above its start (m)", "vertical speed (m/s)", "horizontal speed (m/s)"), rows.T):
        if col.size:
            lines.append(f"  {name:<28} median {np.median(col):+.3f}, 10-90% {np.percentile(col, 10):+.3f} .. "
                         f"{np.percentile(col, 90):+.3f}")
    lines.append("  touching right after the step: " + ", ".join(f"{k} {v}" for k, v in rec.touching.most_common()))
    return "\n".join(lines)


def report(rec: StretchRecorder, episodes: int, step_dt: float) -> str:
    lengths, first = np.array(rec.lengths), np.array(rec.first_lengths)
    if lengths.size == 0:
        return f"{episodes} episodes: the package was never unsupported away from the bin"
    lines = [f"{episodes} episodes, {int(rec.first_seen.sum())} with an unsupported package; {lengths.size} stretches, "
             f"ended: " + ", ".join(f"{k} {v}" for k, v in rec.endings.most_common()),
             "stretches lasting at most k policy steps (all / the first of each episode):"]
    for k in LIMITS:
        lines.append(f"  k = {k:2d} ({k * step_dt:.2f} s): {np.mean(lengths <= k):6.1%} / {np.mean(first <= k):6.1%}")
    lines.append(f"  longest: {np.sort(lengths)[-5:].tolist()} steps")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", required=True, help="package training run directory")
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--episodes", type=int, default=256, help="one per env")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--mean", action="store_true", help="the policy's mean action instead of samples")
    parser.add_argument("--at-termination", action="store_true",
                        help="keep the termination on and report the package's state where it ends episodes")
    args = parser.parse_args(argv)
    overrides = ["env.sim.nthread=1"] + ([] if args.at_termination else ["env.terminations.package_unsupported=false"])
    try:
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        env, policy, cfg = open_rollout(args.run, None, args.episodes, args.seed, args.checkpoint,
                                        random=False, overrides=overrides, stochastic=not args.mean)
    except (RunError, ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if env.task_kind != "package":
        print(f"error: {args.run} is a {env.task_kind} run; this probe needs a package run", file=sys.stderr)
        return 2
    rec = TerminationRecorder(env) if args.at_termination else StretchRecorder(env.num_envs)
    env.step_observers.append(rec)
    obs = env.reset()
    for _ in range(env.max_episode_length):
        obs, *_ = env.step(policy(obs))
        if rec.finished.all():
            break
    print(termination_report(rec, env.num_envs) if args.at_termination else report(rec, env.num_envs, env.step_dt))
    return 0


if __name__ == "__main__":
    sys.exit(main())
