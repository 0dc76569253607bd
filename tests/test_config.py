"""Strict YAML loading: extends, overlays and dotted overrides."""

import pytest
import yaml

from curiosity_rl.config import (
    EXPERIMENTS_DIR,
    MOVED_TO_TASK_FILES,
    ConfigError,
    apply_overrides,
    drop_moved_keys,
    load_file,
    load_task_config,
    strict_merge,
)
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

    def test_pull_door_keeps_the_discovery_phase_and_cw_200(self):
        # the pull door's protocol (docs/results/pull_door.md section 7); the push door keeps the paper's defaults
        pull, push = load_task_config("pull_door"), load_task_config("push_door")
        assert pull["rnd"]["weight"] == 200.0 and pull["schedule"]["enabled"]
        assert pull["schedule"]["discovery_iterations"] == pull["run"]["max_iterations"] == 2000
        assert push["rnd"]["weight"] == 100.0 and not push["schedule"]["enabled"]

    def test_package_penalises_shank_contacts_and_the_overlay_restores_the_literal_scope(self):
        # the package's (docs/results/package.md section 3); the doors keep the literal scope
        package = load_task_config("package")["env"]
        assert package["terminations"]["collision_parts"] == ["base", "hip", "thigh"]
        assert package["rewards"]["weights"]["part_contact"] == 1.0
        literal = load_task_config("package", ["ablations/all_parts_terminate.yaml"])["env"]
        assert literal["terminations"]["collision_parts"] == ["base", "hip", "thigh", "shank"]
        assert literal["rewards"]["weights"]["part_contact"] == 0.0
        assert (load_task_config("push_door")["env"]["terminations"]["collision_parts"]
                == literal["terminations"]["collision_parts"])

    def test_unknown_key_in_file(self, tmp_path):
        (tmp_path / "base.yaml").write_text("env:\n  a: 1\n")
        (tmp_path / "task.yaml").write_text("extends: base.yaml\nenv:\n  b: 2\n")
        with pytest.raises(ConfigError, match=r"task.yaml: unknown key 'env.b'"):
            load_file(tmp_path / "task.yaml")

    def test_overlay_file(self, tmp_path):
        overlay = tmp_path / "no_noise.yaml"
        overlay.write_text("env:\n  noise:\n    enabled: false\n")
        assert load_task_config("push_door", overlays=[overlay])["env"]["noise"]["enabled"] is False

    def test_task_file_adds_keys_only_in_sections_open_for_tasks(self, tmp_path):
        (tmp_path / "base.yaml").write_text("env:\n  task:\n    name: ''\n  randomization:\n    friction: [1, 0]\n"
                                            "  sim:\n    timestep: 0.01\n")
        (tmp_path / "task.yaml").write_text("extends: base.yaml\nenv:\n  task:\n    name: t\n    lid: {open: true}\n"
                                            "  randomization:\n    lid_mass: [1, 0]\n")
        cfg = load_file(tmp_path / "task.yaml")
        assert cfg["env"]["task"] == {"name": "t", "lid": {"open": True}}
        assert cfg["env"]["randomization"]["lid_mass"] == [1, 0]
        (tmp_path / "typo.yaml").write_text("extends: base.yaml\nenv:\n  sim:\n    timestpe: 0.02\n")
        with pytest.raises(ConfigError, match=r"typo.yaml: unknown key 'env.sim.timestpe'"):
            load_file(tmp_path / "typo.yaml")
        # Inside a section the task added, the files extending it are strict again.
        (tmp_path / "child.yaml").write_text("extends: task.yaml\nenv:\n  task:\n    lid:\n      opne: false\n")
        with pytest.raises(ConfigError, match=r"unknown key 'env.task.lid.opne'"):
            load_file(tmp_path / "child.yaml")

    def test_overlays_and_overrides_stay_strict_in_open_sections(self, tmp_path):
        overlay = tmp_path / "overlay.yaml"
        overlay.write_text("env:\n  randomization:\n    handle_hieght: [1.0, 0.1]\n")
        with pytest.raises(ConfigError, match="unknown key 'env.randomization.handle_hieght'"):
            load_task_config("push_door", overlays=[overlay])
        with pytest.raises(ConfigError, match="unknown key 'env.task.package'"):
            load_task_config("push_door", overrides=["env.task.package={bin_height: 1.0}"])

    def test_each_task_has_only_its_own_settings(self):
        door, package = load_task_config("push_door")["env"], load_task_config("package")["env"]
        assert "package" not in door["task"] and "package_mass" not in door["randomization"]
        assert "door" not in package["task"] and "door_opened" not in package["rewards"]["weights"]
        assert door["randomization"]["handle_height"] == [1.0, 0.0] and package["terminations"]["package_unsupported"]

    @pytest.mark.parametrize("overlay", sorted(str(p.relative_to(EXPERIMENTS_DIR)) for folder in
                                               ("ablations", "rewards", "profiles")
                                               for p in (EXPERIMENTS_DIR / folder).glob("*.yaml")))
    def test_every_overlay_applies_to_its_tasks_and_only_those(self, overlay):
        door_only = ("ablations/handle_35mm.yaml", "ablations/oracle_hinge_guidance.yaml", "rewards/dense_door.yaml")
        meant_for = (["push_door", "pull_door"] if overlay in door_only
                     else ["package"] if overlay in ("rewards/dense_package.yaml",
                                                     "ablations/package_support_grace.yaml")
                     else ["push_door", "pull_door", "package"])
        for task in ("push_door", "pull_door", "package"):
            if task in meant_for:
                load_task_config(task, overlays=[overlay])
            else:
                with pytest.raises(ConfigError, match=f"{overlay}: unknown key"):
                    load_task_config(task, overlays=[overlay])

    def test_missing_file(self):
        with pytest.raises(ConfigError, match="config file not found"):
            load_task_config("push_door", overlays=["does_not_exist.yaml"])


class TestOverrides:
    def test_dotted_values_are_yaml(self):
        cfg = apply_overrides({"env": {"n": 1, "r": [0, 0], "flag": True}},
                              ["env.n=7", "env.r=[1, 2]", "env.flag=false"])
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
        with pytest.raises(ValueError, match="task.door.opens must be 'push' or 'pull'"):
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


class TestMovedKeys:
    """Runs saved while common.yaml held every task's settings carry the other task's; they are dropped at
    their old default and refused otherwise."""

    def _saved(self, task: str) -> dict:
        """A config as a run saved it before the task configs were split: the task's plus the other task's old
        defaults."""
        cfg = load_task_config(task)
        for path, value in MOVED_TO_TASK_FILES.items():
            section = cfg
            for key in path[:-1]:
                section = section[key]
            section.setdefault(path[-1], value)
        return cfg

    @pytest.mark.parametrize("task", ["push_door", "package"])
    def test_other_tasks_defaults_are_dropped_and_reported(self, task):
        saved, defaults = self._saved(task), load_task_config(task)
        dropped = drop_moved_keys(saved, defaults, "config.yaml")
        assert saved == defaults
        expected = "env.task.package" if task == "push_door" else "env.task.door"
        assert expected in dropped and len(dropped) == sum(
            1 for path in MOVED_TO_TASK_FILES if ".".join(path) not in _dotted_keys(defaults))

    def test_a_section_saved_before_a_key_existed_is_still_a_default(self):
        saved = self._saved("package")
        del saved["env"]["task"]["door"]["handle_standoff"]  # runs from before the handle standoff was a setting
        drop_moved_keys(saved, load_task_config("package"), "config.yaml")
        assert "door" not in saved["env"]["task"]

    @pytest.mark.parametrize("key, value", [("package_mass", [2.0, 1.0]), ("package_xy", [0.0, 0.2])])
    def test_a_setting_that_was_used_is_refused(self, key, value):
        saved = self._saved("push_door")
        saved["env"]["randomization"][key] = value
        with pytest.raises(ConfigError, match=f"config.yaml: 'env.randomization.{key}' = .* is not a setting of "
                                              f"this run's task"):
            drop_moved_keys(saved, load_task_config("push_door"), "config.yaml")

    def test_a_nonzero_weight_of_another_tasks_term_is_refused(self):
        saved = self._saved("pull_door")
        saved["env"]["rewards"]["weights"]["package_velocity"] = 0.01
        with pytest.raises(ConfigError, match="'env.rewards.weights.package_velocity' = 0.01"):
            drop_moved_keys(saved, load_task_config("pull_door"), "config.yaml")

    def test_resume_of_a_run_saved_before_drops_them_too(self, tmp_path, capsys):
        from curiosity_rl.run_dir import check_run_dir

        (tmp_path / "config.yaml").write_text(yaml.safe_dump(self._saved("push_door")))
        assert check_run_dir(tmp_path, load_task_config("push_door"), resume=True) is None
        assert "dropped: ['env.task.package'" in capsys.readouterr().out

    def test_saved_runs_load_with_the_other_tasks_keys_dropped(self, tmp_path):
        from curiosity_rl.rollout import load_run_config

        (tmp_path / "config.yaml").write_text(yaml.safe_dump(self._saved("package")))
        assert load_run_config(tmp_path) == load_task_config("package")


def _dotted_keys(cfg: dict, prefix: str = "") -> set[str]:
    keys = set()
    for key, value in cfg.items():
        keys.add(prefix + key)
        if isinstance(value, dict):
            keys |= _dotted_keys(value, f"{prefix}{key}.")
    return keys


class TestTaskSectionKeys:
    """A key a task file adds outside randomisation and reward weights must be one its env declares."""

    @pytest.mark.parametrize("section, key", [("rewards", "dense_hinge_clipp"), ("terminations", "door_slam"),
                                              ("noise", "handle_pos"), ("task", "doors")])
    def test_misspelt_task_key_is_an_error(self, section, key):
        cfg = load_task_config("push_door")
        cfg["env"][section][key] = 1.0  # what a task file's `extends` may add
        with pytest.raises(ConfigError, match=rf"env\.{section} of the push_door task: unknown keys \['{key}'\]"):
            make("push_door", 2, cfg=cfg)

    def test_missing_task_key_is_an_error(self):
        cfg = load_task_config("package")
        del cfg["env"]["terminations"]["package_unsupported"]
        with pytest.raises(ConfigError, match=r"missing keys \['package_unsupported'\]"):
            make("package", 2, cfg=cfg)
