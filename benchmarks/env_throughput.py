"""Env throughput against its ceiling (raw `Batch.step`) and against gymnasium's AsyncVectorEnv.

All three step the same model (the push-door scene, native PD actuators) with the same decimation and
the same action distribution: every policy step draws actions from U(-1, 1)^16, i.e. leg position
targets within +-0.5 rad of the default pose and wheel velocity targets within +-10 rad/s, held for
4 physics substeps. The env with `control.actuator=dc_motor` (torque-speed envelope per substep) is
measured too, against the same raw ceiling.

    python benchmarks/env_throughput.py                 # 1024 and 4096 envs: the table of docs/benchmarks.md
    python benchmarks/env_throughput.py --num-envs 256 --steps 20 --gym-envs 16   # quick look
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium as gym
import mujoco
import numpy as np
import torch

from curiosity_rl.config import load_task_config
from curiosity_rl.envs import constants as C
from curiosity_rl.envs import make
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.motor import MotorParams, configure_actuators
from curiosity_rl.envs.scene import build_model

TASK = "push_door"




def bench_env(num_envs: int, steps: int, seed: int, actuator: str = "native") -> float:
    env = make(TASK, num_envs, seed=seed, control={"actuator": actuator})
    gen = torch.Generator().manual_seed(seed)
    actions = [torch.rand(num_envs, 16, generator=gen) * 2 - 1 for _ in range(steps + 5)]
    for a in actions[:5]:  # warm-up
        env.step(a)
    start = time.perf_counter()
    for a in actions[5:]:
        env.step(a)
    return steps * num_envs / (time.perf_counter() - start)


def bench_raw(num_envs: int, steps: int, seed: int) -> float:
    """The ceiling: the env's simulation with the same (native PD) actuators, one step(nstep=decimation) per
    policy step and nothing else but writing the targets."""
    env = make(TASK, num_envs, seed=seed)  # same model, initial states and per-env parameters
    sim, decimation, ctrl = env.sim, env.decimation, env.ctrl
    rng = np.random.default_rng(seed)
    for i in range(steps + 5):
        if i == 5:
            start = time.perf_counter()
        a = rng.uniform(-1, 1, (num_envs, 16))
        ctrl[:, :12] = env.default_joint_pos[:12] + 0.5 * a[:, :12]
        ctrl[:, 12:] = 10.0 * a[:, 12:]
        sim.step(nstep=decimation)  # failed envs keep failing: this measures throughput only
    return steps * num_envs / (time.perf_counter() - start)


class SingleMujocoEnv(gym.Env):
    """What a user would otherwise write: one MjData per process, the same model and native PD actuators."""

    def __init__(self):
        cfg = load_task_config(TASK)["env"]
        self.model = build_model(DoorEnv.scene_xml, sim=cfg["sim"])
        configure_actuators(self.model, "native", MotorParams.from_config(cfg["control"], 12, 4), 12)
        self.data = mujoco.MjData(self.model)
        self.decimation = int(cfg["sim"]["decimation"])
        m = self.model
        self.qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in C.ACTUATED_JOINTS])
        self.default = np.array([cfg["control"]["default_joint_pos"][j] for j in C.LEG_JOINTS])
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (m.nq + m.nv,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (16,), np.float32)

    def _obs(self):
        return np.concatenate([self.data.qpos, self.data.qvel])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.qadr[:12]] = self.default
        mujoco.mj_forward(self.model, self.data)
        return self._obs(), {}

    def step(self, action):
        self.data.ctrl[:12] = self.default + 0.5 * action[:12]
        self.data.ctrl[12:] = 10.0 * action[12:]
        for _ in range(self.decimation):
            mujoco.mj_step(self.model, self.data)
        fallen = bool(self.data.qpos[2] < 0.25 or not np.isfinite(self.data.qpos).all())
        return self._obs(), 0.0, fallen, False, {}


def bench_gym(num_envs: int, steps: int, seed: int) -> float:
    vec = gym.vector.AsyncVectorEnv([SingleMujocoEnv for _ in range(num_envs)])
    vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for i in range(steps + 5):
        if i == 5:
            start = time.perf_counter()
        vec.step(rng.uniform(-1, 1, (num_envs, 16)).astype(np.float32))
    rate = steps * num_envs / (time.perf_counter() - start)
    vec.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1024, 4096])
    parser.add_argument("--steps", type=int, default=50, help="timed policy steps per measurement")
    parser.add_argument("--gym-envs", type=int, nargs="+", default=[16, 64],
                        help="AsyncVectorEnv sizes (one process each)")
    parser.add_argument("--repeats", type=int, default=2, help="measurements per setting; the best is kept")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    print(f"# machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"mujoco {mujoco.__version__}, torch {torch.__version__}")
    gym_rates = {n: max(bench_gym(n, args.steps, args.seed) for _ in range(args.repeats)) for n in args.gym_envs}
    best_gym = max(gym_rates.values())
    for n, rate in gym_rates.items():
        print(f"gymnasium AsyncVectorEnv, {n} processes: {rate:,.0f} env steps/s")
    print("\n| envs | raw Batch.step | env.step (native PD) | env / raw | env / best gymnasium "
          "| env.step (dc_motor) | dc_motor / raw |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in args.num_envs:
        rates = {"raw": [], "native": [], "dc_motor": []}
        for _ in range(args.repeats):  # interleaved, so that slow phases of the machine hit all three
            rates["raw"].append(bench_raw(n, args.steps, args.seed))
            rates["native"].append(bench_env(n, args.steps, args.seed, "native"))
            rates["dc_motor"].append(bench_env(n, args.steps, args.seed, "dc_motor"))
        raw, env, dc = (max(rates[k]) for k in ("raw", "native", "dc_motor"))
        print(f"| {n} | {raw:,.0f} | {env:,.0f} | {env / raw:.2f} | {env / best_gym:.2f} | "
              f"{dc:,.0f} | {dc / raw:.2f} |", flush=True)


if __name__ == "__main__":
    main()
