"""A synthetic cup (body plus handle) built as a triangle mesh, with area-uniform surface samples.

Stands in for the scanned cup of thesis Sec. 4.4.2 (implicit surface reconstruction):
surface points ``x_i`` with unit outward normals ``n_i`` are the training data for a
function with ``h(x_i) = 1`` and ``grad h(x_i) = n_i``.

Geometry (all lengths in the same arbitrary unit, z up):

* **body**: a thick-walled open cylinder, the solid of revolution of the profile
  ``(0, 0) -> (R, 0) -> (R, H) -> (R - w, H) -> (R - w, b) -> (0, b)`` about the z axis
  (outer radius ``R``, height ``H``, wall thickness ``w``, bottom thickness ``b``);
* **handle**: a half torus in the x-z plane on the +x side, centre line
  ``c(t) = (x0 + rho cos t, 0, H/2 + rho sin t)``, ``t in [-pi/2, pi/2]``, tube radius
  ``r_t``, with ``x0 = R - w/2`` so that both flat end caps (discs in the plane ``x = x0``)
  sit inside the body wall.

The two parts are separate closed meshes that overlap where the handle enters the wall.
:func:`sample_synthetic_cup` samples the *union's* surface: area-uniform points on all
triangles, minus the points that lie inside the other part (rejection keeps the
distribution area-uniform on what is left). Normals are the triangle normals, so every
sample lies exactly on a mesh triangle and its normal is that triangle's outward normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

BODY, HANDLE = 0, 1


@dataclass(frozen=True)
class SyntheticCup:
    """Cup geometry and its triangle mesh.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3)
        Vertex positions.
    faces : ndarray of int, shape (F, 3)
        Vertex indices per triangle, counter-clockwise seen from outside (so
        ``cross(v1 - v0, v2 - v0)`` points outward).
    part : ndarray of int, shape (F,)
        ``BODY`` (0) or ``HANDLE`` (1) for each triangle.
    radius, height, wall, bottom, handle_radius, tube_radius : float
        The shape parameters (see the module docstring).
    """

    vertices: np.ndarray
    faces: np.ndarray
    part: np.ndarray
    radius: float
    height: float
    wall: float
    bottom: float
    handle_radius: float
    tube_radius: float

    @property
    def handle_x0(self) -> float:
        """x of the handle's torus axis and of its end-cap planes (mid-wall)."""
        return self.radius - 0.5 * self.wall

    def face_normals(self) -> np.ndarray:
        """Unit outward normal of every triangle, shape (F, 3)."""
        v0, v1, v2 = (self.vertices[self.faces[:, k]] for k in range(3))
        n = np.cross(v1 - v0, v2 - v0)
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def face_areas(self) -> np.ndarray:
        """Area of every triangle, shape (F,)."""
        v0, v1, v2 = (self.vertices[self.faces[:, k]] for k in range(3))
        return 0.5 * np.linalg.norm(np.cross(v1 - v0, v2 - v0), axis=1)

    def inside_body(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie strictly inside the body solid (analytic), shape (n,) bool."""
        p = np.atleast_2d(points)
        r = np.hypot(p[:, 0], p[:, 1])
        z = p[:, 2]
        in_cylinder = (r < self.radius) & (z > 0.0) & (z < self.height)
        in_cavity = (r <= self.radius - self.wall) & (z >= self.bottom)
        return in_cylinder & ~in_cavity

    def inside_handle(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie strictly inside the handle solid (analytic), shape (n,) bool."""
        p = np.atleast_2d(points)
        dx = p[:, 0] - self.handle_x0
        dz = p[:, 2] - 0.5 * self.height
        q = np.hypot(dx, dz)
        return (dx > 0.0) & ((q - self.handle_radius) ** 2 + p[:, 1] ** 2 < self.tube_radius**2)

    def inside(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie strictly inside the cup solid (body or handle), shape (n,) bool."""
        return self.inside_body(points) | self.inside_handle(points)


def _revolve(profile: np.ndarray, n_around: int) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of the surface of revolution of an (r, z) polyline about the z axis.

    The polyline runs with the solid on its left-hand side in the (r, z) plane (so its
    right-hand normal is outward); points with ``r == 0`` are single apex vertices.
    Returns ``(vertices (V, 3), faces (F, 3))``.
    """
    phi = np.linspace(0.0, 2.0 * np.pi, n_around, endpoint=False)
    cos, sin = np.cos(phi), np.sin(phi)
    vertices: list[np.ndarray] = []
    rings: list[np.ndarray] = []
    for r, z in profile:
        start = sum(len(v) for v in vertices)
        if r == 0.0:
            vertices.append(np.array([[0.0, 0.0, z]]))
            rings.append(np.full(n_around, start))
        else:
            vertices.append(np.column_stack([r * cos, r * sin, np.full(n_around, z)]))
            rings.append(start + np.arange(n_around))
    faces = []
    nxt = np.roll(np.arange(n_around), -1)
    for a, b in zip(rings[:-1], rings[1:]):
        # Going along the profile from ring a to ring b with phi increasing: the quad
        # (a_j, a_j+1, b_j+1, b_j) is counter-clockwise seen from the outward side.
        quads = np.column_stack([a, a[nxt], b[nxt], b])
        tri = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
        keep = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
        faces.append(tri[keep])
    return np.concatenate(vertices), np.concatenate(faces)


def _handle(cup_x0: float, z_c: float, rho: float, r_t: float, n_along: int, n_around: int):
    """Triangles of the half-torus handle with its two flat end caps (closed surface)."""
    t = np.linspace(-0.5 * np.pi, 0.5 * np.pi, n_along)
    phi = np.linspace(0.0, 2.0 * np.pi, n_around, endpoint=False)
    # Centre line in the x-z plane, radial direction e(t) away from the torus axis, and
    # the binormal (0, 1, 0): a tube point is c + r_t (cos(phi) e + sin(phi) y).
    e = np.column_stack([np.cos(t), np.zeros_like(t), np.sin(t)])
    c = np.array([cup_x0, 0.0, z_c]) + rho * e
    y = np.array([0.0, 1.0, 0.0])
    ring = c[:, None, :] + r_t * (np.cos(phi)[None, :, None] * e[:, None, :]
                                  + np.sin(phi)[None, :, None] * y)
    vertices = ring.reshape(-1, 3)
    idx = np.arange(n_along * n_around).reshape(n_along, n_around)
    nxt = np.roll(np.arange(n_around), -1)
    faces = []
    for i in range(n_along - 1):
        a, b = idx[i], idx[i + 1]
        # d/dt x d/dphi points into the tube, so (a_j, a_j+1, b_j+1, b_j) faces outward.
        quads = np.column_stack([a, a[nxt], b[nxt], b])
        faces.append(np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))
    centres = len(vertices) + np.arange(2)
    vertices = np.vstack([vertices, c[[0, -1]]])
    first, last = idx[0], idx[-1]
    # Bottom cap (t = -pi/2) faces -x from the tube's side: its outward normal is -dc/dt.
    faces.append(np.column_stack([np.full(n_around, centres[0]), first[nxt], first]))
    faces.append(np.column_stack([np.full(n_around, centres[1]), last, last[nxt]]))
    return vertices, np.concatenate(faces)


def synthetic_cup(
    radius: float = 1.0,
    height: float = 2.0,
    wall: float = 0.25,
    bottom: float = 0.25,
    handle_radius: float = 0.6,
    tube_radius: float = 0.2,
    resolution: int = 96,
) -> SyntheticCup:
    """Build the cup mesh (body plus handle; see the module docstring).

    Parameters
    ----------
    radius, height, wall, bottom : float
        Body outer radius ``R``, height ``H``, wall and bottom thickness (``0 < wall <
        radius``, ``0 < bottom < height``).
    handle_radius, tube_radius : float
        Handle centre-line radius ``rho`` and tube radius ``r_t``; the end caps must fit
        in the wall: ``sqrt((R - w/2)^2 + r_t^2) < R`` and ``r_t < rho``, and the handle
        must fit the height: ``rho + r_t < H/2``.
    resolution : int
        Vertices around the body (the handle uses ``resolution // 3`` around its tube and
        ``resolution // 2`` along it); >= 12. Faceting error of the outer wall is
        ``R (1 - cos(pi / resolution))``.

    Returns
    -------
    SyntheticCup
    """
    if resolution < 12:
        raise ParameterError(f"resolution must be >= 12, got {resolution}")
    if not (0.0 < wall < radius and 0.0 < bottom < height):
        raise ParameterError(
            f"need 0 < wall < radius and 0 < bottom < height, got wall={wall}, "
            f"radius={radius}, bottom={bottom}, height={height}"
        )
    x0 = radius - 0.5 * wall
    if not (np.hypot(x0, tube_radius) < radius and 0.0 < tube_radius < handle_radius
            and handle_radius + tube_radius < 0.5 * height):
        raise ParameterError(
            "handle does not fit: need sqrt((radius - wall/2)^2 + tube_radius^2) < radius, "
            "0 < tube_radius < handle_radius and handle_radius + tube_radius < height/2 "
            f"(got radius={radius}, wall={wall}, handle_radius={handle_radius}, "
            f"tube_radius={tube_radius}, height={height}); use a thicker wall or thinner tube"
        )
    profile = np.array([
        [0.0, 0.0], [radius, 0.0], [radius, height], [radius - wall, height],
        [radius - wall, bottom], [0.0, bottom],
    ])
    # Subdivide the tall segments so triangles stay close to equilateral.
    fine = [profile[0]]
    for p, q in zip(profile[:-1], profile[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(q - p) / (2 * np.pi * radius / resolution))))
        fine.extend(p + (q - p) * s / steps for s in range(1, steps))
        fine.append(q)
    body_v, body_f = _revolve(np.array(fine), resolution)
    handle_v, handle_f = _handle(x0, 0.5 * height, handle_radius, tube_radius,
                                 max(8, resolution // 2), max(8, resolution // 3))
    vertices = np.vstack([body_v, handle_v])
    faces = np.vstack([body_f, handle_f + len(body_v)])
    part = np.concatenate([np.full(len(body_f), BODY), np.full(len(handle_f), HANDLE)])
    return SyntheticCup(vertices, faces.astype(np.int64), part, float(radius), float(height),
                        float(wall), float(bottom), float(handle_radius), float(tube_radius))


def sample_triangles(
    vertices: np.ndarray, faces: np.ndarray, n_points: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform random points on a triangle mesh.

    A triangle is drawn with probability proportional to its area, then a point
    uniformly inside it (``sqrt`` trick for barycentric coordinates).

    Returns
    -------
    points : ndarray, shape (n_points, 3)
    face_index : ndarray of int, shape (n_points,)
        Triangle each point lies on.
    """
    v0, v1, v2 = (vertices[faces[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(v1 - v0, v2 - v0), axis=1)
    face = rng.choice(len(faces), size=n_points, p=area / area.sum())
    s = np.sqrt(rng.random(n_points))
    u = rng.random(n_points)
    points = ((1.0 - s)[:, None] * v0[face] + (s * (1.0 - u))[:, None] * v1[face]
              + (s * u)[:, None] * v2[face])
    return points, face


def sample_synthetic_cup(
    n_points: int, cup: SyntheticCup | None = None, random_state=None
) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform points on the surface of the cup (body and handle united), with normals.

    Parameters
    ----------
    n_points : int
        Number of surface points (>= 1).
    cup : SyntheticCup, optional
        Geometry; :func:`synthetic_cup` defaults when omitted.
    random_state : int, numpy.random.Generator or None

    Returns
    -------
    points : ndarray, shape (n_points, 3)
        On the mesh triangles, never inside the other part.
    normals : ndarray, shape (n_points, 3)
        Unit outward normals (the normals of the triangles the points lie on).
    """
    if n_points < 1:
        raise ParameterError(f"n_points must be >= 1, got {n_points}")
    cup = synthetic_cup() if cup is None else cup
    rng = np.random.default_rng(random_state)
    normals_all = cup.face_normals()
    points, normals = [], []
    have = 0
    while have < n_points:
        batch = 2 * (n_points - have) + 16
        p, face = sample_triangles(cup.vertices, cup.faces, batch, rng)
        on_body = cup.part[face] == BODY
        hidden = np.where(on_body, cup.inside_handle(p), cup.inside_body(p))
        points.append(p[~hidden])
        normals.append(normals_all[face[~hidden]])
        have += int((~hidden).sum())
    return np.concatenate(points)[:n_points], np.concatenate(normals)[:n_points]
