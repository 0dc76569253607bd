"""Offscreen rendering of one env of a batch: GL backend choice, a camera that follows the robot, a text
overlay, and an mp4 writer (imageio's own ffmpeg)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

GL_BACKENDS = ("egl", "osmesa")

_PROBE = ("import mujoco; m = mujoco.MjModel.from_xml_string("
          "'<mujoco><worldbody><geom size=\"1\"/></worldbody></mujoco>'); "
          "r = mujoco.Renderer(m, 16, 16); d = mujoco.MjData(m); mujoco.mj_forward(m, d); "
          "r.update_scene(d); r.render()")


class RenderError(RuntimeError):
    """No OpenGL backend renders offscreen on this machine."""


def _backend_works(backend: str) -> tuple[bool, str]:
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120)
    lines = proc.stderr.strip().splitlines()
    return proc.returncode == 0, (lines[-1] if lines else "")


def select_gl_backend() -> str:
    """Choose MuJoCo's offscreen GL backend before mujoco is imported: MUJOCO_GL if the user set it,
    else EGL, else OSMesa. Each candidate is tried in a subprocess (a failed GL init can abort Python).

    Raises:
        RenderError: naming every backend tried and its error, and how to install one.
    """
    if "mujoco" in sys.modules:  # too late to switch: mujoco chose its backend when it was imported
        return os.environ.get("MUJOCO_GL", "(chosen when mujoco was imported)")
    requested = os.environ.get("MUJOCO_GL")
    candidates = (requested,) if requested else GL_BACKENDS
    errors = []
    for backend in candidates:
        ok, err = _backend_works(backend)
        if ok:
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            return backend
        errors.append(f"MUJOCO_GL={backend}: {err or 'failed'}")
    hint = (f"MUJOCO_GL={requested} was requested; unset it to try {' and '.join(GL_BACKENDS)}" if requested
            else "install Mesa's EGL (apt install libegl1 libgl1-mesa-dri) or OSMesa (apt install libosmesa6)")
    raise RenderError("no offscreen OpenGL backend works: " + "; ".join(errors) + f". {hint}")


class SimView:
    """An MjModel/MjData copy of env `env_id` of a simulation (envs/sim), for drawing and recording.

    `update()` copies the per-simulation model fields (handle height, bin position) and the state, and
    recomputes the kinematics (a non-persistent batch hands over the state only).
    """

    def __init__(self, sim, env_id: int = 0):
        import mujoco

        self._mujoco = mujoco
        self.sim, self.env_id = sim, int(env_id)
        self.model, self.data = sim.env_model_and_data(self.env_id)

    def update(self) -> None:
        self.sim.env_model_and_data(self.env_id, self.model, self.data)
        self._mujoco.mj_forward(self.model, self.data)


class FollowCamera:
    """Renders a SimView from a camera tracking the robot's base.

    Args:
        view: the simulation to film; `render()` draws its current model and data (call view.update() first).
        body_id: the body to follow.
        width, height: frame size in pixels (at most the scene's offscreen buffer, 1280 x 720).
        distance, azimuth, elevation: the camera's placement around the body (m, degrees).
    """

    def __init__(self, view: SimView, body_id: int, width: int = 640, height: int = 480,
                 distance: float = 4.5, azimuth: float = 90.0, elevation: float = -65.0):
        import mujoco

        self.view = view
        self.model = view.model
        buffer = (self.model.vis.global_.offwidth, self.model.vis.global_.offheight)
        if width % 2 or height % 2 or width < 16 or height < 16:
            raise ValueError(f"frame size must be even and >= 16 pixels (H.264, yuv420p), got {width}x{height}")
        if width > buffer[0] or height > buffer[1]:
            raise ValueError(f"frame size {width}x{height} exceeds the scene's offscreen buffer "
                             f"{buffer[0]}x{buffer[1]}")
        try:
            self.renderer = mujoco.Renderer(self.model, height=height, width=width)
        except Exception as err:  # mujoco raises FatalError or a GL library's own error
            raise RenderError(f"offscreen rendering failed with MUJOCO_GL={os.environ.get('MUJOCO_GL', '(unset)')}: "
                              f"{err}. Set MUJOCO_GL to one of {', '.join(GL_BACKENDS)} before Python starts "
                              f"(play.py does this itself when mujoco is not yet imported)") from err
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = int(body_id)
        self.camera.distance, self.camera.azimuth, self.camera.elevation = distance, azimuth, elevation

    def render(self) -> np.ndarray:
        """(height, width, 3) uint8 frame of the view's current state."""
        self.renderer.update_scene(self.view.data, camera=self.camera)
        return self.renderer.render()

    def close(self) -> None:
        self.renderer.close()


def draw_overlay(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    """Frame with `lines` of text in a dark box at the top left."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    line_height = 14
    width = 8 + 7 * max((len(line) for line in lines), default=0)
    draw.rectangle((0, 0, width, 6 + line_height * len(lines)), fill=(20, 20, 20))
    for i, line in enumerate(lines):
        draw.text((5, 3 + i * line_height), line, fill=(240, 240, 240))
    return np.asarray(image)


class VideoWriter:
    """mp4 (H.264) writer; the file is complete once `close()` returns."""

    def __init__(self, path: str | Path, fps: float):
        import imageio.v2 as imageio

        path = Path(path)
        if path.suffix.lower() != ".mp4":
            raise ValueError(f"video path must end in .mp4, got {path}")
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.frames = 0
        # macro_block_size 1: keep the requested size (no resize to multiples of 16).
        self._writer = imageio.get_writer(str(path), fps=fps, codec="libx264", quality=7, macro_block_size=1,
                                          pixelformat="yuv420p")

    def append(self, frame: np.ndarray) -> None:
        self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        self._writer.close()
