"""Synthetic 2-D demonstrations for the planning problems of thesis Sec. 5.7.1.

The thesis recorded a mouse pointer; these generators draw the same kinds of paths in
the unit square, each demo a smooth curve sampled uniformly in time with velocities by
finite differences:

* ``"simple"``: gently curved paths from the left edge to a target on the right;
* ``"wavy"``: paths that oscillate twice across a corridor before the target (Fig. 5.6);
* ``"localmin"``: a U-turn (right along the top, down, back left along the bottom), so
  following the energy gradient from a start between the arms meets local minima;
* ``"goal_line"``: parallel paths ending along a vertical segment, a continuous goal
  region (Fig. 5.3);
* ``"corridors"``: paths from the left to a target on the right through one of two
  horizontal corridors at y = 1/3 and 2/3 (alternating demos) of a wall at x = 0.5
  (the planar-robot problem of Fig. 5.8; :data:`CORRIDOR_WALLS` are its boxes);
* ``"two_patches"``: paths from the left that end on one of two graspable patches of an
  object (:data:`PATCH_OBJECT`), the segments :data:`PATCHES` above its top face and
  below its bottom face, approached vertically; alternating demos go to the top and
  the bottom patch and end at evenly spaced points along it (two continuous goal
  regions, Figs. 5.13-5.14 in the plane).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from .demo import Demo
from .demoset import DemoSet

PLANNING_KINDS = ("simple", "wavy", "localmin", "goal_line", "corridors", "two_patches")
TARGETS = {"simple": (0.9, 0.5), "wavy": (0.9, 0.5), "localmin": (0.15, 0.25), "corridors": (0.9, 0.5)}
CORRIDOR_Y = (1.0 / 3.0, 2.0 / 3.0)
CORRIDOR_WALLS = (((0.45, 0.0), (0.55, 0.30)), ((0.45, 0.365), (0.55, 0.635)), ((0.45, 0.70), (0.55, 1.0)))
"""Boxes (lo, hi) of the wall of ``"corridors"``: gaps 0.065 wide around y = 1/3, 2/3."""
"""The point target of each kind (``goal_line`` has a goal segment instead)."""
GOAL_LINE = ((0.85, 0.3), (0.85, 0.7))
"""End points of the goal segment of ``"goal_line"``."""
PATCH_OBJECT = ((0.6, 0.38), (0.8, 0.62))
"""The box (lo, hi) of the object of ``"two_patches"``."""
PATCHES = {"top": ((0.64, 0.66), (0.76, 0.66)), "bottom": ((0.64, 0.34), (0.76, 0.34))}
"""End points of the two goal segments of ``"two_patches"``, 0.04 off the object's faces."""


def _smoothstep(u: np.ndarray) -> np.ndarray:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _patch_path(s: np.ndarray, offset: float, index: int, n_demos: int) -> np.ndarray:
    """Cubic Bezier from (0.1, 0.5 +- |offset|) over (or under) the object down (up) onto
    a patch; demo ``index`` goes to the top patch when even, ending at its share of it."""
    (x0, y_patch), (x1, _) = PATCHES["top" if index % 2 == 0 else "bottom"]
    side = 1.0 if index % 2 == 0 else -1.0
    per_side = max(1, (n_demos + 1 - index % 2) // 2)
    u = (index // 2 + 0.5) / per_side
    x_end = x0 + u * (x1 - x0)
    y_start = 0.5 + side * abs(offset)
    P = np.array([[0.1, y_start], [0.4, 0.5 + side * 0.35], [x_end, 0.5 + side * 0.35], [x_end, y_patch]])
    b = np.column_stack([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s**2 * (1 - s), s**3])
    return b @ P


def _path(kind: str, s: np.ndarray, offset: float, rng: np.random.Generator, index: int = 0,
          n_demos: int = 1) -> np.ndarray:
    """Positions (n, 2) at path parameter s in [0, 1] for one demo with lateral offset."""
    fade = (1.0 - s) ** 2
    if kind == "simple":
        bend = rng.uniform(0.05, 0.15) * np.sin(np.pi * s)
        return np.column_stack([0.1 + 0.8 * s, 0.5 + offset * fade + bend * np.sign(offset + 1e-9)])
    if kind == "wavy":
        return np.column_stack([0.1 + 0.8 * s, 0.5 + (0.2 + offset * 0.3) * np.sin(4 * np.pi * s) * (1 - s)
                                + offset * fade])
    if kind == "localmin":
        # U-turn: along the top (y ~ 0.8), a half circle on the right, back along the bottom.
        theta = np.pi * np.clip((s - 0.4) / 0.25, 0.0, 1.0)
        top = s < 0.4
        bottom = s > 0.65
        x = np.where(top, 0.15 + 0.55 * s / 0.4, 0.7 + 0.25 * np.sin(theta))
        x = np.where(bottom, 0.7 - 0.55 * (s - 0.65) / 0.35, x)
        y = np.where(top, 0.75, 0.5 + 0.25 * np.cos(theta))
        y = np.where(bottom, 0.25, y)
        return np.column_stack([x, y + 0.4 * offset * fade])
    if kind == "corridors":
        x = 0.1 + 0.8 * s
        yc = CORRIDOR_Y[index % 2] + rng.normal(0.0, 0.004)
        inside = _smoothstep((x - 0.1) / 0.25) * _smoothstep((0.9 - x) / 0.25)
        return np.column_stack([x, 0.5 + 0.3 * offset * (1 - inside) * (1 - s) + (yc - 0.5) * inside])
    if kind == "two_patches":
        return _patch_path(s, offset, index, n_demos)
    y_end = GOAL_LINE[0][1] + (offset + 0.2) / 0.4 * (GOAL_LINE[1][1] - GOAL_LINE[0][1])
    return np.column_stack([0.1 + 0.75 * s, y_end + 0.1 * np.sin(np.pi * s) * (1 - s)])


def synthetic_planning_demos(kind: str, n_demos: int = 4, n_samples: int = 60, duration: float = 2.0,
                             random_state: Any = None) -> DemoSet:
    """Demonstrations of one 2-D planning problem in the unit square.

    Parameters
    ----------
    kind : {"simple", "wavy", "localmin", "goal_line", "corridors", "two_patches"}
    n_demos : int, default 4
    n_samples : int, default 60
        Samples per demo (minimum-jerk timing along the path).
    duration : float, default 2.0
        Seconds per demo.
    random_state : None, int or numpy.random.Generator

    Returns
    -------
    DemoSet
        Positions (unit square), velocities in units/s; the attractor is the kind's
        target (for ``"goal_line"`` and ``"two_patches"`` the mean end point, with
        ``end_tol`` wide enough for the segments).
    """
    if kind not in PLANNING_KINDS:
        raise ParameterError(f"kind must be one of {PLANNING_KINDS}, got {kind!r}")
    if not (isinstance(n_demos, (int, np.integer)) and n_demos >= 1):
        raise ParameterError(f"n_demos must be a positive integer, got {n_demos!r}")
    if not (isinstance(n_samples, (int, np.integer)) and n_samples >= 10):
        raise ParameterError(f"n_samples must be an integer >= 10, got {n_samples!r}")
    rng = np.random.default_rng(random_state)
    t = np.linspace(0.0, duration, n_samples)
    tau = t / duration
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5  # minimum-jerk progress along the path
    offsets = np.linspace(-0.2, 0.2, n_demos) if n_demos > 1 else np.zeros(1)
    demos = []
    for k, off in enumerate(offsets):
        x = _path(kind, s, float(off) + rng.normal(0.0, 0.01), rng, k, n_demos)
        if kind in TARGETS:
            x = x + (np.asarray(TARGETS[kind]) - x[-1]) * tau[:, None]  # end exactly on target
        demos.append(Demo.from_positions(t, x))
    if kind in TARGETS:
        return DemoSet(demos, attractor=np.asarray(TARGETS[kind]), name=kind)
    return DemoSet(demos, name=kind, end_tol=0.5)
