"""The centreline of a bolt-lined channel (constraint paper, Fig. 4b) as a planar curve.

A :class:`SlotPath` is a polyline of (x, y) vertices (m, slot frame) parameterised by
arc length ``s`` in [0, length]. It answers the questions the slot's bolts, the jam
monitor and the scripted demonstrator ask: the point and unit tangent at ``s``, the
heading of a straight tool of length ``L`` whose front end is at ``s`` and whose back
end lies on the path (the chord direction, which is what a rigid tool in a narrow curved
channel is forced to), and the arc length of the nearest centreline point of a query
point. :func:`curved_channel_path` makes the straight-arc-straight channel of the
experiment scene.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

_HEADING_STEP = 0.001  # m, arc-length step of the chord-heading table


def curved_channel_path(entry_length: float = 0.1, radius: float = 0.2,
                        turn: float = np.deg2rad(50.0), exit_length: float = 0.06,
                        step: float = 0.005) -> tuple[tuple[float, float], ...]:
    """Vertices of a channel going straight along +y for ``entry_length`` (m), then
    turning towards +x on an arc of ``radius`` (m) through ``turn`` (rad), then
    straight for ``exit_length`` (m); starts at the origin, vertices about ``step`` m
    apart."""
    for key, value in {"entry_length": entry_length, "radius": radius, "turn": turn,
                       "exit_length": exit_length, "step": step}.items():
        if not value > 0:
            raise ParameterError(f"curved_channel_path: {key}={value!r} must be > 0")
    pts = [np.array([0.0, y]) for y in np.arange(0.0, entry_length, step)]
    centre = np.array([radius, entry_length])
    n_arc = max(2, int(np.ceil(radius * turn / step)))
    for a in np.linspace(0.0, turn, n_arc, endpoint=False):
        pts.append(centre + radius * np.array([-np.cos(a), np.sin(a)]))
    end = centre + radius * np.array([-np.cos(turn), np.sin(turn)])
    tangent = np.array([np.sin(turn), np.cos(turn)])
    n_exit = max(1, int(np.ceil(exit_length / step)))
    for u in np.linspace(0.0, exit_length, n_exit + 1):
        pts.append(end + u * tangent)
    return tuple((float(p[0]), float(p[1])) for p in pts)


class SlotPath:
    """A planar polyline parameterised by arc length.

    Parameters
    ----------
    vertices : array_like, shape (n, 2)
        Polyline vertices (m), ``n >= 2``, no repeated consecutive vertex.

    Attributes
    ----------
    vertices : ndarray (n, 2)
    cumulative : ndarray (n,)
        Arc length (m) at each vertex.
    length : float
        Total arc length (m).
    """

    def __init__(self, vertices) -> None:
        pts = np.asarray(vertices, float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2 or not np.all(np.isfinite(pts)):
            raise ParameterError(f"slot path must be a finite (n >= 2, 2) array of (x, y) "
                                 f"vertices, got shape {pts.shape}")
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg == 0):
            k = int(np.argmax(seg == 0))
            raise ParameterError(f"slot path has a repeated vertex {pts[k].tolist()} at {k}")
        self.vertices = pts
        self.cumulative = np.concatenate([[0.0], np.cumsum(seg)])
        self.length = float(self.cumulative[-1])
        self._unit = np.diff(pts, axis=0) / seg[:, None]
        self._headings: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    def point(self, s: float | np.ndarray) -> np.ndarray:
        """Point(s) (2,) or (m, 2) at arc length ``s`` (clipped to [0, length]); beyond
        the ends the path is extended along its end tangents."""
        s_arr = np.atleast_1d(np.asarray(s, float))
        k = np.clip(np.searchsorted(self.cumulative, s_arr, side="right") - 1, 0,
                    len(self._unit) - 1)
        out = self.vertices[k] + (s_arr - self.cumulative[k])[:, None] * self._unit[k]
        return out[0] if np.ndim(s) == 0 else out

    def tangent(self, s: float) -> np.ndarray:
        """Unit tangent (2,) of the segment holding arc length ``s``."""
        k = int(np.clip(np.searchsorted(self.cumulative, s, side="right") - 1, 0,
                        len(self._unit) - 1))
        return self._unit[k].copy()

    def chord_heading(self, s: float, tool_length: float) -> float:
        """Heading (rad, atan2 of the slot-frame direction) of a straight tool of
        ``tool_length`` (m) with its front end at ``s`` and its back end on the path at
        the arc length where the chord is ``tool_length`` long (before the entry the
        path continues straight along its entry tangent).

        Interpolated linearly in a table with 1 mm steps of ``s`` over
        [-1 m, length + 0.1 m] built on the first call for each ``tool_length`` (exact
        values, by bisection, outside it); the interpolation error is below 1e-4 rad for
        curvature radii above 5 cm.
        """
        table = self._headings.get(tool_length)
        if table is None:
            grid = np.arange(-1.0, self.length + 0.1, _HEADING_STEP)
            values = np.unwrap(self._chord_heading_exact(grid, tool_length))
            table = self._headings[tool_length] = (grid, values)
        grid, values = table
        if grid[0] <= s <= grid[-1]:
            return float(np.interp(s, grid, values))
        return self._chord_heading_exact(s, tool_length)

    def _chord_heading_exact(self, s, tool_length: float):
        """Exact chord heading(s) by bisection on the chord length; ``s`` scalar or (m,)."""
        if not tool_length > 0:
            raise ParameterError(f"tool_length={tool_length!r} must be > 0 m")
        s_arr = np.atleast_1d(np.asarray(s, float))
        front = self.point(s_arr)
        lo, hi = s_arr - 2.0 * tool_length, s_arr.copy()
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            longer = np.linalg.norm(front - self.point(mid), axis=1) > tool_length
            lo = np.where(longer, mid, lo)
            hi = np.where(longer, hi, mid)
        d = front - self.point(0.5 * (lo + hi))
        out = np.arctan2(d[:, 1], d[:, 0])
        return float(out[0]) if np.ndim(s) == 0 else out

    def project(self, p: np.ndarray) -> tuple[float, float]:
        """Arc length (m) of the centreline point nearest to ``p`` (2,) and the distance
        (m) to it."""
        a = self.vertices[:-1]
        u = np.clip(np.einsum("ij,ij->i", p - a, self._unit), 0.0,
                    np.diff(self.cumulative))
        d = np.linalg.norm(a + u[:, None] * self._unit - p, axis=1)
        k = int(np.argmin(d))
        return float(self.cumulative[k] + u[k]), float(d[k])

    def offset(self, distance: float, spacing: float) -> np.ndarray:
        """Points (m, 2) about ``spacing`` m apart (arc length of the centreline) on the
        curve offset by ``distance`` (m) to the left of the direction of travel."""
        n = max(2, int(np.floor(self.length / spacing)) + 1)
        s = np.linspace(0.0, self.length, n)
        pts = self.point(s)
        tangents = np.gradient(pts, s, axis=0)
        tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
        normals = np.stack([-tangents[:, 1], tangents[:, 0]], axis=1)
        return pts + distance * normals


__all__ = ["SlotPath", "curved_channel_path"]
