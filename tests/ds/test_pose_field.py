"""RelativePoseField: the twist of a relative-state DS drives the pose to any target."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from graspds.ds import LinearDS
from graspds.ds.pose_field import RelativePoseField
from graspds.errors import ParameterError
from graspds.geometry import exp_so3, log_so3


def _integrate(field, r, R, r_tar, R_tar, dt=0.002, steps=500):
    xis = []
    for _ in range(steps):
        v, w = field.twist(r, R, r_tar, R_tar)
        r = r + dt * v
        R = exp_so3(dt * w) @ R
        xis.append(log_so3(R.T @ R_tar))
    return r, R, np.array(xis)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-1.2, 1.2), min_size=6, max_size=6),
       st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3))
def test_relative_state_follows_the_ds_exactly(p0, target_rot):
    """With f(p) = -p the relative rotation vector decays as exp(-t) along a fixed axis:
    the left-Jacobian inverse makes the pose follow the DS in its own coordinates."""
    field = RelativePoseField(LinearDS(A=-np.eye(6), x_star=np.zeros(6)), "pose")
    R_tar = exp_so3(np.array(target_rot))
    r_tar = np.array([0.4, 0.1, 0.3])
    xi0 = np.array(p0[3:])
    R0 = R_tar @ exp_so3(xi0).T  # so that log(R0^T R_tar) = xi0
    r0 = r_tar - np.array(p0[:3])
    r, R, xis = _integrate(field, r0, R0, r_tar, R_tar)
    t = 0.002 * np.arange(1, 501)
    np.testing.assert_allclose(xis, xi0 * np.exp(-t)[:, None], atol=2e-3)
    np.testing.assert_allclose(r_tar - r, np.array(p0[:3]) * np.exp(-1.0), atol=2e-3)


@pytest.mark.parametrize("layout, dim", [("position", 3), ("planar", 2)])
def test_position_layouts_reach_the_target_pose(layout, dim):
    field = RelativePoseField(LinearDS(A=-2 * np.eye(dim), x_star=np.zeros(dim)), layout,
                              rest_gain=2.0)
    R_tar = exp_so3(np.array([0.2, -0.4, 1.0]))
    r_tar = np.array([0.5, 0.0, 0.2])
    r, R, _ = _integrate(field, np.array([0.2, 0.3, 0.4]), np.eye(3), r_tar, R_tar, steps=4000)
    np.testing.assert_allclose(r, r_tar, atol=1e-4)
    assert np.linalg.norm(log_so3(R.T @ R_tar)) < 1e-4


def test_wrong_dimension_and_layout():
    with pytest.raises(ParameterError, match="'pose' needs a 6-D DS"):
        RelativePoseField(LinearDS(A=-np.eye(3), x_star=np.zeros(3)), "pose")
    with pytest.raises(ParameterError, match="layout='xyz'"):
        RelativePoseField(LinearDS(A=-np.eye(3), x_star=np.zeros(3)), "xyz")
