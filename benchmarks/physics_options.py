"""Physics cost per policy step: `env.step` throughput of physics settings, each against the previous default
physics (experiments/ablations/physics_5ms.yaml: 5 ms x 4 substeps, Newton 20 / 10 iterations), on the
same actions in the same process.

    python benchmarks/physics_options.py                          # the table of docs/benchmarks.md
    python benchmarks/physics_options.py --only "defaults" --num-envs 1024 4096
    python benchmarks/physics_options.py --task package --steps 50
    python benchmarks/physics_options.py --policy docs/results/policies/push_door --only defaults   # door phase
    python benchmarks/physics_options.py --stability --num-envs 4096 --steps 400 --only defaults   # per task

Every setting is a full env (rewards, terminations, resets, observations) of --task with its overrides.
All settings are built first and then stepped in turn, one policy step each, with the same U(-1, 1)^16
actions (leg targets default +- 0.5 rad, wheel targets +- 10 rad/s): a slow phase of this shared machine
then hits all of them alike, which timing one setting after another does not guarantee. Reported: env
steps per second (one env step = one 20 ms policy step), the ratio to the previous default, and the
terminations and simulation instabilities each setting saw (a cheaper physics must not add any).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import mujoco
import torch

from curiosity_rl.config import EXPERIMENTS_DIR, load_task_config
from curiosity_rl.envs import make

PREVIOUS = "previous default (5 ms x 4, 20/10)"
OLD = [str(EXPERIMENTS_DIR / "ablations" / "physics_5ms.yaml")]
# name -> (overlay files, dotted overrides), each on top of the task's defaults
SETTINGS: dict[str, tuple[list[str], list[str]]] = {
    PREVIOUS: (OLD, []),
    "4 ms x 5": (OLD, ["env.sim.timestep=0.004", "env.sim.decimation=5"]),
    "10 ms x 2, 20/10": (OLD, ["env.sim.timestep=0.01", "env.sim.decimation=2"]),
    "20 ms x 1": (OLD, ["env.sim.timestep=0.02", "env.sim.decimation=1"]),
    "5 ms x 4, iterations 4/4": (OLD, ["env.sim.iterations=4", "env.sim.ls_iterations=4"]),
    "5 ms x 4, tolerance 1e-6": (OLD, ["env.sim.tolerance=1e-6"]),
    "5 ms x 4, ccd iterations 10": (OLD, ["env.sim.ccd_iterations=10"]),
    "5 ms x 4, contact excludes": (OLD, ["env.sim.contact_excludes=true"]),
    "5 ms x 4, elliptic cones": (OLD, ["env.sim.cone=elliptic"]),
    "10 ms x 2, contact excludes": (OLD, ["env.sim.timestep=0.01", "env.sim.decimation=2",
                                          "env.sim.contact_excludes=true"]),
    "10 ms x 2, all of the above but cones": (OLD, ["env.sim.timestep=0.01", "env.sim.decimation=2",
                                                    "env.sim.iterations=4", "env.sim.ls_iterations=4",
                                                    "env.sim.tolerance=1e-6", "env.sim.ccd_iterations=10",
                                                    "env.sim.contact_excludes=true"]),
    "defaults": ([], []),
}


def build(task: str, name: str, num_envs: int, seed: int, nthread: int):
    overlays, overrides = SETTINGS[name]
    cfg = load_task_config(task, overlays=overlays, overrides=overrides + [f"env.sim.nthread={nthread}"])
    return make(task, num_envs, seed=seed, cfg=cfg)


def load_run_policy(run: str, env):
    """The deterministic policy of a run directory's latest checkpoint (see curiosity_rl.rollout)."""
    from curiosity_rl.rollout import find_checkpoint, load_policy, load_run_config

    return load_policy(env, load_run_config(run), find_checkpoint(run))


def measure(task: str, names: list[str], num_envs: int, steps: int, seed: int, nthread: int,
            policy_run: str | None = None) -> dict:
    envs = {name: build(task, name, num_envs, seed, nthread) for name in names}
    gen = torch.Generator().manual_seed(seed)
    actions = [torch.rand(num_envs, 16, generator=gen) * 2 - 1 for _ in range(steps + 5)]
    policy = load_run_policy(policy_run, next(iter(envs.values()))) if policy_run else None
    obs = {name: env.get_observations() for name, env in envs.items()}
    seconds = dict.fromkeys(names, 0.0)
    dones = dict.fromkeys(names, 0)
    for i, a in enumerate(actions):
        for name, env in envs.items():
            if policy is not None:  # closed loop: each setting's robots act on their own states
                a = policy(obs[name])
            start = time.perf_counter()
            obs[name], _, done, _ = env.step(a)
            if i >= 5:  # the first steps warm caches and allocate
                seconds[name] += time.perf_counter() - start
                dones[name] += int(done.sum())
    return {name: {"rate": steps * num_envs / seconds[name], "dones": dones[name],
                   "instabilities": envs[name].instability_count,
                   "dt": f"{envs[name].model.opt.timestep * 1e3:g} ms x {envs[name].decimation}"} for name in names}


def stability(task: str, names: list[str], num_envs: int, steps: int, seed: int, nthread: int) -> dict:
    """Simulation instabilities (diverged or failed envs, which the env resets and counts) under N(0, 1)
    actions, what an untrained policy with init_std 1 sends."""
    out = {}
    for name in names:
        env = build(task, name, num_envs, seed, nthread)
        gen = torch.Generator().manual_seed(seed)
        dones = 0
        for _ in range(steps):
            _, _, done, _ = env.step(torch.randn(num_envs, 16, generator=gen))
            dones += int(done.sum())
        out[name] = {"instabilities": env.instability_count, "dones": dones}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="push_door")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1024])
    parser.add_argument("--steps", type=int, default=100, help="timed policy steps per setting")
    parser.add_argument("--threads", type=int, default=0, help="MuJoCo batch threads (0: all cores)")
    parser.add_argument("--only", nargs="+", default=None, metavar="NAME",
                        help=f"settings besides the previous default, out of {list(SETTINGS)}")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--policy", default=None, metavar="RUN_DIR",
                        help="act with this run's trained policy instead of U(-1, 1) actions (the door phase)")
    parser.add_argument("--stability", action="store_true",
                        help="count instabilities under N(0, 1) actions instead of timing (e.g. 4096 envs, 400 steps)")
    args = parser.parse_args()
    unknown = sorted(set(args.only or []) - set(SETTINGS))
    if unknown:
        parser.error(f"unknown setting(s) {unknown}; known: {list(SETTINGS)}")
    names = [PREVIOUS] + [n for n in (args.only or SETTINGS) if n != PREVIOUS]
    print(f"# {args.task}, {platform.processor() or platform.machine()}, {os.cpu_count()} cores, batch threads "
          f"{args.threads or os.cpu_count()}, mujoco {mujoco.__version__}; {args.steps} policy steps of "
          + ("N(0, 1) actions per setting, one setting after another" if args.stability else
             f"{'the policy of ' + args.policy if args.policy else 'U(-1, 1) actions'} per setting, "
             f"interleaved step by step"))
    if args.stability:
        for n in args.num_envs:
            results = stability(args.task, names, n, args.steps, args.seed, args.threads)
            print(f"\n| setting ({n} envs x {args.steps} steps of N(0, 1) actions) | instabilities | dones |")
            print("|---|---:|---:|")
            for name, r in results.items():
                print(f"| {name} | {r['instabilities']} | {r['dones']} |", flush=True)
        return
    for n in args.num_envs:
        results = measure(args.task, names, n, args.steps, args.seed, args.threads, args.policy)
        base = results[PREVIOUS]["rate"]
        print(f"\n| setting ({n} envs) | physics | env steps/s | vs previous default | dones | instabilities |")
        print("|---|---|---:|---:|---:|---:|")
        for name, r in results.items():
            print(f"| {name} | {r['dt']} | {r['rate']:,.0f} | {r['rate'] / base:.2f}x | {r['dones']} | "
                  f"{r['instabilities']} |", flush=True)


if __name__ == "__main__":
    main()
