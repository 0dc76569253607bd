"""paper_claims.py verdicts on hand-made runs (metrics.csv + config.yaml), the report's claims table and
rnd_ablations.png, and train.critic_obs (the critic_policy_obs ablation)."""

import csv

import numpy as np
import pytest
import yaml

from curiosity_rl import paper_claims as PC
from curiosity_rl import report as R
from curiosity_rl import train as T
from curiosity_rl.run_dir import runner_cfg
from tests.test_train import TINY

N = 20  # iterations of a fixture run
PLAN = PC.Plan(iterations={"push_door": N, "pull_door": N, "package": N})
KINDS = {"push_door": "door", "pull_door": "door", "package": "package"}
DEFAULTS = {"push_door": 100, "pull_door": 200, "package": 100}


def decaying(n=N, scale=1.0):
    return list(scale * 10.0 * np.exp(-np.arange(n) / 3.0))


def write_run(root, task, name, final, n=N, max_iterations=None, intrinsic=None, folder=None):
    """A run whose success rate is `final` throughout (so its final success is `final`), n iterations of a
    budget of max_iterations (default n), under root/<folder or task>/<name>."""
    run_dir = root / (folder or task) / name
    run_dir.mkdir(parents=True)
    with open(run_dir / "metrics.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["iteration", "wall_s", "Metrics/success_rate", "Rnd/mean_intrinsic_reward"])
        for i in range(n):
            writer.writerow([i, float(i), final, intrinsic[i] if intrinsic is not None else 1.0])
    cfg = {"env": {"task": {"name": task, "kind": KINDS[task]}}, "run": {"max_iterations": max_iterations or n}}
    (run_dir / "config.yaml").write_text(yaml.safe_dump(cfg))
    return run_dir


def write_group(root, task, formulation, finals, **kw):
    for seed, final in enumerate(finals, start=1):
        write_run(root, task, f"{formulation}_seed{seed}", final, **kw)


def write_curiosity_grid(root, levels=None, failed=()):
    """Every task at cw 50, 100, 200 (5 seeds at the default weight, else 3): 2 successful runs of each at
    `levels[task]` (default 0.95), the rest at 0; every run of a (task, cw) in `failed` at 0."""
    levels = levels or {}
    for task in PC.PAPER_TASKS:
        for cw in (50, 100, 200):
            seeds = 5 if cw == DEFAULTS[task] else 3
            good = 0.0 if (task, cw) in failed else levels.get(task, 0.95)
            write_group(root, task, f"curiosity_cw{cw}", [good, good] + [0.0] * (seeds - 2))


def verdict(root, key, plan=PLAN):
    (v,) = [v for v in PC.check_root(root, plan) if v.key == key]
    return v


# ---------------------------------------------------------------------------------------------- a, b
class TestSparse:
    def test_reproduced(self, tmp_path):
        for task in PC.PAPER_TASKS:
            write_group(tmp_path, task, "sparse", [0.0, 0.1, 0.0])
        v = verdict(tmp_path, "a")
        assert v.verdict == PC.REPRODUCED
        assert v.ours == "push_door sparse 0/3; pull_door sparse 0/3; package sparse 0/3"

    def test_not_reproduced(self, tmp_path):
        for task in PC.PAPER_TASKS:
            write_group(tmp_path, task, "sparse", [0.0, 0.0, 0.0])
        write_run(tmp_path, "pull_door", "sparse_seed4", 0.5)
        v = verdict(tmp_path, "a")
        assert v.verdict == PC.NOT_REPRODUCED and "pull_door sparse 1/4" in v.ours

    def test_pending_on_missing_seeds_and_short_runs(self, tmp_path):
        write_group(tmp_path, "push_door", "sparse", [0.0, 0.0, 0.0])
        write_group(tmp_path, "pull_door", "sparse", [0.0, 0.0])  # a seed missing
        write_group(tmp_path, "package", "sparse", [0.0, 0.0])
        write_run(tmp_path, "package", "sparse_seed3", 0.0, n=5, max_iterations=N)  # still running
        v = verdict(tmp_path, "a")
        assert v.verdict == PC.PENDING
        assert "pull_door sparse 0/2 so far (2/3 complete, 20 it)" in v.ours
        assert "package sparse 0/3 so far (2/3 complete, 20 it)" in v.ours

    def test_a_budget_below_the_plan_never_completes(self, tmp_path):
        for task in PC.PAPER_TASKS:
            write_group(tmp_path, task, "sparse", [0.0] * 3, n=10)  # complete per config, but 10 < 20 iterations
        assert verdict(tmp_path, "a").verdict == PC.PENDING

    def test_a_decided_part_decides_the_claim(self, tmp_path):
        write_group(tmp_path, "push_door", "sparse", [0.6, 0.0, 0.0])
        assert verdict(tmp_path, "a").verdict == PC.NOT_REPRODUCED  # the other tasks have no runs yet


class TestDense:
    def _write(self, root, push, pull=(0.0, 0.0, 0.0), package=(0.0, 0.0, 0.0)):
        for task, finals in (("push_door", push), ("pull_door", pull), ("package", package)):
            if finals:
                write_group(root, task, "dense", list(finals))

    def test_reproduced(self, tmp_path):
        self._write(tmp_path, (0.9, 0.8, 0.1))
        v = verdict(tmp_path, "b")
        assert v.verdict == PC.REPRODUCED
        assert v.ours.startswith("push_door dense 2/3; pull_door dense 0/3; package dense 0/3")
        assert "push_door dense mean final success 60% (paper 91% average)" in v.ours

    @pytest.mark.parametrize("push,pull", [((0.9, 0.1, 0.1), (0.0, 0.0, 0.0)), ((0.9, 0.9, 0.9), (0.0, 0.3, 0.0))])
    def test_not_reproduced(self, tmp_path, push, pull):
        self._write(tmp_path, push, pull)
        assert verdict(tmp_path, "b").verdict == PC.NOT_REPRODUCED

    def test_pending(self, tmp_path):
        self._write(tmp_path, (0.9, 0.9, 0.9), package=(0.0,))
        v = verdict(tmp_path, "b")
        assert v.verdict == PC.PENDING and "package dense 0/1 so far (1/3 complete" in v.ours


# ---------------------------------------------------------------------------------------------- c, d, e
class TestDefaultWeight:
    def test_defaults_come_from_the_task_configs(self):
        assert {task: PC.default_weight(task) for task in PC.PAPER_TASKS} == DEFAULTS

    def test_reproduced(self, tmp_path):
        write_group(tmp_path, "push_door", "curiosity_cw100", [0.9, 0.9, 0.9, 0.9, 0.0])
        write_group(tmp_path, "pull_door", "curiosity_cw200", [0.5] * 5)
        write_group(tmp_path, "package", "curiosity_cw100", [0.3, 0.3, 0.3, 0.3, 0.2])
        v = verdict(tmp_path, "c")
        assert v.verdict == PC.REPRODUCED
        assert v.ours == "push_door curiosity_cw100 4/5; pull_door curiosity_cw200 5/5; package curiosity_cw100 4/5"

    def test_not_reproduced(self, tmp_path):
        write_group(tmp_path, "push_door", "curiosity_cw100", [0.9] * 5)
        write_group(tmp_path, "pull_door", "curiosity_cw200", [0.9, 0.9, 0.9, 0.0, 0.0])
        write_group(tmp_path, "package", "curiosity_cw100", [0.9] * 5)
        assert verdict(tmp_path, "c").verdict == PC.NOT_REPRODUCED

    def test_pending(self, tmp_path):
        write_group(tmp_path, "push_door", "curiosity_cw100", [0.9] * 3)  # 3 of 5 seeds: 3/5 or 5/5 to come
        write_group(tmp_path, "pull_door", "curiosity_cw200", [0.9] * 5)
        write_group(tmp_path, "package", "curiosity_cw100", [0.9] * 5)
        v = verdict(tmp_path, "c")
        assert v.verdict == PC.PENDING and "push_door curiosity_cw100 3/3 so far (3/5 complete" in v.ours

    def test_decided_before_every_seed_is_in_when_the_rest_cannot_change_it(self, tmp_path):
        write_group(tmp_path, "push_door", "curiosity_cw100", [0.9] * 4)  # 4/5 whatever the fifth does
        write_group(tmp_path, "pull_door", "curiosity_cw200", [0.9] * 5)
        write_group(tmp_path, "package", "curiosity_cw100", [0.9] * 5)
        v = verdict(tmp_path, "c")
        assert v.verdict == PC.REPRODUCED
        assert "push_door curiosity_cw100 4/4 (1 of 5 still to come cannot change it)" in v.ours

    def test_not_reproduced_before_every_seed_is_in(self, tmp_path):
        write_group(tmp_path, "push_door", "curiosity_cw100", [0.9] * 5)
        write_group(tmp_path, "pull_door", "curiosity_cw200", [0.9] * 5)
        write_group(tmp_path, "package", "curiosity_cw100", [0.0] * 3)  # at most 2/5 with 2 to come
        write_run(tmp_path, "package", "curiosity_cw100_seed4", 0.9, n=5, max_iterations=N)  # still running
        v = verdict(tmp_path, "c")
        assert v.verdict == PC.NOT_REPRODUCED
        assert "package curiosity_cw100 0/3 (2 of 5 still to come cannot change it)" in v.ours


class TestEveryWeight:
    def test_reproduced(self, tmp_path):
        write_curiosity_grid(tmp_path)
        v = verdict(tmp_path, "d")
        assert v.verdict == PC.REPRODUCED
        assert "push_door curiosity_cw50 2/3" in v.ours and "pull_door curiosity_cw200 2/5" in v.ours

    def test_not_reproduced(self, tmp_path):
        write_curiosity_grid(tmp_path, failed={("package", 50)})
        v = verdict(tmp_path, "d")
        assert v.verdict == PC.NOT_REPRODUCED and "package curiosity_cw50 0/3" in v.ours

    def test_pending(self, tmp_path):
        write_curiosity_grid(tmp_path)
        for seed in (1, 2, 3):
            (tmp_path / "pull_door" / f"curiosity_cw50_seed{seed}" / "metrics.csv").unlink()
        v = verdict(tmp_path, "d")
        assert v.verdict == PC.PENDING and "pull_door curiosity_cw50 0/0 so far (0/3 complete" in v.ours


class TestBestPolicy:
    def test_paper_best_comes_from_the_env_classes(self):
        assert [PC.paper_best(task) for task in PC.PAPER_TASKS] == pytest.approx([0.99, 0.92, 0.99])

    def test_reproduced(self, tmp_path):
        write_curiosity_grid(tmp_path, {"push_door": 0.95, "pull_door": 0.83, "package": 1.0})
        v = verdict(tmp_path, "e")
        assert v.verdict == PC.REPRODUCED
        assert v.ours == ("push_door best 95% of 11 runs (paper 99%); pull_door best 83% of 11 runs (paper 92%); "
                          "package best 100% of 11 runs (paper 99%)")

    def test_not_reproduced(self, tmp_path):
        write_curiosity_grid(tmp_path, {"pull_door": 0.80})
        v = verdict(tmp_path, "e")
        assert v.verdict == PC.NOT_REPRODUCED and "pull_door best 80%" in v.ours

    def test_pending(self, tmp_path):
        write_curiosity_grid(tmp_path)
        run = tmp_path / "push_door" / "curiosity_cw200_seed3"
        cfg = yaml.safe_load((run / "config.yaml").read_text())
        cfg["run"]["max_iterations"] = 2 * N  # logged N of 2N iterations
        (run / "config.yaml").write_text(yaml.safe_dump(cfg))
        v = verdict(tmp_path, "e")
        assert v.verdict == PC.PENDING and "push_door best 95% of 11 runs (paper 99%) so far (10/11" in v.ours


# ---------------------------------------------------------------------------------------------- f
def write_default(root, intrinsic_of_seed=lambda s: decaying(scale=1 + 0.01 * s), seeds=5, final=0.9):
    for seed in range(1, seeds + 1):
        write_run(root, "push_door", f"curiosity_cw100_seed{seed}", final, intrinsic=intrinsic_of_seed(seed))


def write_ablation(root, name, intrinsic_of_seed, seeds=3, finals=None, n=N):
    finals = finals or [0.9] * seeds
    for seed in range(1, seeds + 1):
        write_run(root, "push_door", f"curiosity_cw100_seed{seed}", finals[seed - 1], n=n, max_iterations=N,
                  intrinsic=intrinsic_of_seed(seed)[:n], folder=f"rnd_ablations/{name}/push_door")


FLAT = lambda s: [5.0 + 0.1 * s] * N  # noqa: E731  (an intrinsic reward that does not decay)
SPREAD = lambda s: decaying(scale=[0.3, 1.0, 3.0][s - 1])  # noqa: E731  (seeds far apart)


class TestPredictorSameSize:
    def test_reproduced(self, tmp_path):
        write_default(tmp_path)
        write_ablation(tmp_path, "rnd_predictor_same_size", SPREAD)
        v = verdict(tmp_path, "f1")
        assert v.verdict == PC.REPRODUCED and v.ours.startswith("seed spread of the intrinsic reward: ")
        assert "(3 runs) vs default cw 100" in v.ours and "(5 runs)" in v.ours

    def test_not_reproduced(self, tmp_path):
        write_default(tmp_path, intrinsic_of_seed=lambda s: decaying(scale=[0.3, 1, 3, 0.5, 2][s - 1]))
        write_ablation(tmp_path, "rnd_predictor_same_size", lambda s: decaying(scale=1 + 0.01 * s))
        assert verdict(tmp_path, "f1").verdict == PC.NOT_REPRODUCED

    def test_pending(self, tmp_path):
        write_default(tmp_path)
        write_ablation(tmp_path, "rnd_predictor_same_size", SPREAD, n=N // 2)
        v = verdict(tmp_path, "f1")
        assert v.verdict == PC.PENDING and "so far (0/3 and 5/5 complete)" in v.ours

    def test_spread_is_scale_free(self):
        runs = [R.Run("push_door", "x", s, np.arange(N), np.zeros(N), np.zeros(N), np.array(decaying(scale=1 + s)))
                for s in (1, 2)]
        scaled = [R.Run("push_door", "x", r.seed, r.iteration, r.success, r.task_reward, 7 * r.intrinsic)
                  for r in runs]
        assert PC.seed_spread(runs) == pytest.approx(PC.seed_spread(scaled)) and PC.seed_spread(runs[:1]) != 0


@pytest.mark.parametrize("name,key", [("rnd_reward_normalized", "f2"), ("rnd_state_unnormalized", "f3")])
class TestDecay:
    def test_reproduced(self, tmp_path, name, key):
        write_default(tmp_path)
        write_ablation(tmp_path, name, FLAT)
        v = verdict(tmp_path, key)
        assert v.verdict == PC.REPRODUCED
        assert v.ours.startswith(f"final/peak intrinsic reward: {name} 1 (3 runs) vs default cw 100 0.0")

    def test_not_reproduced(self, tmp_path, name, key):
        write_default(tmp_path, intrinsic_of_seed=FLAT)
        write_ablation(tmp_path, name, lambda s: decaying())
        assert verdict(tmp_path, key).verdict == PC.NOT_REPRODUCED

    def test_pending(self, tmp_path, name, key):
        write_default(tmp_path, seeds=4)
        write_ablation(tmp_path, name, FLAT)
        v = verdict(tmp_path, key)
        assert v.verdict == PC.PENDING and "(3/3 and 4/5 complete)" in v.ours

    def test_final_over_peak(self, name, key):
        run = R.Run("push_door", "x", 1, np.arange(N), np.zeros(N), np.zeros(N), np.array([2.0] * 10 + [1.0] * 10))
        assert PC.final_over_peak(run, 10) == pytest.approx(0.5)


class TestCriticPolicyObs:
    def test_reproduced(self, tmp_path):
        write_default(tmp_path)
        write_ablation(tmp_path, "critic_policy_obs", SPREAD, finals=[0.0, 0.4, 0.0])
        v = verdict(tmp_path, "f4")
        assert v.verdict == PC.REPRODUCED
        assert v.ours == ("push_door critic_policy_obs 1/3 (default, privileged critic: "
                          "push_door curiosity_cw100 5/5)")

    def test_not_reproduced(self, tmp_path):
        write_ablation(tmp_path, "critic_policy_obs", SPREAD, finals=[0.0, 0.1, 0.2])
        v = verdict(tmp_path, "f4")
        assert v.verdict == PC.NOT_REPRODUCED and "push_door curiosity_cw100 0/0 so far" in v.ours

    def test_pending(self, tmp_path):
        write_ablation(tmp_path, "critic_policy_obs", SPREAD, seeds=2, finals=[0.0, 0.0])  # 0/3 or 1/3 to come
        v = verdict(tmp_path, "f4")
        assert v.verdict == PC.PENDING and v.ours.startswith("push_door critic_policy_obs 0/2 so far (2/3 complete")


def test_ablation_runs_are_kept_out_of_the_grid(tmp_path):
    write_default(tmp_path, seeds=2)
    write_ablation(tmp_path, "rnd_reward_normalized", FLAT)
    grid, ablations = PC.split_runs(R.find_runs(tmp_path), tmp_path)
    assert len(grid) == 2 and sorted(ablations) == ["rnd_reward_normalized"] and len(ablations[
        "rnd_reward_normalized"]) == 3


def test_empty_root_gives_pending_rows_with_numbers(tmp_path):
    write_run(tmp_path, "push_door", "sparse_seed1", 0.0)
    verdicts = PC.check_root(tmp_path, PLAN)
    assert [v.key for v in verdicts] == ["a", "b", "c", "d", "e", "f1", "f2", "f3", "f4"]
    assert all(v.verdict == PC.PENDING for v in verdicts) and all(v.ours for v in verdicts)


# ---------------------------------------------------------------------------------------------- report
def test_report_writes_the_claims_table_and_rnd_ablations_png(tmp_path):
    root = tmp_path / "grid"
    write_default(root)
    write_group(root, "push_door", "sparse", [0.0] * 3)
    for name, curves in (("rnd_predictor_same_size", SPREAD), ("rnd_reward_normalized", FLAT),
                         ("rnd_state_unnormalized", FLAT), ("critic_policy_obs", SPREAD)):
        write_ablation(root, name, curves)
    rows = {r["formulation"]: r for r in R.report(root)}
    assert rows["curiosity_cw100"]["runs"] == 5  # the ablations' push_door cw 100 runs are not the grid's
    text = (root / "report.md").read_text()
    assert (root / "rnd_ablations.png").stat().st_size > 0 and (root / "fig4.png").stat().st_size > 0
    assert "![rnd_ablations](rnd_ablations.png)" in text and "| rnd_reward_normalized | 3 | 0 | 3/3 |" in text
    table = text.rstrip("\n").split("## Paper claims")[1].strip().splitlines()
    claims = [line for line in table if line.startswith("| (")]
    assert len(claims) == 9 and table[-1] == claims[-1]  # the report ends with the claims table
    assert claims[0].startswith("| (a) sparse reward") and claims[0].endswith("| **pending** |")
    assert "push_door sparse 0/3 so far (0/3 complete, 1000 it)" in claims[0]  # 20 iterations of a 1000 plan


def test_report_without_ablations_draws_no_rnd_figure(tmp_path):
    write_group(tmp_path, "push_door", "sparse", [0.0])
    R.report(tmp_path)
    assert not (tmp_path / "rnd_ablations.png").exists()
    assert "## Paper claims" in (tmp_path / "report.md").read_text()


# ---------------------------------------------------------------------------------------------- critic_obs
OVERLAY = "experiments/ablations/critic_policy_obs.yaml"
THREADS = ["--set", "run.torch_threads=1", "--set", "env.sim.nthread=1"]


def _cfg(*args):
    return T.resolve_config(T.build_parser().parse_args(["--task", "push_door", *args]))


class TestCriticObs:
    def test_runner_cfg_maps_it(self):
        default, ablation = runner_cfg(_cfg()), runner_cfg(_cfg("--overlay", OVERLAY))
        assert default["obs_groups"]["critic"] == ["critic"] and ablation["obs_groups"]["critic"] == ["policy"]
        assert "critic_obs" not in default and "critic_obs" not in ablation  # not an rsl_rl key
        assert ablation["obs_groups"]["actor"] == ["policy"] and ablation["obs_groups"]["rnd_state"] == ["rnd_state"]

    def test_a_config_without_the_key_keeps_the_privileged_critic(self):
        cfg = _cfg()
        del cfg["train"]["critic_obs"]
        assert runner_cfg(cfg)["obs_groups"]["critic"] == ["critic"]

    def test_rnd_overlays_resolve(self):
        assert runner_cfg(_cfg("--overlay", "experiments/ablations/rnd_predictor_same_size.yaml"))[
            "algorithm"]["rnd_cfg"]["predictor_hidden_dims"] == [5]
        assert runner_cfg(_cfg("--overlay", "experiments/ablations/rnd_reward_normalized.yaml"))[
            "algorithm"]["rnd_cfg"]["reward_normalization"] is True
        assert runner_cfg(_cfg("--overlay", "experiments/ablations/rnd_state_unnormalized.yaml"))[
            "algorithm"]["rnd_cfg"]["state_normalization"] is False

    def test_one_tiny_iteration_with_the_overlay(self, tmp_path):
        args = ["--run-dir", str(tmp_path), *TINY, "--task", "push_door", "--max-iterations", "1",
                "--overlay", OVERLAY, *THREADS]
        assert T.main(args) == 0
        run_dir = tmp_path / "push_door" / "curiosity_cw100_seed0"
        assert yaml.safe_load((run_dir / "config.yaml").read_text())["train"]["critic_obs"] == "policy"
        with open(run_dir / "metrics.csv", newline="") as f:
            assert [r["iteration"] for r in csv.DictReader(f)] == ["0"]

    def test_a_bad_value_is_refused_before_anything_is_written(self, tmp_path, capsys):
        args = ["--run-dir", str(tmp_path), *TINY, "--task", "push_door", "--max-iterations", "1",
                "--set", "train.critic_obs=privileged", *THREADS]
        assert T.main(args) == 2
        assert "train.critic_obs must be one of ['critic', 'policy'], got 'privileged'" in capsys.readouterr().err
        assert list(tmp_path.iterdir()) == []

    def test_a_run_from_before_the_key_resumes_unchanged(self, tmp_path, capsys):
        args = ["--run-dir", str(tmp_path), *TINY, "--task", "push_door", "--reward", "sparse", *THREADS]
        assert T.main([*args, "--max-iterations", "1"]) == 0
        path = tmp_path / "push_door" / "sparse_seed0" / "config.yaml"
        cfg = yaml.safe_load(path.read_text())
        del cfg["train"]["critic_obs"]  # as saved before the key existed
        path.write_text(yaml.safe_dump(cfg, sort_keys=False))
        assert T.main([*args, "--max-iterations", "2", "--resume"]) == 0
        assert "predates the config keys ['train.critic_obs']" in capsys.readouterr().out
        assert yaml.safe_load(path.read_text())["train"]["critic_obs"] == "critic"
