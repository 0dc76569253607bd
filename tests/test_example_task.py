"""The example task of docs/env.md "Adding a task" (envs/examples/reach_target.py): built from its module,
YAML, scene and registry line alone, it honours the env contract, trains, and its run plays and evaluates."""

from pathlib import Path

import numpy as np
import pytest

import tests.test_env_contract as contract
from curiosity_rl import evaluate as E
from curiosity_rl import play as P
from curiosity_rl import train as T
from curiosity_rl.envs import make
from curiosity_rl.envs.examples import reach_target
from curiosity_rl.rollout import load_run_config, task_of

TASK = "reach_target"
ROOT = Path(__file__).resolve().parents[1]
# The task's files: nothing else in the package, the experiments or the resources names it.
TASK_FILES = {Path(reach_target.__file__).relative_to(ROOT), Path("curiosity_rl/envs/registry.py"),
              Path("experiments/examples/reach_target.yaml"), Path("resources/scenes/reach_target.xml")}


class TestContract(contract.TestContract):
    """tests/test_env_contract.py's checks, with the example's widths: 57 robot + 3 target dimensions of
    policy observation, the 1-dimensional curiosity state (wheel-target distance)."""

    EXPECTED_DIMS = {TASK: (60, 1)}

    @pytest.fixture
    def task(self):
        return TASK


class TestTask:
    def test_success_reward_and_curiosity_state_follow_the_wheel_target_distance(self):
        env = make(TASK, 4, seed=0, noise={"enabled": False})
        wheels = env.xpos[:, env.front_wheel_ids].copy()  # (4, 2, 3): LF, RF
        env.target_pos[:] = wheels[:, 0] + np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.5], [0.0, 0.0, 3.0],
                                                     [0.1, 0.0, 0.0]])
        dist = env.wheel_target_dist()
        assert dist == pytest.approx(np.linalg.norm(wheels - env.target_pos[:, None], axis=-1).min(axis=1))
        assert dist[[0, 3]] == pytest.approx([0.05, 0.1]) and (dist[[1, 2]] > 0.15).all()
        obs = env._compute_observations()
        assert obs["rnd_state"][:, 0].numpy() == pytest.approx(np.minimum(dist, env.distance_clip), rel=1e-6)
        state = env._step_state()
        assert env._task_success(state).tolist() == (dist < 0.15).tolist()
        assert reach_target.target_reached(state, {"target_radius": 0.15}).tolist() == (dist < 0.15).tolist()
        assert set(env.rewards.active) >= {"target_reached"}

    def test_its_randomisation_key_draws_the_target(self):
        env = make(TASK, 64, seed=1, randomization={"target_pos": [[1.0, 0.0, 0.8], [0.2, 0.4, 0.0]]})
        params = env.episode_parameters()
        assert np.abs(params["target_x"] - 1.0).max() <= 0.1 + 1e-9 and np.ptp(params["target_x"]) > 0.05
        assert np.abs(params["target_y"]).max() <= 0.2 + 1e-9 and np.all(params["target_z"] == 0.8)
        # The marker body follows the drawn target (what play.py shows).
        assert env.body_pos[:, env.target_body] == pytest.approx(env.target_pos)

    def test_a_malformed_or_foreign_randomisation_entry_is_refused(self):
        with pytest.raises(ValueError, match="randomization.target_pos: mean and range must have shape \\(3,\\)"):
            make(TASK, 2, randomization={"target_pos": [[1.0, 0.0], [0.1, 0.1]]})  # x, y only
        with pytest.raises(Exception, match="unknown key 'env.randomization.handle_height'"):
            make(TASK, 2, randomization={"handle_height": [1.0, 0.0]})

    def test_no_other_file_names_the_task(self):
        hits = set()
        for folder in ("curiosity_rl", "experiments", "resources"):
            for path in (ROOT / folder).rglob("*"):
                if path.suffix in (".py", ".yaml", ".xml", ".md", ".txt") and "__pycache__" not in path.parts:
                    if TASK in path.read_text(errors="ignore"):
                        hits.add(path.relative_to(ROOT))
        assert hits == TASK_FILES


def test_trains_then_plays_and_evaluates(tmp_path, capsys):
    """`python -m curiosity_rl.train --task reach_target --num-envs 16 --max-iterations 2`, then the run loads
    for play and evaluate like any other."""
    assert T.main(["--task", TASK, "--num-envs", "16", "--max-iterations", "2", "--run-dir", str(tmp_path),
                   "--set", "train.save_interval=1"]) == 0
    run = tmp_path / TASK / "curiosity_cw100_seed0"
    cfg = load_run_config(run)
    assert task_of(cfg) == TASK and cfg["env"]["task"]["target"]["radius"] == 0.15
    assert E.main(["--run", str(run), "--episodes", "2", "--num-envs", "2", "--out", str(tmp_path / "eval"),
                   "--set", "env.episode_length_s=0.2"]) == 0
    assert "in_distribution" in capsys.readouterr().out
    assert P.main(["--run", str(run), "--video", str(tmp_path / "reach.mp4"), "--max-steps", "5",
                   "--width", "96", "--height", "64"]) == 0
    assert (tmp_path / "reach.mp4").stat().st_size > 0
    assert E.main(["--run", str(run), "--episodes", "2", "--ood", "handle_height"]) == 2
    assert "applies to ['pull_door', 'push_door'], not to this run's task reach_target" in capsys.readouterr().err
