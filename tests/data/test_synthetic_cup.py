"""Tests for the synthetic cup mesh and its area-uniform surface sampler."""

import numpy as np
import pytest

from graspds.data.synthetic_cup import (
    BODY,
    HANDLE,
    sample_synthetic_cup,
    sample_triangles,
    synthetic_cup,
)
from graspds.errors import ParameterError


@pytest.fixture(scope="module")
def cup():
    return synthetic_cup(resolution=24)


def winding_number(vertices, faces, points):
    """Generalised winding number of a closed triangle mesh (Van Oosterom-Strackee)."""
    total = np.zeros(len(points))
    for chunk in np.array_split(np.arange(len(faces)), max(1, len(faces) // 500)):
        a, b, c = (vertices[faces[chunk, k]][None] - points[:, None] for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
        num = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc
               + np.einsum("ijk,ijk->ij", a, c) * lb + np.einsum("ijk,ijk->ij", b, c) * la)
        total += 2.0 * np.arctan2(num, den).sum(axis=1)
    return total / (4.0 * np.pi)


def test_mesh_is_closed_and_outward(cup):
    w = winding_number(cup.vertices, cup.faces, np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 0.05],
                                                          [cup.handle_x0 + cup.handle_radius,
                                                           0.0, 0.5 * cup.height]]))
    # outside, inside the bottom, inside the handle tube
    np.testing.assert_allclose(w, [0.0, 1.0, 1.0], atol=1e-9)
    assert np.all(cup.face_areas() > 0)


def test_analytic_inside_matches_mesh(cup):
    rng = np.random.default_rng(0)
    p = rng.uniform([-1.2, -1.2, -0.2], [1.9, 1.2, 2.2], size=(1500, 3))
    w = winding_number(cup.vertices, cup.faces, p)
    # Mesh facets cut chords of the analytic circles: ignore points within the faceting band.
    r = np.hypot(p[:, 0], p[:, 1])
    far = (np.abs(r - cup.radius) > 0.02) & (np.abs(r - cup.radius + cup.wall) > 0.02)
    far &= np.abs(np.hypot(p[:, 0] - cup.handle_x0, p[:, 2] - 1.0) - cup.handle_radius) > 0.25
    assert far.sum() > 800
    np.testing.assert_array_equal(cup.inside(p)[far], (w > 0.5)[far])


def test_samples_lie_on_mesh_triangles(cup):
    p, _ = sample_synthetic_cup(200, cup=cup, random_state=1)
    v0, v1, v2 = (cup.vertices[cup.faces[:, k]] for k in range(3))
    e1, e2 = v1 - v0, v2 - v0
    n = np.cross(e1, e2)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    rel = p[:, None, :] - v0[None]
    dist = np.abs(np.einsum("ijk,jk->ij", rel, n))
    # barycentric coordinates of the projection onto each triangle's plane
    d11, d12, d22 = (np.einsum("ij,ij->i", a, b) for a, b in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("ijk,jk->ij", rel, e1), np.einsum("ijk,jk->ij", rel, e2)
    den = d11 * d22 - d12**2
    u = (d22 * r1 - d12 * r2) / den
    v = (d11 * r2 - d12 * r1) / den
    inside = (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (dist < 1e-9)
    assert inside.any(axis=1).all()


def test_normals_unit_and_outward(cup):
    p, n = sample_synthetic_cup(400, cup=cup, random_state=2)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    delta = 1e-3
    w_in = winding_number(cup.vertices, cup.faces, p - delta * n)
    w_out = winding_number(cup.vertices, cup.faces, p + delta * n)
    # Only points within delta of the seam where the handle enters the wall may disagree.
    assert np.mean(w_in > 0.5) > 0.99
    assert np.mean(w_out < 0.5) > 0.99


def test_no_sample_hidden_inside_the_other_part(cup):
    p, n = sample_synthetic_cup(1000, cup=cup, random_state=3)
    # A point of one part hidden inside the other would have p + delta n inside the union.
    w_out = winding_number(cup.vertices, cup.faces, p + 0.02 * n)
    assert np.all(w_out < 0.5)
    assert np.any(p[:, 0] > cup.radius + 0.1)  # some points are on the handle
    unfiltered = cup.vertices[cup.faces].mean(axis=1)
    hidden = cup.inside_body(unfiltered[cup.part == HANDLE])
    assert hidden.any()  # the rejection step had something to reject


def test_sample_triangles_area_uniform():
    rng = np.random.default_rng(4)
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [3, 0, 0], [3, 3, 0.0]])
    faces = np.array([[0, 1, 2], [1, 3, 4]])  # areas 0.5 and 3.0
    n = 20000
    p, face = sample_triangles(vertices, faces, n, rng)
    share = 0.5 / 3.5
    count = np.sum(face == 0)
    assert abs(count - n * share) < 4 * np.sqrt(n * share * (1 - share))
    # Uniform inside the unit right triangle: P(x + y < t) = t^2.
    q = p[face == 0]
    s = q[:, 0] + q[:, 1]
    for t in (0.3, 0.6, 0.9):
        frac = np.mean(s < t)
        assert abs(frac - t**2) < 4 * np.sqrt(t**2 * (1 - t**2) / len(q))


def test_cup_samples_area_uniform_between_regions(cup):
    p, _ = sample_synthetic_cup(20000, cup=cup, random_state=5)
    v = cup.vertices[cup.faces]
    area = cup.face_areas()
    r_v = np.hypot(v[..., 0], v[..., 1])
    # Region A: outer wall, half x < 0 (far from the handle); region B: the cavity floor.
    wall_faces = (cup.part == BODY) & np.all(np.abs(r_v - cup.radius) < 1e-9, axis=1) & np.all(
        v[..., 0] < 1e-9, axis=1)
    floor_faces = (cup.part == BODY) & np.all(np.abs(v[..., 2] - cup.bottom) < 1e-12, axis=1)
    r_p = np.hypot(p[:, 0], p[:, 1])
    in_a = (r_p > cup.radius * np.cos(np.pi / 24) - 1e-9) & (p[:, 0] < 1e-9) & (
        p[:, 2] > 1e-9) & (p[:, 2] < cup.height - 1e-9)
    in_b = np.abs(p[:, 2] - cup.bottom) < 1e-12
    share = area[wall_faces].sum() / (area[wall_faces].sum() + area[floor_faces].sum())
    n = in_a.sum() + in_b.sum()
    assert abs(in_a.sum() - n * share) < 4 * np.sqrt(n * share * (1 - share))
    assert np.any(cup.part == HANDLE)


def test_bad_parameters_raise():
    with pytest.raises(ParameterError, match="handle does not fit"):
        synthetic_cup(wall=0.02, tube_radius=0.3)
    with pytest.raises(ParameterError, match="resolution"):
        synthetic_cup(resolution=4)
    with pytest.raises(ParameterError, match="n_points"):
        sample_synthetic_cup(0)


def test_reproducible():
    a = sample_synthetic_cup(50, random_state=7)
    b = sample_synthetic_cup(50, random_state=7)
    np.testing.assert_array_equal(a[0], b[0])
