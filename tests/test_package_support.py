"""benchmarks/package_support.py: the stretch bookkeeping on hand-made states, and one short rollout."""

import numpy as np

from tests.conftest import load_benchmark

probe = load_benchmark("package_support")


def _state(supported, near=None):
    supported = np.array(supported, dtype=bool)
    return {"package_supported": supported,
            "package_near_bin": np.zeros_like(supported) if near is None else np.array(near, dtype=bool)}


def test_stretches_are_counted_and_closed_by_how_they_end():
    rec = probe.StretchRecorder(3)
    none = np.array([], dtype=np.int64)
    rec(None, _state([False, True, False]), {}, None, none)             # envs 0 and 2 start a stretch
    rec(None, _state([True, True, False]), {}, None, none)              # env 0 back on the table after 1 step
    rec(None, _state([True, False, False], near=[0, 0, 1]), {}, None, none)  # env 2 reaches the bin after 2
    rec(None, _state([True, False, True]), {}, None, np.array([1]))     # env 1 ends its episode, 2 steps unsupported
    rec(None, _state([False, False, True]), {}, None, np.array([1]))    # env 1 is finished: ignored
    assert sorted(rec.lengths) == [1, 2, 2]  # env 0: 1 step; env 2: 2; env 1: 2, its last one included
    assert rec.endings == {"supported again": 1, "near the bin": 1, "episode end": 1}
    assert rec.current.tolist() == [1, 0, 0] and rec.finished.tolist() == [False, True, False]
    text = probe.report(rec, 3, 0.02)
    assert "3 stretches" in text and "k =  1 (0.02 s):  33.3%" in text


def test_rollout_of_a_random_policy_runs(tmp_path, capsys):
    from curiosity_rl.rollout import open_rollout

    env, policy, _ = open_rollout(None, "package", 4, 0, None, random=True,
                                  overrides=["env.sim.nthread=1", "env.terminations.package_unsupported=false"])
    rec = probe.StretchRecorder(env.num_envs)
    env.step_observers.append(rec)
    obs = env.reset()
    for _ in range(30):
        obs, *_ = env.step(policy(obs))
    assert rec.current.shape == (4,) and all(n >= 1 for n in rec.lengths)


def test_termination_recorder_reads_the_package_where_the_termination_fires():
    import torch

    from curiosity_rl.rollout import open_rollout

    env, _, _ = open_rollout(None, "package", 2, 0, None, random=True, overrides=["env.sim.nthread=1"])
    rec = probe.TerminationRecorder(env)
    env.step_observers.append(rec)
    env.reset()
    pk = env.package_qadr
    env.qpos[0, pk: pk + 3] = [0.8, 1.0, 1.0]  # env 0's package in the air beside the table, far from the bin
    env.step(torch.zeros(2, env.num_actions))
    assert rec.finished.tolist() == [True, False] and len(rec.rows) == 1
    height, vz, vxy = rec.rows[0]
    assert height > 0.1 and vz < 0.0 and rec.touching == {"nothing": 1}
    assert "1 ended by the package termination" in probe.termination_report(rec, 2)


def test_curiosity_state_distances_are_the_scene_geometry_and_stay_under_the_clip():
    clip = load_benchmark("package_curiosity_clip")
    stats = clip.clip_stats(None, None, num_envs=8, steps=10, seed=0, threads=1)  # random policy
    assert stats["clip"] == 2.0
    mean, top, at_clip = stats["d_PB"]
    # The package rests at (1.1, 0, 0.82) and the bin floor's top centre is at (1.2, -0.8, 0.02) (docs/env.md).
    assert abs(mean - np.sqrt(0.1 ** 2 + 0.8 ** 2 + 0.8 ** 2)) < 0.05 and at_clip == 0.0
    assert stats["d_CP"][1] <= 2.0 and 0.0 <= stats["d_CP"][2] <= 1.0
