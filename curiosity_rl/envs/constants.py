"""Names and paths of the robot and the paper's scenes: the one place that spells their MJCF names (an
example task keeps its few names in its own module)."""

from __future__ import annotations

from pathlib import Path

RESOURCES = Path(__file__).resolve().parents[2] / "resources"
ROBOT_XML = RESOURCES / "robots" / "wheeled_quadruped.xml"
SCENES_DIR = RESOURCES / "scenes"  # each task's env class names its scene MJCF here (`scene_xml`)

LEGS = ("LF", "RF", "LH", "RH")
FRONT_LEGS = ("LF", "RF")
LEG_JOINT_KINDS = ("HAA", "HFE", "KFE")

# Actuated joints in actuator order: 12 leg joints (leg-major), then the 4 wheels.
LEG_JOINTS = tuple(f"{leg}_{kind}" for leg in LEGS for kind in LEG_JOINT_KINDS)
WHEEL_JOINTS = tuple(f"{leg}_WHEEL_joint" for leg in LEGS)
ACTUATED_JOINTS = LEG_JOINTS + WHEEL_JOINTS
NUM_LEG_JOINTS = len(LEG_JOINTS)
NUM_ACTIONS = len(ACTUATED_JOINTS)

BASE_BODY = "base"
BASE_FREE_JOINT = "base_free"
WHEEL_BODIES = tuple(f"{leg}_WHEEL" for leg in LEGS)
FRONT_WHEEL_BODIES = tuple(f"{leg}_WHEEL" for leg in FRONT_LEGS)
FRONT_WHEEL_JOINTS = tuple(f"{leg}_WHEEL_joint" for leg in FRONT_LEGS)
# Bodies whose contact with anything ends an episode (A.1 "robot in collision"): all but the wheels.
COLLISION_BODIES = (BASE_BODY,) + tuple(f"{leg}_{part}" for leg in LEGS for part in ("HIP", "THIGH", "SHANK"))
# Robot body pairs that no joint configuration brings within 2 cm of each other (1,000,000 uniform joint
# configurations, hooks included: `python benchmarks/contact_pairs.py`, 2026-12-14). `sim.contact_excludes`
# excludes them from collision detection; every pair that can touch (leg-leg, shank-base) stays tested.
UNREACHABLE_BODY_PAIRS = (
    ('LF_HIP', 'LF_WHEEL'), ('LF_HIP', 'LH_HIP'), ('LF_HIP', 'LH_THIGH'), ('LF_HIP', 'LH_WHEEL'),
    ('LF_HIP', 'RF_HIP'), ('LF_HIP', 'RF_SHANK'), ('LF_HIP', 'RF_THIGH'), ('LF_HIP', 'RF_WHEEL'),
    ('LF_HIP', 'RH_HIP'), ('LF_HIP', 'RH_SHANK'), ('LF_HIP', 'RH_THIGH'), ('LF_HIP', 'RH_WHEEL'),
    ('LF_SHANK', 'RF_HIP'), ('LF_SHANK', 'RH_HIP'), ('LF_THIGH', 'LF_WHEEL'), ('LF_THIGH', 'LH_HIP'),
    ('LF_THIGH', 'LH_THIGH'), ('LF_THIGH', 'RF_HIP'), ('LF_THIGH', 'RH_HIP'), ('LF_THIGH', 'RH_THIGH'),
    ('LF_WHEEL', 'LH_HIP'), ('LF_WHEEL', 'RF_HIP'), ('LF_WHEEL', 'RH_HIP'), ('LF_WHEEL', 'base'),
    ('LH_HIP', 'LH_WHEEL'), ('LH_HIP', 'RF_HIP'), ('LH_HIP', 'RF_SHANK'), ('LH_HIP', 'RF_THIGH'),
    ('LH_HIP', 'RF_WHEEL'), ('LH_HIP', 'RH_HIP'), ('LH_HIP', 'RH_SHANK'), ('LH_HIP', 'RH_THIGH'),
    ('LH_HIP', 'RH_WHEEL'), ('LH_SHANK', 'RF_HIP'), ('LH_SHANK', 'RH_HIP'), ('LH_THIGH', 'RF_HIP'),
    ('LH_THIGH', 'RF_THIGH'), ('LH_THIGH', 'RH_HIP'), ('LH_WHEEL', 'RF_HIP'), ('LH_WHEEL', 'RH_HIP'),
    ('LH_WHEEL', 'base'), ('RF_HIP', 'RF_WHEEL'), ('RF_HIP', 'RH_HIP'), ('RF_HIP', 'RH_THIGH'),
    ('RF_HIP', 'RH_WHEEL'), ('RF_THIGH', 'RF_WHEEL'), ('RF_THIGH', 'RH_HIP'), ('RF_THIGH', 'RH_THIGH'),
    ('RF_WHEEL', 'RH_HIP'), ('RF_WHEEL', 'base'), ('RH_HIP', 'RH_WHEEL'), ('RH_WHEEL', 'base'),
)
CAMERA = "head_camera"
CAMERA_SITE = "camera"
WHEEL_RADIUS = 0.1


def contact_sensor(body: str) -> str:
    """Name of the contact sensor that counts contacts of one robot body."""
    return f"contact_{body}"


def self_contact_sensor(body: str) -> str:
    """Name of the contact sensor that counts contacts of one robot body with the robot's own bodies."""
    return f"self_contact_{body}"


# The robot parts that `terminations.collision_parts` may name, and their bodies.
COLLISION_PARTS = {
    "base": (BASE_BODY,),
    **{part.lower(): tuple(f"{leg}_{part}" for leg in LEGS) for part in ("HIP", "THIGH", "SHANK")},
}


# Hooks for the pull door: an L-shaped bar on the outer face of each front wheel (fromto in the wheel frame,
# y mirrored for the right wheel). Radius, mass and segments in metres / kg.
HOOK_RADIUS = 0.012
HOOK_SEGMENTS = (((0.0, 0.035, 0.0), (0.0, 0.035, 0.15), 0.15), ((0.0, 0.035, 0.15), (-0.05, 0.035, 0.15), 0.05))


def hook_geoms(leg: str) -> tuple[str, ...]:
    """Geom names of one front wheel's hook."""
    return tuple(f"{leg}_hook_{i}" for i in range(len(HOOK_SEGMENTS)))


# Door scene.
DOOR_BODY = "door"
DOOR_HINGE = "door_hinge"
DOOR_HANDLE_BODY = "door_handle"
DOOR_HANDLE = "door_handle_joint"
DOOR_LATCH = "door_latch"
HANDLE_MARKER_SITE = "handle_marker"
DOOR_HALF_THICKNESS = 0.02  # m, door_panel's half size along x (door.xml)
LEVER_OFFSET = 0.01  # m, the lever's axis in front of the handle body's origin (door.xml)
LEVER_RADIUS = 0.014  # m (door.xml)

# Package scene.
PACKAGE_BODY = "package"
PACKAGE_FREE_JOINT = "package_free"
PACKAGE_SITE = "package_site"
PACKAGE_LEFT_SITE = "package_left"
PACKAGE_RIGHT_SITE = "package_right"
TABLE_BODY = "table"
TABLE_SITE = "table_site"
BIN_BODY = "bin"
BIN_SITE = "bin_site"
PACKAGE_TABLE_SENSOR = "package_table"
PACKAGE_WHEEL_SENSORS = tuple(f"package_{leg}_wheel" for leg in FRONT_LEGS)
ROBOT_TABLE_FORCE_SENSOR = "robot_table_force"
