import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.constraints.centroid import (centroid_weights, karcher_mean, weighted_position_centroid,
                                          weighted_rotation_centroid, weighted_state_centroid)
from graspds.geometry import exp_so3, log_so3, rotation_distance


def test_position_centroid_is_eq5():
    pts = np.array([[0.0, 0, 0], [1.0, 0, 0], [0.0, 3.0, 0]])
    spread = np.sqrt((np.linalg.norm(pts[:, None] - pts[None], axis=2) ** 2).sum(axis=1))
    w = 1 / spread
    np.testing.assert_allclose(weighted_position_centroid(pts), w @ pts / w.sum(), rtol=1e-12)


def test_degenerate_weights_do_not_divide_by_zero():
    assert centroid_weights(np.zeros((1, 1))) is None
    assert centroid_weights(np.zeros((3, 3))) is None
    one = np.array([[0.1, 0.2, 0.3]])
    np.testing.assert_array_equal(weighted_position_centroid(one), one[0])
    same = np.repeat(one, 3, 0)
    np.testing.assert_allclose(weighted_position_centroid(same), one[0])
    R = exp_so3(np.array([[0.3, -0.2, 0.1]]))
    np.testing.assert_allclose(weighted_rotation_centroid(R), R[0], atol=1e-12)
    np.testing.assert_allclose(weighted_state_centroid(np.array([[1.0, 2, 3, 0.1, 0.2, 0.3]])),
                               [1.0, 2, 3, 0.1, 0.2, 0.3], atol=1e-12)


def test_rotation_centroid_is_right_across_the_pi_wrap():
    # rotations by pi -/+ 0.1 about x have rotation vectors near +pi x and -pi x; their
    # mean is the half turn, not the identity a vector average would give
    R = exp_so3(np.array([[np.pi - 0.1, 0, 0], [-(np.pi - 0.1), 0, 0]]))
    mean = weighted_rotation_centroid(R)
    assert rotation_distance(mean, exp_so3(np.array([np.pi, 0, 0]))) < 1e-9


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-0.5, 0.5)] * 3), min_size=2, max_size=6))
def test_karcher_mean_is_a_stationary_point(vectors):
    R = exp_so3(np.array(vectors) + [0.2, 0.0, 0.0])
    w = np.linspace(1.0, 2.0, len(R))
    w /= w.sum()
    mean = karcher_mean(R, w)
    np.testing.assert_allclose(w @ log_so3(mean.T @ R), 0.0, atol=1e-9)


def test_outlier_weighs_less():
    pts = np.array([[0.0, 0, 0], [0.01, 0, 0], [1.0, 0, 0]])
    assert weighted_position_centroid(pts)[0] < pts[:, 0].mean()
    assert weighted_position_centroid(pts)[0] == pytest.approx(
        (np.array([1 / np.sqrt(0.01**2 + 1), 1 / np.sqrt(0.01**2 + 0.99**2), 1 / np.sqrt(1 + 0.99**2)])
         @ pts[:, 0]) / (1 / np.sqrt(0.01**2 + 1) + 1 / np.sqrt(0.01**2 + 0.99**2) + 1 / np.sqrt(1 + 0.99**2)))
