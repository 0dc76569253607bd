"""The pull door can be opened and held with the trained robot's leg, hook, actuators and limits
(benchmarks/pull_door_probe.py): a scripted right-leg motion with the base carried by a weld."""

import mujoco
import numpy as np
import pytest

from curiosity_rl.config import load_task_config
from curiosity_rl.envs import constants as C
from curiosity_rl.envs.door_env import DoorEnv
from curiosity_rl.envs.registry import task_model
from curiosity_rl.envs.scene import build_model
from tests.conftest import load_benchmark


def _gap_behind_lever(standoff):
    """Gap and lever x of the pull door with the lever `standoff` off the face (None: door.xml's own)."""
    m = (build_model(DoorEnv.scene_xml) if standoff is None
         else task_model("pull_door", overrides=[f"env.task.door.handle_standoff={standoff}"]))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    lever, panel = m.geom("handle_lever"), m.geom("door_panel")
    door_face_x = d.geom_xpos[panel.id][0] - panel.size[0]
    return door_face_x - (d.geom_xpos[lever.id][0] + lever.size[0]), d.geom_xpos[lever.id][0]


def test_lever_leaves_room_for_the_hook():
    """At the default standoff the gap between the lever's back and the door face is wider than the hook
    bar (24 mm); the earlier standoff of 35 mm left 21 mm."""
    standoff = float(load_task_config("pull_door")["env"]["task"]["door"]["handle_standoff"])
    gap, _ = _gap_behind_lever(standoff)
    assert gap > 2 * C.HOOK_RADIUS + 0.01, f"gap {gap:.3f} m behind the lever"
    old_gap, old_x = _gap_behind_lever(0.035)
    assert abs(old_gap - 0.021) < 1e-9 and abs(old_x - 1.445) < 1e-9  # door.xml's earlier layout
    assert abs(_gap_behind_lever(None)[0] - gap) < 1e-9  # door.xml itself carries the default


def test_handle_standoff_out_of_range_is_refused():
    with pytest.raises(ValueError, match="handle_standoff"):
        task_model("push_door", overrides=["env.task.door.handle_standoff=0.01"])


def test_scripted_pull_opens_and_holds_the_door():
    probe = load_benchmark("pull_door_probe")
    result = probe.PullProbe(probe.DoorParams()).run()
    assert result.unlocked_at is not None, result.phases
    assert 1.5 < result.hinge < 2.1, result.phases
    assert not result.collisions, result.collisions


def test_the_same_pull_with_the_base_held_in_front_is_stopped_by_the_door_meeting_the_base():
    """The stall of the learned pull-door policies that stay in front of the door (docs/results/fig4/README.md):
    held where the pull starts, the door swings into the base at about 0.38 rad and the hook loses the lever."""
    probe = load_benchmark("pull_door_probe")
    result = probe.PullProbe(probe.DoorParams(), hold_base=True).run()
    assert result.unlocked_at is not None, result.phases
    assert 0.2 < result.max_hinge < 0.6 and result.hinge < 1.5, result.phases
    assert ("base", "door_panel") in result.collisions, result.collisions


def test_old_handle_overlay_builds_the_old_lever():
    from curiosity_rl.config import EXPERIMENTS_DIR
    from curiosity_rl.envs import make
    cfg = load_task_config("push_door", overlays=[EXPERIMENTS_DIR / "ablations" / "handle_35mm.yaml"])
    env = make("push_door", 2, seed=0, cfg=cfg)
    lever_x = (env.model.geom_pos[env.model.geom("handle_lever").id][0]
               + env.model.body_pos[env.model.body(C.DOOR_HANDLE_BODY).id][0])
    assert abs(lever_x - (-0.055)) < 1e-9  # door frame: face at -0.02, lever 35 mm in front of it


def test_runs_saved_before_the_standoff_key_keep_the_old_lever(tmp_path):
    """play / evaluate of a run whose config predates `handle_standoff` rebuild its 35 mm lever."""
    import yaml

    from curiosity_rl.rollout import load_run_config
    cfg = load_task_config("push_door")
    del cfg["env"]["task"]["door"]["handle_standoff"]
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    assert load_run_config(tmp_path)["env"]["task"]["door"]["handle_standoff"] == 0.035
    cfg["env"]["task"]["door"]["handle_standoff"] = 0.06  # a run that saved the key keeps its value
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(cfg))
    assert load_run_config(tmp_path)["env"]["task"]["door"]["handle_standoff"] == 0.06


class TestStallGeometry:
    """benchmarks/pull_door_stall.py's angle around the hinge agrees with the simulated pull door."""

    def test_a_point_on_the_panel_reads_the_door_angle(self):
        stall = load_benchmark("pull_door_stall")
        m = task_model("pull_door", overrides=["env.task.door.handle_standoff=0.06"])
        d = mujoco.MjData(m)
        hinge_q = m.jnt_qposadr[m.joint(C.DOOR_HINGE).id]
        marker = m.site(C.HANDLE_MARKER_SITE).id
        for angle in (0.0, 0.4, 1.2):
            d.qpos[hinge_q] = angle
            mujoco.mj_forward(m, d)
            hinge_xy = d.xpos[m.body(C.DOOR_BODY).id, :2]
            # The marker (the lever's pivot) stands 0.07 m off the panel's centre line on the robot's side, 0.8 m
            # from the hinge: the panel reaches that point atan(0.07 / 0.8) later than the door angle.
            r, a = stall.around_hinge(d.site_xpos[marker, :2][None], hinge_xy)
            assert r[0] == pytest.approx(np.hypot(0.8, 0.07), abs=1e-3)
            assert a[0] - angle == pytest.approx(np.arctan2(0.07, 0.8), abs=1e-3)
