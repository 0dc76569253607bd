"""What a policy does and why its episodes end: `python -m curiosity_rl.diagnose --run <run dir>`.

Runs one episode per env (as evaluate.py) with the run's mean action (`--stochastic`: actions sampled as in
training), or a random one with `--task ... --random-policy`, and records per episode:
  - how it ended: time-out, or each termination that fired on its last step (collision, base_low, ...);
  - for collisions, which robot body touched what: the contacts of that last step, each as
    <robot body> x <partner>, the partner being floor, wall, door, handle, table, bin, package, or the
    robot's own body it touched (legs crossing), or `within_step` when the body's contact sensor fired
    on that step but the contact was over by the step's end (its partner is then not known);
  - how far the base travelled in the ground plane from where it was after the first step: the largest and
    the final distance, the final world-frame offset (dx, dy) and the path length ("stands without moving",
    the paper's words for extrinsic-only runs, as numbers);
  - door tasks: the largest and the final hinge angle, the largest handle angle, whether the door was
    unlocked, and the fraction of steps on which a hook (pull door) or a front wheel touched the door or
    the handle (on `--contact-envs` envs, sampled every step);
  - package: the largest displacement of the package, its final distance to the bin, the fraction of steps
    with a front wheel on it;
  - other tasks: how episodes ended and the collision contacts only.
Writes <out>/episodes.csv (one row per episode), <out>/collisions.csv (contact pairs at collision
terminations, counted), <out>/hinge.png (door tasks: histograms of the largest and final hinge angle) and
<out>/summary.txt, the summary it prints. Contacts are recomputed with mj_forward on the episode's last state, in
Python, for the terminated envs only: a diagnostic, not something training pays for.
"""

from __future__ import annotations

import argparse
import collections
import sys
from pathlib import Path

import mujoco
import numpy as np

from curiosity_rl.envs import constants as C
from curiosity_rl.evaluate import write_csv
from curiosity_rl.figures import save_figure

WHEEL_BODIES = set(C.WHEEL_BODIES)
WITHIN_STEP = "within_step"  # partner of a sensed contact that the episode's last state no longer holds


def partner_name(model: mujoco.MjModel, geom: int) -> str:
    """What a geom is, for the tables: a robot body's name, or the scene object it belongs to."""
    body = model.geom_bodyid[geom]
    if model.body_rootid[body] == model.body(C.BASE_BODY).id:
        return model.body(body).name
    name = model.geom(geom).name
    for prefix, label in (("wall", "wall"), ("door_panel", "door"), ("handle", "handle"), ("table", "table"),
                          ("bin", "bin"), ("package", "package"), ("floor", "floor")):
        if name.startswith(prefix):
            return label
    return name or f"geom{geom}"


class ContactReader:
    """Contacts of single envs of a batch, recomputed from their state."""

    def __init__(self, env):
        self.env = env
        self.model, self.data = env.sim.env_model_and_data(0)
        self.robot_root = self.model.body(C.BASE_BODY).id

    def pairs(self, sim: int) -> list[tuple[str, str]]:
        """(robot part, partner) of every contact of env `sim` that involves the robot."""
        self.env.sim.env_model_and_data(sim, self.model, self.data)
        mujoco.mj_forward(self.model, self.data)
        out = []
        for con in self.data.contact[: self.data.ncon]:
            a, b = partner_name(self.model, con.geom1), partner_name(self.model, con.geom2)
            geom_a, geom_b = self.model.geom(con.geom1).name, self.model.geom(con.geom2).name
            robot_a = self.model.body_rootid[self.model.geom_bodyid[con.geom1]] == self.robot_root
            robot_b = self.model.body_rootid[self.model.geom_bodyid[con.geom2]] == self.robot_root
            if not (robot_a or robot_b):
                continue
            if robot_b and not robot_a:
                a, b, geom_a, geom_b = b, a, geom_b, geom_a
            if "hook" in geom_a:
                a = geom_a.rsplit("_", 1)[0]  # LF_hook
            out.append((a, b if "hook" not in geom_b else geom_b.rsplit("_", 1)[0]))
        return out


def collision_pairs(seen: set[tuple[str, str]], sensed: list[str]) -> list[tuple[str, str]]:
    """The contacts recomputed on the last state, plus (body, WITHIN_STEP) for each body whose contact sensor
    fired on the last step without a contact left at its end: the sensors are read before the step's last
    substep is integrated, so a touch can be over by then (29% of the stand-up recipe's collision ends,
    docs/results/standing.md)."""
    touching = {a for a, _ in seen}
    return sorted(seen | {(body, WITHIN_STEP) for body in sensed if body not in touching})


def door_hinge_frame(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, float]:
    """(hinge xy, the closed door's direction from the hinge in the ground plane, the sign of its opening
    rotation about +z) of a door scene: a pull door opens towards the robot (+1 here), a push door away."""
    door = model.body(C.DOOR_BODY)
    hinge = model.joint(C.DOOR_HINGE)
    panel = model.geom("door_panel").pos[:2]
    return door.pos[:2].copy(), panel / np.linalg.norm(panel), float(np.sign(hinge.axis[2]))


def around_hinge(frame: tuple[np.ndarray, np.ndarray, float], xy: np.ndarray) -> tuple[float, float]:
    """A ground-plane point in polar coordinates about the door's hinge axis: its distance (m) and the hinge
    angle at which the door would point at it (rad, 0 = closed, in the door's opening direction; negative on
    the other side of the wall's plane when closed). A base at a distance below the door's width and an
    angle below 1.5 rad stands where the door must swing through to reach eq. (2)'s window."""
    hinge, closed, sign = frame
    v = np.asarray(xy, dtype=float) - hinge
    cross = closed[0] * v[1] - closed[1] * v[0]  # z of closed x v: the rotation from the closed door to v
    return float(np.hypot(*v)), float(np.arctan2(sign * cross, closed @ v))


class EpisodeRecorder:
    """A step observer of the env (env.step_observers) that fills one record per finished episode."""

    def __init__(self, env, contact_envs: int):
        self.env = env
        self.reader = ContactReader(env)
        self.task_kind = env.task_kind
        n = env.num_envs
        self.contact_envs = np.arange(min(contact_envs, n))
        self.steps = np.zeros(n)
        self.max_hinge = np.zeros(n)
        self.max_handle = np.zeros(n)
        self.touch_steps = collections.defaultdict(lambda: np.zeros(n))
        self.max_package_shift = np.zeros(n)
        # Base travel in the ground plane, from where the base is after the episode's first step: "stands without
        # moving" (the paper on extrinsic-only runs) is then a number.
        self.base_start = np.full((n, 2), np.nan)
        self.base_prev = np.full((n, 2), np.nan)
        self.max_travel = np.zeros(n)
        self.path_length = np.zeros(n)
        self.records: list[dict] = []
        self.collisions: collections.Counter = collections.Counter()
        self.finished = np.zeros(n, dtype=bool)
        if self.task_kind == "door":
            self.hinge_frame = door_hinge_frame(self.reader.model)

    def __call__(self, env, state, terminations, time_outs, done_ids) -> None:
        live = ~self.finished
        self.steps[live] += 1
        self._track_base(np.asarray(state["base_pos"])[:, :2], live)
        if self.task_kind == "door":
            self.max_hinge = np.maximum(self.max_hinge, state["q_hinge"])
            self.max_handle = np.maximum(self.max_handle, state["q_handle"])
        elif self.task_kind == "package":
            shift = np.linalg.norm(state["package_pos"][:, :2] - env.package_start, axis=1)
            self.max_package_shift = np.maximum(self.max_package_shift, shift)
        for sim in self.contact_envs[live[self.contact_envs]]:
            touched = {self._touch_label(a, b) for a, b in self.reader.pairs(int(sim))}
            for label in touched - {None}:
                self.touch_steps[label][sim] += 1
        for sim in done_ids:
            if self.finished[sim]:
                continue
            self.finished[sim] = True
            reasons = [name for name, flags in terminations.items() if flags[sim]]
            reason = "+".join(reasons) if reasons else ("time_out" if time_outs[sim] else "unknown")
            record = {"env": int(sim), "end": reason, "success": bool(env.step_success[sim]),
                      "length_s": float(self.steps[sim] * env.step_dt),
                      "max_base_travel_m": float(self.max_travel[sim]), "base_path_m": float(self.path_length[sim]),
                      **self._base_offset(state["base_pos"][sim, :2], sim)}
            if "collision" in reasons:
                seen = {(a, b) for a, b in self.reader.pairs(int(sim)) if a not in WHEEL_BODIES and "hook" not in a}
                sensed = [body for body, on in zip(C.COLLISION_BODIES, state["robot_contacts"][sim]) if on]
                pairs = collision_pairs(seen, sensed)
                record["collision_contacts"] = " ".join(f"{a}x{b}" for a, b in pairs)
                self.collisions.update(pairs)
            else:
                record["collision_contacts"] = ""
            if self.task_kind == "door":
                record |= {"max_hinge_rad": float(self.max_hinge[sim]), "final_hinge_rad": float(state["q_hinge"][sim]),
                           "max_handle_rad": float(self.max_handle[sim]), "unlocked": bool(env.unlocked[sim])}
                distance, angle = around_hinge(self.hinge_frame, state["base_pos"][sim, :2])
                record |= {"final_base_hinge_m": distance, "final_base_hinge_rad": angle}
            elif self.task_kind == "package":
                dx, dy = state["package_pos"][sim, :2] - env.package_start[sim]
                record |= {"max_package_shift_m": float(self.max_package_shift[sim]),
                           "final_package_bin_m": float(state["package_bin_dist"][sim]),
                           "final_package_dx_m": float(dx), "final_package_dy_m": float(dy)}
            if sim in self.contact_envs:
                for label, counts in self.touch_steps.items():
                    record[f"touch_{label}"] = float(counts[sim] / max(1.0, self.steps[sim]))
            self.records.append(record)

    def _track_base(self, xy: np.ndarray, live: np.ndarray) -> None:
        first = live & np.isnan(self.base_start[:, 0])
        self.base_start[first] = self.base_prev[first] = xy[first]
        self.max_travel[live] = np.maximum(self.max_travel[live],
                                           np.linalg.norm(xy[live] - self.base_start[live], axis=1))
        self.path_length[live] += np.linalg.norm(xy[live] - self.base_prev[live], axis=1)
        self.base_prev[live] = xy[live]

    def _base_offset(self, xy: np.ndarray, sim: int) -> dict:
        dx, dy = xy - self.base_start[sim]
        return {"final_base_travel_m": float(np.hypot(dx, dy)), "final_base_dx_m": float(dx),
                "final_base_dy_m": float(dy), "start_base_x_m": float(self.base_start[sim, 0]),
                "start_base_y_m": float(self.base_start[sim, 1]), "final_base_x_m": float(xy[0]),
                "final_base_y_m": float(xy[1])}

    def _touch_label(self, robot_part: str, partner: str) -> str | None:
        """Front-wheel and hook contacts with the task's objects, the interactions the task needs."""
        if partner not in ("door", "handle", "package"):
            return None
        if "hook" in robot_part:
            return f"hook_{partner}"
        if robot_part in C.FRONT_WHEEL_BODIES:
            return f"wheel_{partner}"
        return None


def diagnose(env, policy, contact_envs: int) -> EpisodeRecorder:
    """Run every env for one episode with `policy`; returns the filled recorder."""
    recorder = EpisodeRecorder(env, contact_envs)
    env.step_observers.append(recorder)
    obs = env.reset()
    try:
        for _ in range(env.max_episode_length):
            obs, _, _, _ = env.step(policy(obs))
            if recorder.finished.all():
                break
    finally:
        env.step_observers.remove(recorder)
    return recorder


def summary(recorder: EpisodeRecorder) -> str:
    records = recorder.records
    n = len(records)
    lines = [f"{n} episodes: success {sum(r['success'] for r in records) / n:.3f}", "", "how episodes ended:"]
    for end, count in collections.Counter(r["end"] for r in records).most_common():
        lines.append(f"  {end:<34} {count / n:6.1%}")
    if recorder.collisions:
        lines += ["", "contacts at collision terminations (robot part x partner; an episode may list several):"]
        for (a, b), count in recorder.collisions.most_common(20):
            lines.append(f"  {a + ' x ' + b:<34} {count}")
    lines += ["", base_travel_summary(records)]
    if recorder.task_kind == "door":
        hinge = np.array([r["max_hinge_rad"] for r in records])
        final = np.array([r["final_hinge_rad"] for r in records])
        lines += ["", f"door unlocked in {np.mean([r['unlocked'] for r in records]):.1%} of episodes; largest hinge "
                  f"angle: median {np.median(hinge):.2f} rad, >= 0.5 rad in {np.mean(hinge >= 0.5):.1%}, "
                  f">= 1.5 rad in {np.mean(hinge >= 1.5):.1%}; final angle in [1.5, 2.1] in "
                  f"{np.mean((final > 1.5) & (final < 2.1)):.1%}"]
    if recorder.task_kind == "package":
        lines += ["", package_summary(records)]
    touch = sorted({k for r in records for k in r if k.startswith("touch_")})
    sampled = [r for r in records if touch and touch[0] in r]
    if sampled:
        lines += ["", f"fraction of steps touching (mean over {len(sampled)} sampled episodes):"]
        for key in touch:
            values = [r.get(key, 0.0) for r in sampled]
            lines.append(f"  {key[6:]:<20} {np.mean(values):.3f} (any contact in {np.mean(np.array(values) > 0):.1%})")
    return "\n".join(lines)


def base_travel_summary(records: list[dict]) -> str:
    """How far the base moved in the ground plane (from its place after the first step), median [10%, 90%]."""
    def spread(key: str) -> str:
        x = np.array([r[key] for r in records])
        return f"{np.median(x):.2f} [{np.percentile(x, 10):.2f}, {np.percentile(x, 90):.2f}] m"
    return (f"base travel (median [10%, 90%]): largest {spread('max_base_travel_m')}, at the end "
            f"{spread('final_base_travel_m')} (world dx {spread('final_base_dx_m')}, dy {spread('final_base_dy_m')}), "
            f"path {spread('base_path_m')}")


def package_summary(records: list[dict]) -> str:
    """Where the package went: its largest shift and its final offset from where it started (x away from the
    robot's side of the table, y < 0 towards the bin), split by how the episode ended."""
    shift = np.array([r["max_package_shift_m"] for r in records])
    lines = [f"package: largest shift median {np.median(shift):.3f} m (10-90%: {np.percentile(shift, 10):.3f}-"
             f"{np.percentile(shift, 90):.3f}); final offset from its start (dx, dy), median [10%, 90%]:"]
    for end in sorted({r["end"] for r in records}):
        group = [r for r in records if r["end"] == end]
        dx = np.array([r["final_package_dx_m"] for r in group])
        dy = np.array([r["final_package_dy_m"] for r in group])
        lines.append(f"  {end:<34} n {len(group):4d}  dx {np.median(dx):+.2f} [{np.percentile(dx, 10):+.2f}, "
                     f"{np.percentile(dx, 90):+.2f}]  dy {np.median(dy):+.2f} [{np.percentile(dy, 10):+.2f}, "
                     f"{np.percentile(dy, 90):+.2f}]  dy < -0.2 (bin side) {np.mean(dy < -0.2):.0%}")
    return "\n".join(lines)


SUMMARY_FILE = "summary.txt"


def summary_header(source: str, stochastic: bool, seed: int) -> str:
    """summary.txt's first line: what was rolled out (`<run>, <checkpoint>` or `random policy`), how, which seed."""
    return f"# {source}; {'sampled actions' if stochastic else 'mean action'}; seed {seed}"


def diagnoses_table(root: Path) -> str | None:
    """A markdown table of the diagnoses under root/diagnose/<task>/<run>/ (tools/diagnose_grid.py's layout),
    one row per run: success with the mean action, how episodes ended, how far the base went, what the task
    object did; None when there are none."""
    import csv

    found = sorted((root / "diagnose").glob("*/*/episodes.csv")) if (root / "diagnose").is_dir() else []
    if not found:
        return None
    lines = ["| run | checkpoint | episodes | success | time-out / collision / other | base travel at the end, "
             "median [10%, 90%] (m) | task object |", "|---|---|---|---|---|---|---|"]
    for path in found:
        with open(path, newline="") as f:
            records = list(csv.DictReader(f))
        if not records:
            continue
        summary_path = path.parent / SUMMARY_FILE
        header = summary_path.read_text().split("\n", 1)[0] if summary_path.is_file() else ""
        checkpoint = header.split(", ", 1)[1].split(";", 1)[0] if ", " in header else "?"
        ends = collections.Counter(r["end"] for r in records)
        n = len(records)
        other = n - ends["time_out"] - ends["collision"]
        travel = np.array([float(r["final_base_travel_m"]) for r in records]) if "final_base_travel_m" in records[0] \
            else None
        moved = "-" if travel is None else \
            f"{np.median(travel):.2f} [{np.percentile(travel, 10):.2f}, {np.percentile(travel, 90):.2f}]"
        lines.append(f"| {path.parent.parent.name}/{path.parent.name} | {checkpoint} | {n} | "
                     f"{np.mean([r['success'] == 'True' for r in records]):.1%} | {ends['time_out'] / n:.1%} / "
                     f"{ends['collision'] / n:.1%} / {other / n:.1%} | {moved} | {_task_object(records)} |")
    return "\n".join(lines)


def _task_object(records: list[dict]) -> str:
    if "max_hinge_rad" in records[0]:
        hinge = np.array([float(r["max_hinge_rad"]) for r in records])
        return (f"door unlocked {np.mean([r['unlocked'] == 'True' for r in records]):.0%}, "
                f"hinge >= 1.5 rad {np.mean(hinge >= 1.5):.0%}")
    if "max_package_shift_m" in records[0]:
        shift = np.array([float(r["max_package_shift_m"]) for r in records])
        return f"package shifted median {np.median(shift):.2f} m, 90th percentile {np.percentile(shift, 90):.2f} m"
    return "-"


def plot_hinge(recorder: EpisodeRecorder, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bins = np.linspace(0.0, 2.4, 25)
    fig, ax = plt.subplots(figsize=(4.6, 3.2))
    for key, label in (("max_hinge_rad", "largest in the episode"), ("final_hinge_rad", "at the episode's end")):
        ax.hist([r[key] for r in recorder.records], bins=bins, alpha=0.6, label=label)
    ax.axvspan(1.5, 2.1, color="green", alpha=0.12, label="success window")
    ax.set_xlabel("hinge angle (rad)")
    ax.set_ylabel("episodes")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)


def main(argv: list[str] | None = None) -> int:
    from curiosity_rl.rollout import RunError, find_checkpoint, open_rollout

    parser = argparse.ArgumentParser(prog="python -m curiosity_rl.diagnose", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", default=None, help="training run directory")
    parser.add_argument("--task", default=None, help="with --random-policy and no --run")
    parser.add_argument("--random-policy", action="store_true")
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--stochastic", action="store_true",
                        help="sample actions from the policy's Gaussian, as in training (default: its mean)")
    parser.add_argument("--episodes", type=int, default=512, help="one per env")
    parser.add_argument("--contact-envs", type=int, default=32, help="envs whose contacts are read every step")
    parser.add_argument("--seed", type=int, default=12345)
    parser.add_argument("--out", default=None, help="output directory (default: <run>/diagnose)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    try:
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        env, policy, cfg = open_rollout(args.run, args.task, args.episodes, args.seed, args.checkpoint,
                                        random=args.random_policy, overrides=list(args.set),
                                        stochastic=args.stochastic)
    except (RunError, ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else (Path(args.run) / "diagnose" if args.run else Path("diagnose"))
    recorder = diagnose(env, policy, args.contact_envs)
    out.mkdir(parents=True, exist_ok=True)
    columns = sorted({k for r in recorder.records for k in r}, key=lambda k: (k.startswith("touch_"), k))
    write_csv(out / "episodes.csv", [{c: r.get(c, "") for c in columns} for r in recorder.records], columns)
    write_csv(out / "collisions.csv", [{"robot_part": a, "partner": b, "episodes": n}
                                       for (a, b), n in recorder.collisions.most_common()],
              ["robot_part", "partner", "episodes"])
    if recorder.task_kind == "door":
        plot_hinge(recorder, out / "hinge.png", f"{args.run or args.task}")
    text = summary(recorder)
    source = "random policy" if args.random_policy else f"{args.run}, {find_checkpoint(args.run, args.checkpoint).name}"
    (out / SUMMARY_FILE).write_text(f"{summary_header(source, args.stochastic, args.seed)}\n{text}\n")
    print(text)
    print(f"written: {out}/episodes.csv, collisions.csv" + (", hinge.png" if recorder.task_kind == "door" else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
