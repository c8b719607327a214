"""Global asymptotic stability of fitted SEDS models (the property SEDS guarantees)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.data import load_lasa, subsample
from graspds.ds import SEDS

SHAPES = ("Angle", "Leaf_2", "Sshape")


@pytest.fixture(scope="module")
def fitted():
    """Default SEDS (K by BIC) fitted on demos 1-4 of each shape, sub-sampled x2 (dsopt)."""
    models = {}
    for name in SHAPES:
        demos = subsample(load_lasa(name)[0:4], 2)
        models[name] = (demos, SEDS(random_state=0).fit(demos))
    return models


def _box(demos, scale=3.0):
    lo, hi = demos.positions().min(0), demos.positions().max(0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return centre - scale * half, centre + scale * half


@pytest.mark.slow
@pytest.mark.parametrize("name", SHAPES)
def test_random_starts_in_three_times_the_box_all_converge(fitted, name):
    demos, model = fitted[name]
    lo, hi = _box(demos)
    X0 = np.random.default_rng(0).uniform(lo, hi, size=(1000, 2))
    A, _ = model.local_linear_systems()
    for k in range(model.n_components_):
        assert np.linalg.eigvalsh(A[k] + A[k].T).max() < 0.0
    out = model.rollout_batch(X0, dt=0.01, max_steps=6000, tol=0.1, method="rk4")
    far = np.linalg.norm(out.x_final - model.attractor, axis=1)
    assert out.converged.all(), f"{(~out.converged).sum()} of 1000 starts did not converge (max dist {far.max():.3g} mm)"
    assert out.steps.max() < 6000


@pytest.mark.slow
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.01, 100.0))
def test_distance_to_the_attractor_decreases_everywhere(fitted, seed, scale):
    """``V(x) = |x - x*|^2`` is a Lyapunov function: ``(x - x*)^T f(x) < 0`` for ``x != x*``."""
    for demos, model in fitted.values():
        lo, hi = _box(demos, scale)
        X = np.random.default_rng(seed).uniform(lo, hi, size=(200, 2))
        e = X - model.attractor
        assert np.all(np.einsum("ni,ni->n", e, model.velocity(X)) < 0.0)
