"""A planar rigid body among box obstacles: the 3-DoF toy robot of thesis Fig. 5.8.

Configuration q = (x, y, theta): the centre of a bar of length ``length`` and heading
theta. Task space: the centre (x, y). The bar collides when one of ``n_points`` points
evenly spaced along it lies inside a box inflated by ``width / 2`` (so the bar is a
capsule-like strip of that width). It implements the robot protocol the planners take
(``is_free``, ``motion_is_free``, ``lower``, ``upper``), the task map
(``position``, ``position_jacobian``), and a signed ``clearance`` that an
obstacle-avoidance controller may use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlanarBody:
    """Bar robot in the plane among axis-aligned boxes.

    Parameters
    ----------
    boxes : tuple of (lo (2,), hi (2,)) pairs
    length, width : float
        Bar size (space units).
    lower_xy, upper_xy : (2,) arrays
        Bounds of the centre; theta lies in [-pi, pi].
    resolution : float
        Largest step between checked configurations along a motion (position units;
        a heading change counts with ``length / 2`` per radian).
    n_points : int
        Points checked along the bar.
    """

    boxes: tuple
    length: float = 0.12
    width: float = 0.02
    lower_xy: tuple = (0.0, 0.0)
    upper_xy: tuple = (1.0, 1.0)
    resolution: float = 0.005
    n_points: int = 9

    @property
    def lower(self) -> np.ndarray:
        return np.array([*self.lower_xy, -np.pi])

    @property
    def upper(self) -> np.ndarray:
        return np.array([*self.upper_xy, np.pi])

    def _points(self, Q: np.ndarray) -> np.ndarray:
        """Points along the bars of configurations Q (n, 3) -> (n, n_points, 2)."""
        s = np.linspace(-0.5, 0.5, self.n_points) * self.length
        axis = np.stack([np.cos(Q[:, 2]), np.sin(Q[:, 2])], axis=1)
        return Q[:, None, :2] + s[None, :, None] * axis[:, None, :]

    def _free(self, Q: np.ndarray) -> np.ndarray:
        P = self._points(Q)
        ok = np.all((P >= np.asarray(self.lower_xy)) & (P <= np.asarray(self.upper_xy)), axis=(1, 2))
        r = 0.5 * self.width
        for lo, hi in self.boxes:
            inside = np.all((P > np.asarray(lo) - r) & (P < np.asarray(hi) + r), axis=2)
            ok &= ~inside.any(axis=1)
        return ok

    def is_free(self, q: np.ndarray) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(-np.pi <= q[2] <= np.pi) and bool(self._free(q[None, :])[0])

    def motion_is_free(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        d = np.abs(np.asarray(q1) - np.asarray(q0))
        span = max(float(np.hypot(d[0], d[1])), 0.5 * self.length * float(d[2]))
        n = max(1, int(np.ceil(span / self.resolution)))
        s = (np.arange(1, n + 1) / n)[:, None]
        Q = q0 + s * (q1 - q0)
        return bool(np.all(np.abs(Q[:, 2]) <= np.pi)) and bool(np.all(self._free(Q)))

    def clearance(self, q: np.ndarray) -> float:
        """Signed distance (space units) from the bar's points to the nearest inflated box:
        positive outside every box, minus the depth of the deepest point inside one
        (bounds and heading limits not included; inf without boxes)."""
        P = self._points(np.asarray(q, dtype=float)[None, :])[0]
        r = 0.5 * self.width
        best = np.inf
        for lo, hi in self.boxes:
            lo, hi = np.asarray(lo) - r, np.asarray(hi) + r
            outside = np.linalg.norm(np.maximum(np.maximum(lo - P, P - hi), 0.0), axis=1)
            depth = np.minimum(P - lo, hi - P).min(axis=1)
            best = min(best, float(np.where(outside > 0, outside, -np.maximum(depth, 0.0)).min()))
        return best

    def position(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q[:2], dtype=float)

    def position_jacobian(self, q: np.ndarray) -> np.ndarray:
        return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
