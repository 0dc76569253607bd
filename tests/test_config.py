"""Strict YAML loading: extends, overlays and dotted overrides."""

import pytest

from curiosity_rl.config import ConfigError, apply_overrides, load_file, load_task_config, strict_merge
from curiosity_rl.envs import make


class TestStrictMerge:
    def test_unknown_key_names_key_and_source(self):
        with pytest.raises(ConfigError, match=r"overlay.yaml: unknown key 'env.sim.itrations'"):
            strict_merge({"env": {"sim": {"iterations": 1}}}, {"env": {"sim": {"itrations": 2}}}, "overlay.yaml")

    def test_section_replaced_by_scalar(self):
        with pytest.raises(ConfigError, match="'env' is a section"):
            strict_merge({"env": {"a": 1}}, {"env": 3}, "x")

    def test_merge_is_deep_and_does_not_mutate(self):
        base = {"a": {"b": 1, "c": 2}}
        merged = strict_merge(base, {"a": {"b": 5}}, "x")
        assert merged == {"a": {"b": 5, "c": 2}} and base == {"a": {"b": 1, "c": 2}}


class TestFiles:
    def test_task_file_extends_common(self):
        cfg = load_task_config("pull_door")
        assert cfg["env"]["task"]["door"]["opens"] == "pull" and cfg["env"]["task"]["door"]["hooks"] is True
        assert cfg["env"]["rewards"]["weights"]["height"] == 0.5  # from common.yaml

    def test_unknown_key_in_file(self, tmp_path):
        (tmp_path / "base.yaml").write_text("env:\n  a: 1\n")
        (tmp_path / "task.yaml").write_text("extends: base.yaml\nenv:\n  b: 2\n")
        with pytest.raises(ConfigError, match=r"task.yaml: unknown key 'env.b'"):
            load_file(tmp_path / "task.yaml")

    def test_overlay_file(self, tmp_path):
        overlay = tmp_path / "no_noise.yaml"
        overlay.write_text("env:\n  noise:\n    enabled: false\n")
        assert load_task_config("push_door", overlays=[overlay])["env"]["noise"]["enabled"] is False

    def test_missing_file(self):
        with pytest.raises(ConfigError, match="config file not found"):
            load_task_config("push_door", overlays=["does_not_exist.yaml"])


class TestOverrides:
    def test_dotted_values_are_yaml(self):
        cfg = apply_overrides({"env": {"n": 1, "r": [0, 0], "flag": True}}, ["env.n=7", "env.r=[1, 2]", "env.flag=false"])
        assert cfg == {"env": {"n": 7, "r": [1, 2], "flag": False}}

    @pytest.mark.parametrize("bad", ["env.n", "=3", "env..n=3"])
    def test_malformed(self, bad):
        with pytest.raises(ConfigError):
            apply_overrides({"env": {"n": 1}}, [bad])

    def test_make_rejects_unknown_keyword(self):
        with pytest.raises(ConfigError, match="unknown key 'env.nosie'"):
            make("push_door", 2, nosie={"enabled": False})

    def test_make_applies_overrides(self):
        env = make("push_door", 2, overrides=["env.sim.decimation=4"])
        assert env.step_dt == pytest.approx(0.04)  # the default 10 ms physics, 4 substeps

    def test_invalid_enum_values(self):
        with pytest.raises(ValueError, match="sim.solver must be one of"):
            make("push_door", 2, overrides=["env.sim.solver=fast"])
        with pytest.raises(ValueError, match="door_opens must be 'push' or 'pull'"):
            make("push_door", 2, overrides=["env.task.door.opens=slide"])


class TestTypes:
    """A value of the wrong type names the key, the value and the type expected; numbers widen to float."""

    @pytest.mark.parametrize("override, message", [
        ("env.sim.decimation=abc", "'env.sim.decimation' expects an integer (default 2), got 'abc' (a string)"),
        ("env.num_envs=2.5", "'env.num_envs' expects an integer"),
        ("rnd.enabled=1", "'rnd.enabled' expects a boolean"),
        ("env.terminations.collision_parts=base", "'env.terminations.collision_parts' expects a list"),
        ("env.terminations.collision_parts=[base,1]", "'env.terminations.collision_parts[1]' expects a string"),
        ("rnd.weight=lots", "'rnd.weight' expects a number (default 100.0), got 'lots'"),
    ])
    def test_wrong_type(self, override, message):
        with pytest.raises(ConfigError) as err:
            load_task_config("push_door", overrides=[override])
        assert message in str(err.value)

    def test_numbers_widen_to_float(self):
        cfg = load_task_config("push_door", overrides=["rnd.weight=200", "train.algorithm.learning_rate=1e-3"])
        assert cfg["rnd"]["weight"] == 200.0 and isinstance(cfg["rnd"]["weight"], float)
        assert cfg["train"]["algorithm"]["learning_rate"] == 1e-3  # YAML 1.1 reads '1e-3' as a string

    def test_null_default_takes_a_section(self):
        cfg = load_task_config("push_door", overrides=["rnd.weight_schedule={mode: linear, final_value: 0}"])
        assert cfg["rnd"]["weight_schedule"] == {"mode": "linear", "final_value": 0}

    def test_file_overlay_is_checked_too(self, tmp_path):
        bad = tmp_path / "bad.yaml"
        bad.write_text("env:\n  episode_length_s: long\n")
        with pytest.raises(ConfigError, match=f"{bad}: 'env.episode_length_s' expects a number"):
            load_task_config("push_door", overlays=[bad])


class TestTaskName:
    """Every task file records its REGISTRY name, and runs are recognised by it."""

    @pytest.mark.parametrize("task", ["push_door", "pull_door", "package"])
    def test_task_files_record_their_name(self, task):
        from curiosity_rl.rollout import task_of
        cfg = load_task_config(task)
        assert cfg["env"]["task"]["name"] == task and task_of(cfg) == task

    def test_runs_saved_before_the_name_are_recognised_by_kind(self):
        from curiosity_rl.rollout import task_of
        cfg = load_task_config("pull_door")
        del cfg["env"]["task"]["name"]
        assert task_of(cfg) == "pull_door"

    def test_make_refuses_another_tasks_config(self):
        with pytest.raises(ValueError, match="the config is the 'pull_door' task's"):
            make("push_door", cfg=load_task_config("pull_door"))
