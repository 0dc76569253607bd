"""Can the robot stand up from the paper's four-wheel spawn? A searched, scripted (not learned) stand-up.

    python benchmarks/standup_probe.py                              # search, then evaluate on fresh spawns
    python benchmarks/standup_probe.py --generations 0 --load S.json   # evaluate a saved script only
    python benchmarks/standup_probe.py --video docs/results/standup_probe.mp4 --load S.json
    python benchmarks/standup_probe.py --generations 0 --load S.json --record demos.npz   # env.spawn.standup_demos

The env is the push door's as trained (same MJCF, actuators, gains, torque limits, terminations, physics), with
the paper's spawn (`spawn.biped_fraction` 0: four wheels, Table 3's +-0.5 rad joint deviation, friction, added
base mass, spawn position and yaw). The script sends joint targets through the policy's own action interface
(leg target = default + leg_action_scale * action, wheel velocity = wheel_action_scale * action) at the policy
rate, left and right legs alike, hip abduction at 0:
  phase 0  `settle` s at a searched quadruped pose (front HFE, KFE; hind HFE, KFE): removes the spawn's joint
           deviation, so that the motion starts from nearly one state;
  phase k  (k = 1..K) d_k s at the keyframe's targets (front HFE, KFE, hind HFE, KFE, front and hind wheel
           velocity); the PD actuators track them, so the motion is dynamic where the targets jump;
  hold     the biped action centre (zero action), wheels at zero velocity, until `--horizon` s.
A spawn counts as stood up when, before any termination of the env, the standing condition of the training
metric holds on one policy step: base x-axis within 30 degrees of vertical, base centre above 0.8 m, nothing but
the wheels touching. Balancing afterwards is the policy's job, not the script's; how long the hold keeps the
robot standing is reported as well.
The search is the cross-entropy method over the script's parameters: each generation draws a population of
scripts, runs each on `--spawns` fresh spawns at once (one batch of population x spawns envs), and refits a
Gaussian to the elite. The fitness of a script is its stood-up fraction plus 0.3 x how close it got (before a
termination, the largest of min(cos of the base x-axis to vertical / cos 30 deg, base height / 0.8 m, 1), halved
on steps where anything but a wheel touches), which gives the search a slope before any spawn stands. The final
script is evaluated on `--eval-spawns` spawns never used in the search.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
import torch

from curiosity_rl.envs import constants as C
from curiosity_rl.envs.registry import make
from curiosity_rl.envs.standup_demos import StandUpDemos

POLICY_DT = 0.02  # s; checked against the env's step_dt
# Searched parameters: name, lower bound, upper bound (rad, rad/s or s).
SETTLE_PARAMS = [("settle_f_hfe", -0.5, 1.5), ("settle_f_kfe", -2.0, 0.0),
                 ("settle_h_hfe", -1.5, 0.5), ("settle_h_kfe", 0.0, 2.0)]
KEY_PARAMS = [("dur", 0.04, 0.8), ("f_hfe", -1.5, 2.0), ("f_kfe", -2.5, 0.3), ("h_hfe", -1.5, 2.5),
              ("h_kfe", -0.4, 2.5), ("f_wheel", -40.0, 40.0), ("h_wheel", -40.0, 40.0)]


def parameter_bounds(keyframes: int) -> tuple[list[str], np.ndarray, np.ndarray]:
    names = [n for n, _, _ in SETTLE_PARAMS] + [f"k{k}_{n}" for k in range(keyframes) for n, _, _ in KEY_PARAMS]
    rows = SETTLE_PARAMS + KEY_PARAMS * keyframes
    return names, np.array([lo for _, lo, _ in rows]), np.array([hi for _, _, hi in rows])


class ScriptedStandUp:
    """Actions of one script per env, as a function of time since the episode started."""

    def __init__(self, env, params: np.ndarray, keyframes: int, settle: float):
        self.env, self.keyframes, self.settle = env, keyframes, settle
        self.params = params  # (num_envs, nparams)
        legs = list(C.LEG_JOINTS)
        self.f_hfe = [legs.index(f"{leg}_HFE") for leg in ("LF", "RF")]
        self.f_kfe = [legs.index(f"{leg}_KFE") for leg in ("LF", "RF")]
        self.h_hfe = [legs.index(f"{leg}_HFE") for leg in ("LH", "RH")]
        self.h_kfe = [legs.index(f"{leg}_KFE") for leg in ("LH", "RH")]
        wheels = list(C.WHEEL_JOINTS)
        self.f_wheel = [C.NUM_LEG_JOINTS + i for i, w in enumerate(wheels) if w.startswith(("LF", "RF"))]
        self.h_wheel = [C.NUM_LEG_JOINTS + i for i, w in enumerate(wheels) if w.startswith(("LH", "RH"))]
        n = len(SETTLE_PARAMS)
        keys = params[:, n:].reshape(len(params), keyframes, len(KEY_PARAMS))
        self.key_targets = keys[:, :, 1:]  # (N, K, 6)
        self.key_end = settle + np.cumsum(keys[:, :, 0], axis=1)  # (N, K) end time of each keyframe

    def actions(self, t: float) -> np.ndarray:
        """(num_envs, 16) actions at time t (s) since the spawn."""
        env, p = self.env, self.params
        n = len(p)
        target = np.tile(env.default_joint_pos[: C.NUM_LEG_JOINTS], (n, 1))  # the hold: the biped action centre
        wheel_vel = np.zeros((n, len(C.WHEEL_JOINTS)))
        f_hfe, f_kfe, h_hfe, h_kfe = (np.full(n, np.nan) for _ in range(4))
        f_wheel, h_wheel = np.zeros(n), np.zeros(n)
        settling = np.full(n, t < self.settle)
        f_hfe[settling], f_kfe[settling], h_hfe[settling], h_kfe[settling] = p[settling, :4].T
        key = np.argmax(t < self.key_end, axis=1)  # the first keyframe not yet over
        in_key = ~settling & (t < self.key_end[:, -1])
        rows = self.key_targets[np.flatnonzero(in_key), key[in_key]]
        f_hfe[in_key], f_kfe[in_key], h_hfe[in_key], h_kfe[in_key], f_wheel[in_key], h_wheel[in_key] = rows.T
        scripted = settling | in_key
        for cols, values in ((self.f_hfe, f_hfe), (self.f_kfe, f_kfe), (self.h_hfe, h_hfe), (self.h_kfe, h_kfe)):
            target[np.ix_(scripted, cols)] = values[scripted, None]
        haa = [list(C.LEG_JOINTS).index(f"{leg}_HAA") for leg in C.LEGS]
        target[np.ix_(scripted, haa)] = 0.0
        wheel_vel[:, [i - C.NUM_LEG_JOINTS for i in self.f_wheel]] = f_wheel[:, None]
        wheel_vel[:, [i - C.NUM_LEG_JOINTS for i in self.h_wheel]] = h_wheel[:, None]
        legs = (target - env.default_joint_pos[: C.NUM_LEG_JOINTS]) / env.leg_action_scale
        return np.concatenate([legs, wheel_vel / env.wheel_action_scale], axis=1)


class StandUpRecorder:
    """A step observer: per env, whether and when it first stood, how far up it got, how long it kept standing,
    until its first episode ended."""

    def __init__(self, env):
        n = env.num_envs
        self.alive = np.ones(n, dtype=bool)
        self.stood_at = np.full(n, np.nan)
        self.max_x_up = np.full(n, -1.0)
        self.max_score = np.zeros(n)
        self.standing_steps = np.zeros(n, dtype=int)
        self.end_reason = np.array([""] * n, dtype=object)
        self.step = 0
        # For the closeness score; whether a robot stands is the env's own test (the training metric's).
        self.cos, self.height = env._standing_cos, env._standing_height

    def __call__(self, env, state, terminations, time_outs, done_ids) -> None:
        self.step += 1
        live = self.alive
        standing = env._standing(state)
        first = live & standing & np.isnan(self.stood_at)
        self.stood_at[first] = self.step * env.step_dt
        self.standing_steps[live & standing] += 1
        self.max_x_up[live] = np.maximum(self.max_x_up[live], state["base_x_up"][live])
        # How close to standing, in [0, 1]: the worse of the tilt and the height criteria, halved while
        # anything but a wheel touches.
        score = np.clip(np.minimum(state["base_x_up"] / self.cos, state["base_height"] / self.height), 0, 1)
        score = np.where(state["robot_contacts"].any(axis=1), 0.5 * score, score)
        self.max_score[live] = np.maximum(self.max_score[live], score[live])
        ended = np.zeros(env.num_envs, dtype=bool)
        ended[done_ids] = True
        for name, fired in terminations.items():
            self.end_reason[live & fired & (self.end_reason == "")] = name
        self.end_reason[live & ended & (self.end_reason == "")] = "time_out"
        self.alive &= ~ended


def rollout(env, params: np.ndarray, keyframes: int, settle: float, horizon: float,
            film=None) -> StandUpRecorder:
    """Run every env's script from a fresh spawn for `horizon` s (its first episode only); `film(step)` is
    called after every step when given."""
    script = ScriptedStandUp(env, params, keyframes, settle)
    recorder = StandUpRecorder(env)
    env.step_observers.append(recorder)
    try:
        env.reset()
        if film is not None:
            film(-1, recorder)
        for i in range(int(round(horizon / env.step_dt))):
            env.step(torch.from_numpy(script.actions(i * env.step_dt)).float())
            if film is not None:
                film(i, recorder)
    finally:
        env.step_observers.remove(recorder)
    return recorder


class StateRecorder:
    """A `film` callback keeping every env's robot state (base free joint, actuated joints) after the reset and
    after every step."""

    def __init__(self, env):
        self.env = env
        self.qpos, self.qvel = [], []

    def __call__(self, step: int, recorder: StandUpRecorder) -> None:
        env = self.env
        self.qpos.append(np.concatenate([env.qpos[:, env.base_qadr: env.base_qadr + 7], env.qpos[:, env.act_qadr]], 1))
        self.qvel.append(np.concatenate([env.qvel[:, env.base_dadr: env.base_dadr + 6], env.qvel[:, env.act_dadr]], 1))

    def demos(self, recorder: StandUpRecorder, count: int) -> StandUpDemos:
        """The first `count` envs that stood, each from its spawn to the state it first stood in."""
        stood = np.flatnonzero(~np.isnan(recorder.stood_at))[:count]
        if stood.size == 0:
            raise RuntimeError("no spawn stood up: nothing to record")
        length = np.round(recorder.stood_at[stood] / self.env.step_dt).astype(int)
        steps = int(length.max()) + 1
        qpos = np.stack(self.qpos[:steps], axis=1)[stood]
        qvel = np.stack(self.qvel[:steps], axis=1)[stood]
        return StandUpDemos(qpos=qpos, qvel=qvel, length=length, step_dt=self.env.step_dt)


def film_envs(env, path: str, count: int):
    """A `film` callback writing the first `count` envs side by side to an mp4, every other step."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from curiosity_rl.video import FollowCamera, SimView, VideoWriter, draw_overlay

    views = [SimView(env.sim, i) for i in range(count)]
    cameras = [FollowCamera(v, env.base_id, width=320, height=320, distance=3.0, azimuth=90, elevation=-10)
               for v in views]
    writer = VideoWriter(path, fps=1 / (2 * env.step_dt))

    def film(step: int, recorder: StandUpRecorder) -> None:
        if step % 2:
            return
        tiles = []
        for i, (view, cam) in enumerate(zip(views, cameras)):
            view.update()
            state = "stood" if not np.isnan(recorder.stood_at[i]) else ""
            if not recorder.alive[i]:
                state = f"{state} ended: {recorder.end_reason[i]}".strip()
            tiles.append(draw_overlay(cam.render(), [f"env {i}  t {step * env.step_dt:.2f} s", state]))
        writer.append(np.concatenate(tiles, axis=1))

    film.close = writer.close
    return film


def summarize(recorder: StandUpRecorder, step_dt: float) -> dict:
    stood = ~np.isnan(recorder.stood_at)
    reasons = {r: int((recorder.end_reason == r).sum()) for r in sorted(set(recorder.end_reason))}
    return {
        "envs": int(stood.size), "stood_up": float(stood.mean()),
        "median_time_to_stand_s": float(np.nanmedian(recorder.stood_at)) if stood.any() else None,
        "mean_standing_s_of_those": float(recorder.standing_steps[stood].mean() * step_dt) if stood.any() else None,
        "mean_max_cos_x_up": float(recorder.max_x_up.mean()),
        "mean_max_standing_score": float(recorder.max_score.mean()),
        "first_episode_end": reasons,
    }


def cem(env, args, rng) -> tuple[np.ndarray, list[dict]]:
    names, lo, hi = parameter_bounds(args.keyframes)
    mean, std = (lo + hi) / 2, (hi - lo) / 4
    history = []
    for gen in range(args.generations):
        start = time.perf_counter()
        pop = np.clip(mean + std * rng.standard_normal((args.population, len(names))), lo, hi)
        pop[0] = np.clip(mean, lo, hi)  # the current mean is always tried
        params = np.repeat(pop, args.spawns, axis=0)
        rec = rollout(env, params, args.keyframes, args.settle, args.horizon)
        stood = (~np.isnan(rec.stood_at)).reshape(args.population, args.spawns).mean(axis=1)
        up = rec.max_x_up.reshape(args.population, args.spawns).mean(axis=1)
        fitness = stood + 0.3 * rec.max_score.reshape(args.population, args.spawns).mean(axis=1)
        elite = np.argsort(fitness)[-args.elite:]
        mean = pop[elite].mean(axis=0)
        std = np.maximum(0.8 * std + 0.2 * pop[elite].std(axis=0), 0.02 * (hi - lo))
        row = {"generation": gen, "best_stood": float(stood.max()), "elite_stood": float(stood[elite].mean()),
               "mean_script_stood": float(stood[0]), "best_max_cos": float(up.max()),
               "best_score": float(rec.max_score.reshape(args.population, args.spawns).mean(axis=1).max()),
               "seconds": round(time.perf_counter() - start, 1)}
        history.append(row)
        print(json.dumps(row), flush=True)
    return mean, history


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--generations", type=int, default=40)
    p.add_argument("--population", type=int, default=48)
    p.add_argument("--spawns", type=int, default=8, help="fresh spawns per script and generation")
    p.add_argument("--elite", type=int, default=8)
    p.add_argument("--keyframes", type=int, default=3)
    p.add_argument("--settle", type=float, default=0.6, help="s at the searched quadruped pose")
    p.add_argument("--horizon", type=float, default=4.0, help="s simulated per spawn (< the 8 s episode)")
    p.add_argument("--eval-spawns", type=int, default=1024)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--load", help="a script JSON written by --save: start the search from it (or only evaluate)")
    p.add_argument("--save", help="write the searched script, its evaluation and the search history here")
    p.add_argument("--video", help="film the first --video-envs spawns of the evaluation to this mp4")
    p.add_argument("--video-envs", type=int, default=4)
    p.add_argument("--record", help="write the evaluation's stand-ups to this npz (env.spawn.standup_demos)")
    p.add_argument("--record-count", type=int, default=128, help="stand-ups kept by --record")
    p.add_argument("--set", action="append", default=[], help="dotted env override, e.g. env.control.actuator=dc_motor")
    args = p.parse_args(argv)
    if args.elite > args.population:
        p.error(f"--elite ({args.elite}) must not exceed --population ({args.population})")
    torch.set_num_threads(args.threads)
    overrides = ["env.spawn.biped_fraction=0", f"env.sim.nthread={args.threads}", *args.set]
    rng = np.random.default_rng(args.seed)
    names, lo, hi = parameter_bounds(args.keyframes)
    history = []
    if args.load:
        saved = json.load(open(args.load))
        if saved["keyframes"] != args.keyframes:
            p.error(f"{args.load} has {saved['keyframes']} keyframes; pass --keyframes {saved['keyframes']}")
        script = np.array([saved["script"][n] for n in names])
        args.settle, args.horizon = saved["settle"], max(args.horizon, saved["horizon"])
    if args.generations > 0:
        env = make("push_door", args.population * args.spawns, seed=args.seed, overrides=overrides)
        if abs(env.step_dt - POLICY_DT) > 1e-9:
            print(f"note: policy step {env.step_dt} s", file=sys.stderr)
        script, history = cem(env, args, rng)
        del env
    elif not args.load:
        p.error("--generations 0 needs --load")
    env = make("push_door", args.eval_spawns, seed=args.seed + 1000, overrides=overrides)
    if args.video and args.record:
        p.error("--video and --record are separate runs")
    film = film_envs(env, args.video, min(args.video_envs, args.eval_spawns)) if args.video else None
    film = StateRecorder(env) if args.record else film
    rec = rollout(env, np.repeat(script[None], args.eval_spawns, axis=0), args.keyframes, args.settle, args.horizon,
                  film)
    if args.video:
        film.close()
        print(f"video: {args.video}")
    if args.record:
        demos = film.demos(rec, args.record_count)
        demos.save(args.record)
        print(f"recorded {demos.length.size} stand-ups ({demos.length.min()}-{demos.length.max()} steps): "
              f"{args.record}")
    result = summarize(rec, env.step_dt)
    print(json.dumps(result, indent=1))
    if args.save:
        with open(args.save, "w") as f:
            json.dump({"keyframes": args.keyframes, "settle": args.settle, "horizon": args.horizon,
                       "overrides": overrides, "seed": args.seed, "script": dict(zip(names, script.tolist())),
                       "evaluation": result, "search": history}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
