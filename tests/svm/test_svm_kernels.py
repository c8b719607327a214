"""Kernel derivatives (Appendix A.2-A.3) against central finite differences, and the
compiled pair routine against the NumPy blocks."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.errors import ParameterError
from graspds.svm import PolynomialKernel, RBFKernel, make_kernel
from graspds.svm.jit_kernels import KERNEL_IDS, basis_pair

STEP = 1e-5


def _fd(fun, X, i, a):
    """Central difference of fun(X) with respect to X[i, a]."""
    Xp, Xm = X.copy(), X.copy()
    Xp[i, a] += STEP
    Xm[i, a] -= STEP
    return (fun(Xp) - fun(Xm)) / (2 * STEP)


kernels = st.one_of(
    st.builds(RBFKernel, gamma=st.floats(0.05, 3.0)),
    st.builds(
        PolynomialKernel,
        degree=st.integers(1, 5),
        gamma=st.floats(0.2, 1.5),
        coef0=st.floats(-1.0, 2.0),
    ),
)


@st.composite
def problems(draw):
    kern = draw(kernels)
    d = draw(st.integers(1, 3))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1.2, 1.2, size=(3, d))
    Z = rng.uniform(-1.2, 1.2, size=(2, d))
    V = rng.normal(size=(2, d))
    U = rng.normal(size=(3, d))
    return kern, X, Z, U, V


def _close(a, b, scale):
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6 * (1.0 + scale))


@settings(max_examples=60, deadline=None)
@given(problems())
def test_first_derivatives_match_finite_differences(p):
    kern, X, Z, _, _ = p
    gx, gz = kern.grad_x(X, Z), kern.grad_z(X, Z)
    scale = np.abs(kern(X, Z)).max()
    for i in range(X.shape[0]):
        for a in range(X.shape[1]):
            _close(gx[i, :, a], _fd(lambda Y: kern(Y, Z), X, i, a)[i], scale)
    for j in range(Z.shape[0]):
        for a in range(Z.shape[1]):
            _close(gz[:, j, a], _fd(lambda Y: kern(X, Y), Z, j, a)[:, j], scale)


@settings(max_examples=60, deadline=None)
@given(problems())
def test_second_derivative_blocks_match_finite_differences(p):
    kern, X, Z, _, V = p
    cross, hx = kern.cross(X, Z), kern.hess_x(X, Z)
    cdot, ghx = kern.cross_dot(X, Z, V), kern.grad_z_hess_x(X, Z, V)
    scale = max(np.abs(cross).max(), np.abs(hx).max(), np.abs(ghx).max(), 1.0)
    for i in range(X.shape[0]):
        for a in range(X.shape[1]):
            # d/dx_a of dk/dz_b  -> cross[..., a, b]
            _close(cross[i, :, a, :], _fd(lambda Y: kern.grad_z(Y, Z), X, i, a)[i], scale)
            _close(hx[i, :, a, :], _fd(lambda Y: kern.grad_x(Y, Z), X, i, a)[i], scale)
            _close(cdot[i, :, a], _fd(lambda Y: kern.grad_z_dir(Y, Z, V), X, i, a)[i], scale)
            _close(ghx[i, :, a, :], _fd(lambda Y: kern.cross_dot(Y, Z, V), X, i, a)[i], scale)


@settings(max_examples=40, deadline=None)
@given(problems())
def test_directional_blocks_are_contractions_of_the_full_blocks(p):
    kern, X, Z, U, V = p
    np.testing.assert_allclose(
        kern.grad_z_dir(X, Z, V), np.einsum("nmd,md->nm", kern.grad_z(X, Z), V), rtol=1e-10, atol=1e-12
    )
    np.testing.assert_allclose(
        kern.cross_dir(X, U, Z, V),
        np.einsum("na,nmab,mb->nm", U, kern.cross(X, Z), V),
        rtol=1e-10,
        atol=1e-12,
    )
    np.testing.assert_allclose(
        kern.cross_dot(X, Z, V), np.einsum("nmab,mb->nma", kern.cross(X, Z), V), rtol=1e-10, atol=1e-12
    )


def test_rbf_matches_appendix_a31_at_coincident_points():
    # [H_**] = 2 d e_i^T e_j (Appendix A.3.1): the mixed block at x = z is 2 gamma I.
    kern = RBFKernel(gamma=0.7)
    x = np.array([[0.3, -0.2, 0.5]])
    np.testing.assert_allclose(kern.cross(x, x)[0, 0], 2 * 0.7 * np.eye(3))


def test_polynomial_mixed_block_uses_the_derived_outer_product():
    # u^T d2k/dx dz v = p t^{p-1} u.v + p(p-1) t^{p-2} (u.z)(x.v) for gamma = coef0 = 1.
    kern = PolynomialKernel(degree=3, gamma=1.0, coef0=1.0)
    x, z = np.array([[1.0, 0.0]]), np.array([[0.0, 2.0]])
    u, v = np.array([[0.0, 1.0]]), np.array([[1.0, 0.0]])
    t = 1.0
    expected = 3 * t**2 * 0.0 + 6 * t * (u @ z.T) * (x @ v.T)
    np.testing.assert_allclose(kern.cross_dir(x, u, z, v), expected)
    assert expected.item() == 12.0


@settings(max_examples=30, deadline=None)
@given(problems())
def test_compiled_basis_pair_matches_numpy(p):
    kern, X, Z, U, V = p
    if isinstance(kern, RBFKernel):
        args = (KERNEL_IDS["rbf"], kern.gamma, 0.0, 1)
    else:
        args = (KERNEL_IDS["poly"], kern.gamma, kern.coef0, kern.degree)
    blocks = {
        (True, True): kern(X, Z),
        (True, False): kern.grad_z_dir(X, Z, V),
        (False, True): np.einsum("nmd,nd->nm", kern.grad_x(X, Z), U),
        (False, False): kern.cross_dir(X, U, Z, V),
    }
    for (va, vb), ref in blocks.items():
        got = np.array([[basis_pair(*args, X[i], U[i], va, Z[j], V[j], vb) for j in range(2)] for i in range(3)])
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"kernel": "linear", "gamma": 1.0, "degree": 3, "coef0": 1.0},
        {"kernel": "rbf", "gamma": 0.0, "degree": 3, "coef0": 1.0},
        {"kernel": "poly", "gamma": 1.0, "degree": 0, "coef0": 1.0},
        {"kernel": "poly", "gamma": 1.0, "degree": 2.5, "coef0": 1.0},
    ],
)
def test_make_kernel_rejects_bad_parameters(kwargs):
    with pytest.raises(ParameterError):
        make_kernel(**kwargs)


@pytest.mark.parametrize("kid, params", [("rbf", (0.6, 0.0, 1)), ("poly", (0.8, 0.5, 3))])
def test_compiled_gram_column_matches_pairs(kid, params):
    from graspds.svm.jit_kernels import fill_column

    rng = np.random.default_rng(0)
    P = rng.normal(size=(9, 3))
    U = rng.normal(size=(9, 3))
    isv = np.array([True, False] * 4 + [True])
    U[isv] = 0.0
    args = (KERNEL_IDS[kid], *params)
    for b in range(9):
        col = np.empty(9)
        fill_column(col, b, P, U, isv, *args)
        ref = [basis_pair(*args, P[c], U[c], isv[c], P[b], U[b], isv[b]) for c in range(9)]
        np.testing.assert_allclose(col, ref, rtol=1e-13, atol=1e-14)
