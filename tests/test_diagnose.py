"""Episode diagnostics: how episodes end, collision partners, door and package statistics."""

import csv

import numpy as np
import pytest

from curiosity_rl import diagnose as D
from curiosity_rl.envs import make
from curiosity_rl.rollout import random_policy
from tests.conftest import quadruped_env


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class TestContactReader:
    def test_base_on_the_floor_names_both(self):
        env = quadruped_env("push_door", 2, seed=0)
        env.qpos[0, env.base_qadr + 2] = 0.05  # base sunk into the floor
        pairs = D.ContactReader(env).pairs(0)
        assert ("base", "floor") in pairs

    def test_crossed_legs_name_the_other_leg(self):
        env = quadruped_env("push_door", 2, seed=0)
        env.qpos[1, env.base_qadr + 2] = 5.0  # in the air: only self-contacts
        lf, rf = env.act_qadr[0], env.act_qadr[3]  # LF_HAA, RF_HAA
        env.qpos[1, lf], env.qpos[1, rf] = -0.72, 0.72  # both front legs swung inwards until they cross
        pairs = D.ContactReader(env).pairs(1)
        assert pairs and all(b not in ("floor", "door", "wall") for _, b in pairs)
        assert any(a.startswith("LF") and b.startswith("RF") or a.startswith("RF") and b.startswith("LF")
                   for a, b in pairs)


class TestCollisionPairs:
    def test_a_sensed_body_without_a_contact_left_is_named_within_the_step(self):
        pairs = D.collision_pairs({("LH_SHANK", "floor")}, ["LH_SHANK", "RF_THIGH"])
        assert pairs == [("LH_SHANK", "floor"), ("RF_THIGH", D.WITHIN_STEP)]

    def test_recomputed_contacts_are_kept_as_they_are(self):
        seen = {("RF_SHANK", "RH_THIGH"), ("RH_THIGH", "RF_SHANK")}
        assert D.collision_pairs(seen, ["RF_SHANK", "RH_THIGH"]) == sorted(seen)
        assert D.collision_pairs(set(), []) == []


class TestDiagnose:
    def test_every_episode_recorded_once_with_its_end(self):
        env = make("pull_door", 16, seed=3)
        recorder = D.diagnose(env, random_policy(16, 16, seed=3), contact_envs=4)
        assert sorted(r["env"] for r in recorder.records) == list(range(16))
        ends = {r["end"] for r in recorder.records}
        assert ends <= {"time_out", "collision", "base_low", "base_low+collision", "instability"}
        for r in recorder.records:
            assert 0.0 <= r["max_hinge_rad"] <= 2.4 + 1e-6 and r["length_s"] > 0
            if "collision" in r["end"]:  # the sensor that ended it names at least its body
                assert r["collision_contacts"] and all("x" in pair for pair in r["collision_contacts"].split())
        assert not env.step_observers  # removed afterwards

    def test_base_travel_from_the_first_step(self):
        env = make("push_door", 2, seed=0)
        recorder = D.EpisodeRecorder(env, contact_envs=0)
        no_flags = {"collision": np.zeros(2, dtype=bool)}
        for i, (x, y) in enumerate([(1.0, 2.0), (1.3, 2.4), (1.3, 2.0)]):
            state = {"base_pos": np.array([[x, y, 0.5], [5.0, 5.0, 0.5]]), "q_hinge": np.zeros(2),
                     "q_handle": np.zeros(2), "robot_contacts": np.zeros((2, len(D.C.COLLISION_BODIES)), dtype=bool)}
            recorder(env, state, no_flags, np.array([True, False]),
                     np.array([0]) if i == 2 else np.array([], dtype=int))
        (record,) = recorder.records
        assert record["max_base_travel_m"] == pytest.approx(0.5)  # (0.3, 0.4) from the start
        assert record["base_path_m"] == pytest.approx(0.9)
        assert record["final_base_travel_m"] == pytest.approx(0.3)
        assert (record["final_base_dx_m"], record["final_base_dy_m"]) == pytest.approx((0.3, 0.0))
        assert recorder.path_length[1] == 0.0  # the other env stood still
        assert "base travel" in D.base_travel_summary(recorder.records)
        assert (record["start_base_x_m"], record["start_base_y_m"]) == pytest.approx((1.0, 2.0))
        assert (record["final_base_x_m"], record["final_base_y_m"]) == pytest.approx((1.3, 2.0))

    @pytest.mark.parametrize("task, sign", [("pull_door", 1.0), ("push_door", -1.0)])
    def test_where_the_base_ends_about_the_hinge(self, task, sign):
        """door.xml: hinge at (1.5, -0.47), the closed door along +y; a pull door swings towards the robot."""
        env = make(task, 1, seed=0)
        frame = D.door_hinge_frame(D.ContactReader(env).model)
        assert frame[0] == pytest.approx((1.5, -0.47)) and frame[1] == pytest.approx((0.0, 1.0)) and frame[2] == sign
        # in front of the door's free half, beside the hinge out of its sweep, on the far side of the wall
        cases = (((0.8, 0.2), 0.969, 0.807), ((0.8, -1.0), 0.878, 2.219), ((2.0, 0.2), 0.836, -0.641))
        for xy, distance, angle in cases:
            assert D.around_hinge(frame, np.array(xy)) == pytest.approx((distance, sign * angle), abs=1e-3)
        recorder = D.EpisodeRecorder(env, contact_envs=0)
        state = {"base_pos": np.array([[0.8, -1.0, 0.5]]), "q_hinge": np.zeros(1), "q_handle": np.zeros(1),
                 "robot_contacts": np.zeros((1, len(D.C.COLLISION_BODIES)), dtype=bool)}
        recorder(env, state, {"collision": np.zeros(1, dtype=bool)}, np.array([True]), np.array([0]))
        (record,) = recorder.records
        assert (record["final_base_hinge_m"], record["final_base_hinge_rad"]) == pytest.approx((0.878, sign * 2.219),
                                                                                                abs=1e-3)

    def test_cli_writes_tables(self, tmp_path, capsys):
        out = tmp_path / "diag"
        assert D.main(["--task", "package", "--random-policy", "--episodes", "8", "--contact-envs", "2",
                       "--out", str(out)]) == 0
        rows = _read(out / "episodes.csv")
        assert len(rows) == 8 and "final_package_bin_m" in rows[0]
        assert (out / "collisions.csv").exists()
        summary = (out / "summary.txt").read_text()
        assert summary.startswith("# random policy; mean action; seed 12345") and "base travel" in summary
        assert "episodes: success" in capsys.readouterr().out

    def test_bad_input(self, capsys):
        assert D.main(["--task", "pull_door", "--episodes", "4"]) == 2  # no trained policy without --run
        assert "random-policy" in capsys.readouterr().err
        assert D.main(["--task", "pull_door", "--random-policy", "--episodes", "0"]) == 2
