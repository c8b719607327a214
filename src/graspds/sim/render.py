"""Off-screen rendering of scenes: PNG snapshots and short GIF/MP4 clips.

Rendering uses MuJoCo's OpenGL renderer through ``MUJOCO_GL`` (``egl`` by default, set
by :mod:`graspds.sim` before MuJoCo is imported; ``osmesa`` where EGL is missing). Only
visual geoms are drawn: the robots' collision twins (group 0) and all sites are hidden.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ParameterError
from .scene import Scene


@dataclass(frozen=True)
class CameraView:
    """A free camera: it looks at ``lookat`` (3,) m from ``distance`` m, with
    ``azimuth`` and ``elevation`` in degrees (MuJoCo's convention)."""

    lookat: tuple[float, float, float]
    distance: float
    azimuth: float
    elevation: float


def _robot_points(scene: Scene) -> np.ndarray:
    """World positions (k, 3) of the robot's body origins (the arm's base and below)."""
    m, d = scene.model, scene.data
    base = m.body("base").id
    bodies = [b for b in range(m.nbody) if b == base or m.body_rootid[b] == m.body_rootid[base]]
    return d.xpos[bodies]


def hand_view(scene: Scene, elevation: float = -20.0) -> CameraView:
    """A close-up framing the hand and the current target object.

    It looks at the midpoint of the grasp frame and the target, across the fingers
    (along the grasp frame's y axis, horizontally), from the side away from the arm's
    base so that the arm stays behind the hand; the distance grows with the separation
    of hand and target so that both stay in view.
    """
    d = scene.data
    hand = d.site_xpos[scene.ee_site].copy()
    target = hand if scene.target is None else d.xpos[scene.handles[scene.target].body]
    lookat = 0.5 * (hand + target)
    across = d.site_xmat[scene.ee_site].reshape(3, 3)[:, 1].copy()
    across[2] = 0.0
    if np.linalg.norm(across) < 1e-6:  # fingers vertical: look along the finger plane
        across = d.site_xmat[scene.ee_site].reshape(3, 3)[:, 2].copy()
        across[2] = 0.0
    across /= np.linalg.norm(across)
    if across @ (lookat - d.xpos[scene.model.body("base").id]) < 0:
        across = -across
    distance = 0.35 + 1.6 * float(np.linalg.norm(hand - target))
    azimuth = float(np.degrees(np.arctan2(-across[1], -across[0])))
    return CameraView(tuple(lookat), distance, azimuth, elevation)


def default_view(scene: Scene, kind: str = "front") -> CameraView:
    """A view framing the whole robot and the objects it works on.

    ``kind`` is ``"front"`` (from the front-left, above the table), ``"side"``,
    ``"top"`` or ``"hand"`` (close-up of the hand and the target, :func:`hand_view`).
    """
    if kind == "hand":
        return hand_view(scene)
    d = scene.data
    pts = np.vstack([_robot_points(scene)] + [d.xpos[scene.handles[n].body][None]
                                              for n in scene.free_objects])
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    extent = float(np.max(pts.max(axis=0) - pts.min(axis=0)))
    distance = max(1.0, 1.3 * extent + 0.5)
    if kind == "front":
        return CameraView(tuple(centre), distance, 145.0, -22.0)
    if kind == "side":
        return CameraView(tuple(centre), distance, 90.0, -12.0)
    if kind == "top":
        return CameraView(tuple(centre), distance, 180.0, -80.0)
    raise ParameterError(f"view kind={kind!r} is unknown; choose front, side, top or hand")


class SceneRenderer:
    """Renders a scene's current data off-screen.

    Parameters
    ----------
    scene : Scene
    width, height : int
        Image size in pixels (at most 1280 x 960, the scene's off-screen buffer).
    """

    def __init__(self, scene: Scene, width: int = 640, height: int = 480) -> None:
        if not (0 < width <= 1280 and 0 < height <= 960):
            raise ParameterError(f"image size {width}x{height} must be within 1280x960")
        self.scene = scene
        try:
            self._renderer = mujoco.Renderer(scene.model, height, width)
        except Exception as exc:  # no GL platform: say which setting to change
            raise RuntimeError(
                "MuJoCo off-screen rendering failed; set MUJOCO_GL=egl (or osmesa) before "
                f"importing graspds.sim or mujoco ({exc})"
            ) from exc
        self._option = mujoco.MjvOption()
        self._option.geomgroup[0] = 0
        self._option.sitegroup[:] = 0
        self._camera = mujoco.MjvCamera()

    def render(self, view: CameraView | str = "front") -> np.ndarray:
        """The current scene as an RGB image (height, width, 3) uint8."""
        if isinstance(view, str):
            view = default_view(self.scene, view)
        cam = self._camera
        cam.lookat[:] = view.lookat
        cam.distance, cam.azimuth, cam.elevation = view.distance, view.azimuth, view.elevation
        self._renderer.update_scene(self.scene.data, cam, self._option)
        return self._renderer.render().copy()

    def close(self) -> None:
        """Free the OpenGL context."""
        self._renderer.close()

    def __enter__(self) -> SceneRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image (h, w, 3) uint8 to ``path`` (parents created)."""
    import imageio.v3 as iio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(path, image)
    return path


def save_clip(frames: Sequence[np.ndarray], path: str | Path, fps: float = 20.0) -> Path:
    """Write frames (each (h, w, 3) uint8) as a GIF or MP4 clip, chosen by the suffix."""
    import imageio.v2 as imageio

    if len(frames) == 0:
        raise ParameterError("save_clip: no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    if suffix == ".gif":
        imageio.mimsave(path, list(frames), duration=1000.0 / fps, loop=0)
    elif suffix == ".mp4":
        with imageio.get_writer(path, fps=fps, codec="libx264", quality=7,
                                macro_block_size=8) as writer:
            for frame in frames:
                writer.append_data(frame)
    else:
        raise ParameterError(f"clip path {path} must end in .gif or .mp4")
    return path
