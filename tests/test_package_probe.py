"""What the package model allows a scripted grab (benchmarks/package_probe.py, issue 12): the front legs reach
the package and squeeze it hard enough, but the front shanks force the grip onto the package's top edges, and
the scripted grab-carry-drop at Table 3's means does not deliver the trained package yet; it does deliver
the proposed one (docs/results/package.md, section 2)."""

import importlib.util
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

PROBE = Path(__file__).resolve().parents[1] / "benchmarks" / "package_probe.py"


@pytest.fixture(scope="module")
def probe():
    spec = importlib.util.spec_from_file_location("package_probe", PROBE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses resolve their annotations through sys.modules
    spec.loader.exec_module(module)
    return module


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


def test_the_shanks_force_the_grip_onto_the_package_top_edge(probe):
    """A front shank ends 45 mm inboard of its wheel: on the 0.3 m package the lowest grip whose shanks clear
    the package has the wheel centres above the package top and the rims on its top edges."""
    p = probe.PackageProbe()
    p._set_base(np.array([probe.START_XY[0] + probe.APPROACH, 0.0]), 0.0)
    p.d.qpos[p.m.jnt_qposadr[p.m.joint("base_free").id]] = probe.START_XY[0] + probe.APPROACH
    mujoco.mj_forward(p.m, p.d)
    grip = p.plan_grip()
    top = p.package_pos()[2] + p.package_half[2]
    assert grip.above_top >= 0.04
    assert abs(grip.contact[2] - top) < 0.005
    assert grip.shank_distance >= probe.SHANK_CLEARANCE
    lower = grip.wheel - [0.0, 0.0, 0.03]  # 3 cm lower, the shanks are within the package's 1 cm margin
    assert p._shank_distance(lower) < 0.01


def test_the_wheels_reach_and_squeeze_the_package_without_terminating_contact(probe):
    """The squeeze is several times what Coulomb friction needs to hold the package at Table 3's means."""
    p = probe.PackageProbe()
    p.squeeze()
    weight = probe.PackageParams().package_mass * 9.81
    assert p.result.squeeze > 3.0 * weight / (2 * probe.PackageParams().friction)
    assert not p.result.collisions, p.result.collisions


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="issue 12: the package slips and pitches out of the rim grip at lift-off "
                                       "(docs/results/package.md, section 2); remove this mark once it is delivered")
def test_scripted_grab_and_drop_at_table3_means(probe):
    result = probe.PackageProbe().run()
    assert result.in_bin, result.phases
    assert not result.collisions, result.collisions


def test_the_proposed_package_is_grabbed_carried_and_dropped(probe):
    """Section 2's proposal: a 0.46 m wide package (the wheel faces press its sides flat) without the table
    top's and package's 1 cm margins is delivered at Table 3's means with no terminating contact."""
    what_if = probe.WhatIf(package_size=(0.1, 0.23, 0.1), no_margins=True)
    result = probe.PackageProbe(what_if=what_if).run()
    assert result.in_bin, result.phases
    assert not result.collisions, result.collisions
    assert result.unsupported_steps == 0
