"""Fingerprints of the env's curricula: a bit-identity check for refactors of the reward schedule, the stand-up
demos' reverse curriculum, the joint-deviation ramps and rise practice.

Each case builds a small env (4-6 envs, one thread), seeds it, and runs a plan: pseudo-random actions for
fixed numbers of steps, jumps of the learning iteration (`set_learning_iteration`, with logged successes for a
gated schedule) and the training switch (`activate_spawn_curriculum`). Short iterations (train.num_steps_per_env)
and short windows let the schedule's ramp, the demo window, the deviation ramps and rise practice all move
within a few hundred steps. At every step it hashes (sha256 over the raw bytes) the observations of every group,
rewards, dones, time-outs and the curriculum state. The `extras["log"]` values (Perf/ timings left out) are means
over envs, whose last bits depend on the machine (numpy's summation order follows the CPU's vector width and
numpy's build: the recording's own code gave other digests of them on a later machine, every other channel
identical), so they are kept as two sums per key over the steps (plain, and weighted by the step number) and
compared to a relative 1e-6.

    python tests/curriculum_fingerprints.py --record tests/data/curriculum_fingerprints.json
    python tests/curriculum_fingerprints.py --check tests/data/curriculum_fingerprints.json [--case NAME ...]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DEFAULT_FILE = REPO / "tests" / "data" / "curriculum_fingerprints.json"
CHANNELS = ("obs", "rewards", "dones", "time_outs", "curriculum")  # compared bit for bit
LOG_RTOL, LOG_ATOL = 1e-6, 1e-9  # the logged means: to a relative 1e-6 (float32 sums differ in the last bits)
CHECKPOINT_EVERY = 50  # steps between recorded running digests: where a mismatch starts, roughly

# Every case: one thread, 8 policy steps per learning iteration, 2 s episodes (100 steps) so resets come often.
BASE = ["env.sim.nthread=1", "train.num_steps_per_env=8", "env.episode_length_s=2.0"]
SCHEDULE = ["schedule.enabled=true", "schedule.discovery_iterations=3", "schedule.ramp_iterations=5"]
GATED = SCHEDULE + ["schedule.ramp_start_success=0.5", "schedule.ramp_start_window=2"]
STANDUP = ["ablations/standup_curriculum.yaml"]
SHORT_STANDUP = ["env.spawn.standup_curriculum=[1,7]", "env.spawn.joint_deviation_curriculum=[[7,10],[12,15]]"]
RISE = ["env.spawn.rise_practice.share=0.75", "env.spawn.rise_practice.stood_s=0.1",
        "env.spawn.rise_practice.window=[1,12]"]
TORCH = ["env.sim.namespace=torch"]


def steps(n):
    return ("steps", n)


def jump(iteration, success=None):
    """set_learning_iteration(iteration); `success` (a value, or a function of the iteration) is the logged
    Metrics/success_rate of iterations 0..iteration-1 that a gated schedule replays."""
    return ("iteration", iteration, success)


ACTIVATE = ("activate",)
LOGGED_OPENS = 1.0  # a logged success above the gate's 0.5: the ramp opens at discovery_iterations


def some_missing(i):
    return None if i % 3 == 0 else 0.25 + 0.5 * (i % 2)  # iterations without ended episodes, and a mean at 0.5


# name -> (task, overlays, overrides, num_envs, plan)
CASES = {
    "push_door_default": ("push_door", [], [], 4, [steps(40), ACTIVATE, steps(40)]),
    "push_door_schedule": ("push_door", [], SCHEDULE, 4, [steps(96), jump(5), steps(40), jump(20), steps(20)]),
    "push_door_gated": ("push_door", [], GATED, 4,
                        [steps(56), jump(4, LOGGED_OPENS), steps(48), jump(9, some_missing), steps(40)]),
    "pull_door_schedule": ("pull_door", [], SCHEDULE, 4, [steps(120), jump(2), steps(30)]),
    "pull_door_gated": ("pull_door", [], GATED, 4, [steps(40), jump(6, 0.0), steps(40), jump(3, LOGGED_OPENS),
                                                    steps(64)]),
    "package_schedule": ("package", [], SCHEDULE, 4, [steps(120), jump(7), steps(30)]),
    "package_yaml_schedule": ("package", [], [], 4, [steps(20), jump(1000), steps(20), jump(1250), steps(20),
                                                     jump(1499), steps(20)]),
    "package_gated": ("package", [], GATED, 4, [steps(64), jump(5, LOGGED_OPENS), steps(64)]),
    "package_gated_overlay": ("package", ["ablations/success_gated_ramp.yaml"], [], 4,
                              [steps(16), jump(1005, lambda i: 0.31 if i > 990 else 0.0), steps(24)]),
    "push_door_standup": ("push_door", STANDUP, SHORT_STANDUP, 4, [ACTIVATE, steps(136)]),
    "push_door_standup_resume": ("push_door", STANDUP, SHORT_STANDUP, 4,
                                 [jump(3), ACTIVATE, steps(40), jump(11), steps(40), jump(20), steps(16)]),
    "push_door_standup_2048envs": ("push_door", STANDUP + ["ablations/standup_curriculum_2048envs.yaml"], [], 4,
                                   [ACTIVATE, steps(24), jump(100), steps(24), jump(199), steps(16), jump(275),
                                    steps(24), jump(349), steps(16), jump(400), steps(16)]),
    "push_door_standup_reramp": ("push_door", STANDUP + ["ablations/standup_curriculum_2048envs.yaml",
                                                         "ablations/standup_curriculum_2048envs_reramp.yaml"], [], 4,
                                 [ACTIVATE, steps(16), jump(275), steps(16), jump(999), steps(16), jump(1150),
                                  steps(16), jump(1299), steps(16), jump(1400), steps(16)]),
    "pull_door_standup": ("pull_door", STANDUP, SHORT_STANDUP + ["env.spawn.standup_frontier=0.25"], 6,
                          [ACTIVATE, steps(128)]),
    "package_standup_schedule": ("package", STANDUP, SHORT_STANDUP + SCHEDULE, 4, [ACTIVATE, steps(128)]),
    "push_door_rise_practice": ("push_door", [], RISE, 4, [jump(2), ACTIVATE, steps(112)]),
    "package_rise_practice_gated": ("package", [], RISE + GATED, 4,
                                    [ACTIVATE, steps(48), jump(6, LOGGED_OPENS), steps(56)]),
    "push_door_standup_rise_practice": ("push_door", STANDUP, SHORT_STANDUP + RISE, 4,
                                        [ACTIVATE, steps(104), jump(14), steps(24)]),
    "push_door_evaluation_path": ("push_door", STANDUP, SHORT_STANDUP + RISE + SCHEDULE, 4,
                                  [steps(64), jump(8), steps(40)]),
    "package_evaluation_path": ("package", STANDUP, SHORT_STANDUP + RISE, 4, [steps(48), jump(5), steps(40)]),
    "push_door_torch_schedule": ("push_door", [], TORCH + SCHEDULE, 4, [ACTIVATE, steps(72), jump(5), steps(24)]),
    "pull_door_torch_standup_rise": ("pull_door", STANDUP, TORCH + SHORT_STANDUP + RISE, 4,
                                     [ACTIVATE, steps(112)]),
    "package_torch_gated": ("package", [], TORCH + GATED, 4, [steps(40), jump(5, LOGGED_OPENS), steps(40)]),
}


class Fingerprint:
    """Running sha256 digests, one per channel and one over everything, with checkpoints of the latter."""

    def __init__(self):
        self.channels = {name: hashlib.sha256() for name in CHANNELS}
        self.total = hashlib.sha256()
        self.checkpoints: dict[str, str] = {}
        self.steps = 0
        self.log: dict[str, list[float]] = {}  # key -> [sum of values, sum of step * value]

    def add_logged(self, key: str, value) -> None:
        sums = self.log.setdefault(key, [0.0, 0.0])
        value = float("nan") if value is None else float(value)
        sums[0] += value
        sums[1] += (self.steps + 1) * value

    def add(self, channel: str, data: bytes) -> None:
        self.channels[channel].update(data)
        self.total.update(channel.encode() + data)

    def end_step(self) -> None:
        self.steps += 1
        if self.steps % CHECKPOINT_EVERY == 0:
            self.checkpoints[str(self.steps)] = self.total.copy().hexdigest()

    def result(self) -> dict:
        return {"steps": self.steps, "total": self.total.hexdigest(), "checkpoints": self.checkpoints,
                **{name: h.hexdigest() for name, h in self.channels.items()}, "log": self.log}


def raw(value) -> bytes:
    """Raw bytes of an array, tensor or number, with its dtype and shape, so a cast changes the hash."""
    if isinstance(value, torch.Tensor):
        value = value.detach().cpu().numpy()
    value = np.ascontiguousarray(np.asarray(value))
    return f"{value.dtype}{value.shape}".encode() + value.tobytes()


def number(value) -> bytes:
    """A scalar (None, bool, int or float of any library) as its float64 bytes; None as a marker."""
    return b"None" if value is None else np.float64(float(value)).tobytes()


def curriculum_state(env) -> list[tuple[str, bytes]]:
    """What the curricula decide, through the env's public surface: the iteration, the reward group scales and
    gate, the spawn curriculum's progress, deviation scale and practice share, and per env what resets drew."""
    return [
        ("common_step_counter", number(env.common_step_counter)),
        ("group_scale", json.dumps(env.rewards.group_scale, sort_keys=True).encode()),
        ("ramp_start", number(env.reward_schedule.ramp_start)),
        ("spawn_curriculum_progress", number(env.spawn_curriculum_progress())),
        ("joint_deviation_scale", number(env.joint_deviation_scale())),
        ("rise_practice_share_now", number(env.rise_practice_share_now())),
        ("practice_episode", raw(env.practice_episode)),
        ("steps_since_stood", raw(env.steps_since_stood)),
        ("has_stood", raw(env.has_stood)),
        ("episode_length_buf", raw(env.episode_length_buf)),
        ("spawn", raw(env.spawn_xy) + raw(env.spawn_yaw)),
        ("qpos", raw(env.qpos)),
        ("qvel", raw(env.qvel)),
    ]


def add_observations(fp: Fingerprint, obs) -> None:
    for group in sorted(obs.keys()):
        fp.add("obs", group.encode() + raw(obs[group]))


def add_state(fp: Fingerprint, env) -> None:
    for name, data in curriculum_state(env):
        fp.add("curriculum", name.encode() + data)


def add_step(fp: Fingerprint, env, obs, rewards, dones, extras) -> None:
    add_observations(fp, obs)
    fp.add("rewards", raw(rewards))
    fp.add("dones", raw(dones))
    fp.add("time_outs", raw(extras["time_outs"]))
    for key in sorted(extras["log"]):
        if not key.startswith("Perf/"):  # wall-clock timings
            fp.add_logged(key, extras["log"][key])
    add_state(fp, env)
    fp.end_step()


def logged_success(success, iteration: int) -> dict[int, float | None] | None:
    if success is None:
        return None
    return {i: success(i) if callable(success) else success for i in range(iteration)}


def run_case(name: str) -> dict:
    """Build the case's env, run its plan, and return its digests."""
    from curiosity_rl.config import load_task_config
    from curiosity_rl.envs import make

    task, overlays, overrides, num_envs, plan = CASES[name]
    torch.set_num_threads(1)
    cfg = load_task_config(task, overlays=overlays, overrides=BASE + overrides)
    seed = int(hashlib.sha256(name.encode()).hexdigest()[:6], 16)  # each case its own seed
    env = make(task, num_envs, seed=seed, cfg=cfg)
    actions = torch.Generator().manual_seed(seed)
    fp = Fingerprint()
    add_observations(fp, env.get_observations())
    add_state(fp, env)
    for op in plan:
        if op[0] == "steps":
            for _ in range(op[1]):
                action = 2.0 * torch.rand((num_envs, env.num_actions), generator=actions) - 1.0
                add_step(fp, env, *env.step(action))
        elif op[0] == "iteration":
            env.set_learning_iteration(op[1], logged_success(op[2], op[1]))
            add_state(fp, env)
        else:
            env.activate_spawn_curriculum()
            add_observations(fp, env.get_observations())
            add_state(fp, env)
    return fp.result()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--record", metavar="FILE", help="write every case's fingerprint to FILE")
    mode.add_argument("--check", metavar="FILE", help="compare every case with FILE; exit 1 on any difference")
    p.add_argument("--case", action="append", choices=sorted(CASES), help="only these cases (repeatable)")
    args = p.parse_args(argv)
    names = args.case or list(CASES)
    results = {}
    for name in names:
        results[name] = run_case(name)
        print(f"{name}: {results[name]['steps']} steps {results[name]['total'][:16]}", flush=True)
    if args.record:
        Path(args.record).parent.mkdir(parents=True, exist_ok=True)
        Path(args.record).write_text(json.dumps(results, indent=1, sort_keys=True) + "\n")
        print(f"recorded {len(results)} cases in {args.record}")
        return 0
    return report(json.loads(Path(args.check).read_text()), results)


def logged_differences(want: dict, got: dict) -> list[str]:
    """Logged keys whose sums differ beyond the tolerance (or that only one side logs)."""
    keys = sorted(set(want) | set(got))
    return [k for k in keys if k not in want or k not in got or
            not np.allclose(want[k], got[k], rtol=LOG_RTOL, atol=LOG_ATOL, equal_nan=True)]


def report(expected: dict, results: dict) -> int:
    """Print which cases and channels differ from the recording; 0 when every case is identical."""
    differing = []
    for name, got in results.items():
        want = expected.get(name)
        if want is None:
            differing.append(name)
            print(f"DIFF {name}: not in the recording")
            continue
        log_keys = logged_differences(want["log"], got["log"])
        if all(got[c] == want[c] for c in ("steps", "total", *CHANNELS)) and not log_keys:
            continue
        differing.append(name)
        channels = [c for c in CHANNELS if got[c] != want[c]] + ([f"log {log_keys[:4]}"] if log_keys else [])
        first = next((s for s in sorted(want["checkpoints"], key=int)
                      if got["checkpoints"].get(s) != want["checkpoints"][s]), "end")
        print(f"DIFF {name}: channels {channels}, differing by step {first} (running digests every {CHECKPOINT_EVERY})")
    print(f"{len(results) - len(differing)}/{len(results)} cases identical")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    sys.exit(main())
