"""rerun-sdk (0.41) recordings of a rollout: the scene's bodies as 3D primitives over time, the door angles,
task and intrinsic reward, and the camera's FOV cone with whether the observed point is in view.

Open a recording with the viewer that rerun-sdk installs: `rerun out.rrd`. Entity layout:
  world/bodies/<body>            Transform3D of each moving body (static ones logged once)
  world/bodies/<body>/<geom>     its geoms as Boxes3D / Ellipsoids3D / Capsules3D / Cylinders3D
  world/fov/cone, world/fov/target   the camera's FOV cone and the observed point (green: in view, red: not)
  metrics/<name>                 scalars over the `sim_time` timeline
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

TIMELINE = "sim_time"


def _xyzw(wxyz: np.ndarray) -> list[float]:
    return [float(wxyz[1]), float(wxyz[2]), float(wxyz[3]), float(wxyz[0])]


def _rotate(wxyz: np.ndarray, vec: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.asarray(vec, dtype=float), np.asarray(wxyz, dtype=float))
    return out


def geom_archetype(rr, model: mujoco.MjModel, geom: int):
    """The rerun archetype of one MuJoCo geom in its body's frame, or None for planes, meshes and others."""
    kind = mujoco.mjtGeom(int(model.geom_type[geom]))
    pos, quat, size = model.geom_pos[geom], model.geom_quat[geom], model.geom_size[geom]
    rgba = model.geom_rgba[geom]
    if int(model.geom_matid[geom]) >= 0:
        rgba = model.mat_rgba[int(model.geom_matid[geom])]
    color = [int(255 * c) for c in rgba]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return rr.Boxes3D(half_sizes=[size], centers=[pos], quaternions=[_xyzw(quat)], colors=[color],
                          fill_mode="solid")
    if kind in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
        radii = [size[0]] * 3 if kind == mujoco.mjtGeom.mjGEOM_SPHERE else size
        return rr.Ellipsoids3D(half_sizes=[radii], centers=[pos], quaternions=[_xyzw(quat)], colors=[color],
                               fill_mode="solid")
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        # rerun's capsule runs from its origin along +z; MuJoCo's is centred on the geom frame.
        start = pos + _rotate(quat, [0.0, 0.0, -size[1]])
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[start],
                             quaternions=[_xyzw(quat)], colors=[color])
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], centers=[pos], quaternions=[_xyzw(quat)],
                              colors=[color], fill_mode="solid")
    return None


def fov_cone_lines(apex: np.ndarray, axis: np.ndarray, up: np.ndarray, half_angle: float, length: float,
                   segments: int = 16) -> list[np.ndarray]:
    """Line strips drawing a cone: its rim and four generatrices."""
    axis = axis / np.linalg.norm(axis)
    side = np.cross(axis, up)
    side /= np.linalg.norm(side)
    up = np.cross(side, axis)
    radius = length * np.tan(half_angle)
    angles = np.linspace(0.0, 2 * np.pi, segments + 1)
    rim = apex + length * axis + radius * (np.cos(angles)[:, None] * side + np.sin(angles)[:, None] * up)
    spokes = [np.stack([apex, rim[i]]) for i in range(0, segments, segments // 4)]
    return [rim] + spokes


class RerunRecorder:
    """Writes a `.rrd` file of simulation `sim` of a batch.

    Args:
        path: the .rrd to write.
        model: the env's MjModel (names, geoms, which bodies move).
        app_id: the recording's application id, shown by the viewer.
    """

    def __init__(self, path: str | Path, model: mujoco.MjModel, app_id: str = "curiosity_rl"):
        import rerun as rr

        path = Path(path)
        if path.suffix.lower() != ".rrd":
            raise ValueError(f"rerun recording path must end in .rrd, got {path}")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.rr = rr
        self.path = path
        self.stream = rr.RecordingStream(app_id)
        self.stream.save(str(path))
        self.model = model
        # Every body's pose is logged every frame: static ones move between episodes (OOD bin placement).
        self.body_paths = {b: f"world/bodies/{model.body(b).name or f'body{b}'}" for b in range(1, model.nbody)}
        self.stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        self._log_geoms()

    def _log_geoms(self) -> None:
        m, rr = self.model, self.rr
        for geom in range(m.ngeom):
            body = int(m.geom_bodyid[geom])
            if body == 0 and m.geom_type[geom] == mujoco.mjtGeom.mjGEOM_PLANE:
                half = [float(m.geom_size[geom][0]), float(m.geom_size[geom][1]), 0.001]
                self.stream.log("world/floor", rr.Boxes3D(half_sizes=[half], colors=[[200, 200, 200]],
                                                          fill_mode="solid"), static=True)
                continue
            archetype = geom_archetype(rr, m, geom)
            if archetype is None:
                continue
            parent = "world" if body == 0 else self.body_paths[body]
            self.stream.log(f"{parent}/{m.geom(geom).name or f'geom{geom}'}", archetype, static=True)

    def log_step(self, time_s: float, xpos: np.ndarray, xquat: np.ndarray, scalars: dict[str, float],
                 fov: dict | None = None) -> None:
        """One frame.

        Args:
            time_s: simulated time of the episode.
            xpos, xquat: (nbody, 3) and (nbody, 4) world poses of the simulation's bodies.
            scalars: metric name -> value, logged under metrics/.
            fov: optional {"apex", "axis", "up", "half_angle", "target", "visible"} of the camera's view.
        """
        rr, stream = self.rr, self.stream
        stream.set_time(TIMELINE, duration=float(time_s))
        for b, path in self.body_paths.items():
            stream.log(path, rr.Transform3D(translation=xpos[b], quaternion=_xyzw(xquat[b])))
        for name, value in scalars.items():
            stream.log(f"metrics/{name}", rr.Scalars(float(value)))
        if fov is not None:
            visible = bool(fov["visible"])
            color = [40, 200, 60] if visible else [220, 50, 40]
            length = float(np.linalg.norm(np.asarray(fov["target"]) - fov["apex"])) or 1.0
            stream.log("world/fov/cone", rr.LineStrips3D(
                fov_cone_lines(fov["apex"], fov["axis"], fov["up"], fov["half_angle"], length),
                colors=[color], radii=[0.004]))
            stream.log("world/fov/target", rr.Points3D([fov["target"]], colors=[color], radii=[0.03]))
            stream.log("metrics/target_in_view", rr.Scalars(float(visible)))

    def log_event(self, time_s: float, text: str) -> None:
        self.stream.set_time(TIMELINE, duration=float(time_s))
        self.stream.log("events", self.rr.TextLog(text))

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()
