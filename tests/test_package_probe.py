"""What the package model allows a scripted grab (benchmarks/package_probe.py): the front legs reach
the package and squeeze it hard enough; on the current model (a 0.46 m wide package, no margins) the
wheel faces press its side faces flat and the scripted grab-carry-drop at Table 3's means delivers it; on the
model before (`WhatIf(old_package=True)`: 0.3 m wide, 1 cm margins on package and table top) the front shanks
force the grip onto the package's top edges, the package rests 2 cm above the table and the grab fails
(docs/results/package.md, section 2)."""

import mujoco
import numpy as np
import pytest

from tests.conftest import load_benchmark

TABLE_SURFACE = 0.72  # m, package.xml: table z 0 + table_top z 0.70 + half-height 0.02


@pytest.fixture(scope="module")
def probe():
    return load_benchmark("package_probe")


def _grip_at_the_table(probe, what_if):
    """The probe with its base driven to the table (kinematically), the planned grip, and the contacts of the
    left wheel with the package when the wheel is 3 mm further in (as the planner finds them)."""
    p = probe.PackageProbe(what_if=what_if)
    p._set_base(np.array([probe.START_XY[0] + probe.APPROACH, 0.0]), 0.0)
    p.d.qpos[p.m.jnt_qposadr[p.m.joint("base_free").id]] = probe.START_XY[0] + probe.APPROACH
    mujoco.mj_forward(p.m, p.d)
    grip = p.plan_grip()
    p._pose_legs(grip.wheel - [0.0, 0.003, 0.0])
    mujoco.mj_fwdPosition(p.m, p._kin)
    pair = {p.legs[0].wheel_geom, p.package_geom}
    contacts = [c for c in p._kin.contact[: p._kin.ncon] if {c.geom1, c.geom2} == pair]
    tilts = [float(np.degrees(np.arcsin(abs(c.frame[2])))) for c in contacts]
    p._pose_legs(grip.wheel)
    haa = [float(p._kin.qpos[leg.qadr[0]]) for leg in p.legs]
    return p, grip, tilts, haa


def test_inverse_kinematics_reaches_a_reachable_point(probe):
    """The IK finds joint angles for a wheel position that a known joint configuration produces."""
    p = probe.PackageProbe()
    leg, kin = p.legs[1], mujoco.MjData(p.m)
    kin.qpos[:] = p.d.qpos
    kin.qpos[leg.qadr] = [0.3, 1.7, -1.4]
    mujoco.mj_kinematics(p.m, kin)
    target = kin.xpos[leg.wheel].copy()
    kin.qpos[leg.qadr] = p.d.qpos[leg.qadr]  # start from the default pose, 0.5 m away
    q, err = leg.solve(kin, kin.qpos[leg.qadr].copy(), target, 100)
    assert np.linalg.norm(target - p.d.xpos[leg.wheel]) > 0.3
    assert err < 1e-3
    assert np.all(q >= leg.range[:, 0]) and np.all(q <= leg.range[:, 1])


@pytest.mark.parametrize("old, above", [(False, 0.0), (True, 0.0199)])
def test_the_package_rests_on_the_table_top(probe, old, above):
    """The earlier model's margin bug: with margin 0.01 and gap 0.01 on table top and package the package settles
    19.9 mm above the table; without them it rests on it (within 1 mm)."""
    p = probe.PackageProbe(what_if=probe.WhatIf(old_package=old))
    half = p.package_half[2]
    p.phase("settle", probe.RAISED, 1.0)
    assert p.package_pos()[2] - (TABLE_SURFACE + half) == pytest.approx(above, abs=1e-3)
    assert p.package_supported()


def test_the_wheel_faces_press_the_package_sides_flat(probe):
    """On the 0.46 m package (2 cm less than the wheels' inner faces at HAA = 0) the planned grip needs only a
    few centiradians of HAA: each wheel face touches a side face with several points and horizontal normals,
    below the top edge. The shanks still keep the wheel centres above the package top."""
    p, grip, tilts, haa = _grip_at_the_table(probe, probe.WhatIf())
    top = p.package_pos()[2] + p.package_half[2]
    assert p.package_half[1] == pytest.approx(0.23)
    assert len(tilts) >= 3 and max(tilts) < 1.0
    assert grip.contact[2] < top - 0.01
    assert max(abs(q) for q in haa) < 0.1
    assert grip.above_top >= 0.04 and grip.shank_distance >= probe.SHANK_CLEARANCE
    assert p._shank_distance(grip.wheel - [0.0, 0.0, 0.03]) < 0.0  # 3 cm lower the shanks are in the package


def test_the_shanks_force_the_grip_onto_the_old_package_top_edge(probe):
    """A front shank ends 45 mm inboard of its wheel: on the old 0.3 m package the wheels toe in ~0.37 rad and
    the lowest grip whose shanks clear the package has the wheel centres above the package top and a rim
    point on each top edge."""
    p, grip, tilts, haa = _grip_at_the_table(probe, probe.WhatIf(old_package=True))
    top = p.package_pos()[2] + p.package_half[2]
    assert p.package_half[1] == pytest.approx(0.15)
    assert grip.above_top >= 0.04
    assert abs(grip.contact[2] - top) < 0.005
    # The rim touches the package there; how many contacts the cylinder-box collider reports on an edge, and
    # their normals, differ between MuJoCo versions (4.0.0: two, normal vertical; 4.1.0: one, tilted > 5 deg).
    assert tilts
    assert min(abs(q) for q in haa) > 0.3
    assert grip.shank_distance >= probe.SHANK_CLEARANCE
    lower = grip.wheel - [0.0, 0.0, 0.03]  # 3 cm lower, the shanks are within the old package's 1 cm margin
    assert p._shank_distance(lower) < 0.01


def test_the_wheels_reach_and_squeeze_the_package_without_terminating_contact(probe):
    """The squeeze is several times what Coulomb friction needs to hold the package at Table 3's means."""
    p = probe.PackageProbe()
    p.squeeze()
    weight = probe.PackageParams().package_mass * 9.81
    assert p.result.squeeze > 3.0 * weight / (2 * probe.PackageParams().friction)
    assert not p.result.collisions, p.result.collisions


def test_scripted_grab_and_drop_at_table3_means(probe):
    """The trained model: the package is lifted, carried and dropped in the bin with no terminating contact,
    touching the table or a front wheel all the way to the bin."""
    result = probe.PackageProbe().run()
    assert result.in_bin, result.phases
    assert not result.collisions, result.collisions
    assert result.unsupported_steps == 0
    assert result.lifted > 0.04


def test_the_old_package_slips_out_of_the_rim_grip(probe):
    """The record of the earlier model: the package lifts a few cm, pitches out of the rim grip
    onto the front shanks and slides back onto the table (docs/results/package.md, section 2)."""
    p = probe.PackageProbe(what_if=probe.WhatIf(old_package=True))
    result = p.run()
    assert not result.in_bin
    assert 0.02 < result.lifted < 0.06
    assert max(ph["pitch"] for ph in result.phases) > 10.0
    assert p.package_pos()[2] == pytest.approx(p.package_rest_z, abs=0.002)  # back on the table
    assert p.package_supported() and result.unsupported_steps == 0
    assert {body for body, _ in result.collisions} >= {"LF_SHANK", "RF_SHANK"}, result.collisions
