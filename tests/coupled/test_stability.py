"""Global asymptotic stability of the CDS (thesis Eq. (2.9), Appendix A.1)."""

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.errors import ConvergenceWarning

gains = st.floats(0.3, 5.0)


def _finger_box(demos, cds):
    f = demos.demos.channel("fingers") - cds.grasp_posture_
    lo, hi = f.min(axis=0), f.max(axis=0)
    return lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo)


def _converges(cds, s0, alpha, beta, horizon):
    cds.set_params(alpha=alpha, beta=beta)
    try:
        dt = min(0.02, 0.5 * cds.euler_dt_limit())
        tr = cds.reproduce(s0, dt=dt, max_steps=int(horizon / dt), tol=1e-4)
    finally:
        cds.set_params(alpha=1.0, beta=1.0)
    return tr.converged and np.linalg.norm(tr.x[-1]) < 1e-2


@settings(max_examples=30, deadline=None)
@given(x0=st.floats(-0.1, 0.45), u=st.floats(0.0, 1.0), alpha=gains, beta=gains)
def test_minimal_example_converges_from_random_states(cds1d, demos1d, x0, u, alpha, beta):
    lo, hi = _finger_box(demos1d, cds1d)
    s0 = np.array([x0, lo[0] + u * (hi[0] - lo[0])])
    assert _converges(cds1d, s0, alpha, beta, horizon=200.0)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), alpha=st.floats(0.7, 4.0), beta=st.floats(0.7, 4.0))
def test_full_model_converges_from_random_states(cds3d, demos3d, seed, alpha, beta):
    """Off the demonstrated finger subspace the slave SEDS contracts only at its
    stability margin, hence the long horizon."""
    rng = np.random.default_rng(seed)
    lo, hi = _finger_box(demos3d, cds3d)
    s0 = np.concatenate([demos3d[int(rng.integers(4))].x[0] * rng.uniform(0.2, 1.3) + rng.normal(size=3) * 0.05,
                         rng.uniform(-0.5, 0.5, 3), rng.uniform(lo, hi)])
    assert _converges(cds3d, s0, alpha, beta, horizon=400.0)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), alpha=st.floats(0.01, 50.0), beta=st.floats(0.01, 50.0))
def test_lyapunov_decrease_once_the_hand_has_arrived(cds3d, seed, alpha, beta):
    """Appendix A.1: with the hand at the target, E[f | Psi(0)] = 0 (Eq. 2.8) and the
    slaves follow alpha E[fdot | beta f], so |f|^2 and |o|^2 decrease for every alpha,
    beta > 0; and the master decreases |x|^2 everywhere."""
    rng = np.random.default_rng(seed)
    S = rng.normal(size=(50, cds3d.dim)) * rng.uniform(0.01, 2.0, size=(50, 1))
    cds3d.set_params(alpha=alpha, beta=beta)
    try:
        V = cds3d.velocity(S)
        assert np.all(np.einsum("ni,ni->n", S[:, :3], V[:, :3]) < 0)
        S[:, :3] = 0.0
        V = cds3d.velocity(S)
    finally:
        cds3d.set_params(alpha=1.0, beta=1.0)
    for part in (cds3d.orientation_slice, cds3d.finger_slice):
        assert np.all(np.einsum("ni,ni->n", S[:, part], V[:, part]) < 0)


def test_reproduce_warns_above_the_euler_limit(cds3d):
    s0 = np.concatenate([[0.2, 0.0, 0.1], np.zeros(3), np.full(6, -0.2)])
    cds3d.set_params(alpha=5.0, beta=5.0)
    try:
        limit = cds3d.euler_dt_limit()
        with warnings.catch_warnings():
            warnings.simplefilter("error", ConvergenceWarning)
            cds3d.reproduce(s0, dt=0.5 * limit, max_steps=10)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            cds3d.reproduce(s0, dt=1.5 * limit, max_steps=10)
    finally:
        cds3d.set_params(alpha=1.0, beta=1.0)
    assert any(issubclass(w.category, ConvergenceWarning) and "euler" in str(w.message).lower() for w in caught)
