import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from graspds.constraints.motion_gp import (JITTER, fit_motion_gp, gp_cholesky, gp_inputs, gp_mean_into, gp_predict,
                                           pack_gp)


def _data(n=60, seed=0):
    rng = np.random.default_rng(seed)
    s = np.sort(rng.uniform(0, 1, n))
    X = np.column_stack([0.3 * s, 1.2 * s ** 2])
    Y = np.column_stack([0.3 * s * np.cos(s), 0.1 * s, 0 * s, 0.2 * s, -s, 0.5 * s ** 2])
    Y += 1e-3 * rng.normal(size=(n, 6))
    return X, Y


def _compiled_mean(gp, x):
    packed = pack_gp(gp)
    out = np.empty((len(x), 6))
    for i, (a, b) in enumerate(x):
        gp_mean_into(a, b, *packed, out[i])
    return out


def test_fixed_kernel_matches_sklearn_mean_and_std():
    X, Y = _data()
    gp = fit_motion_gp(X, Y, 1.0, 1.0, 1e-4)
    kernel = ConstantKernel(1.0, "fixed") * RBF(1.0, "fixed") + WhiteKernel(1e-4, "fixed")
    peer = GaussianProcessRegressor(kernel, alpha=JITTER, optimizer=None).fit(X, Y)
    xq = np.random.default_rng(3).uniform(0, 1.5, (40, 2))
    mean, std = peer.predict(xq, return_std=True)
    ours, our_std = gp_predict(gp, xq, gp_cholesky(gp))
    np.testing.assert_allclose(ours, mean, atol=1e-9)
    np.testing.assert_allclose(our_std, std, atol=1e-9)
    np.testing.assert_allclose(_compiled_mean(gp, xq), mean, atol=1e-9)
    assert gp.shared


def test_learned_kernels_match_sklearn_per_dof():
    X, Y = _data(40, seed=2)
    gp = fit_motion_gp(X, Y, 1.0, 1.0, 1e-4, learn=True, random_state=0)
    assert not gp.shared  # every DoF found its own length scale
    xq = np.random.default_rng(4).uniform(0, 1.0, (25, 2))
    ours, our_std = gp_predict(gp, xq, gp_cholesky(gp))
    for d in range(6):
        kernel = (ConstantKernel(gp.signal_variance[d], "fixed") * RBF(gp.length_scale[d], "fixed")
                  + WhiteKernel(gp.noise[d], "fixed"))
        peer = GaussianProcessRegressor(kernel, alpha=JITTER, optimizer=None).fit(X, Y[:, d])
        mean, std = peer.predict(xq, return_std=True)
        np.testing.assert_allclose(ours[:, d], mean, atol=1e-9)
        np.testing.assert_allclose(our_std[:, d], std, atol=1e-9)
    np.testing.assert_allclose(_compiled_mean(gp, xq), ours, atol=1e-9)


def test_inputs_are_distances_to_the_target():
    p = np.array([[3.0, 4.0, 0.0, 0.0, 0.0, 0.5]])
    np.testing.assert_allclose(gp_inputs(p), [[5.0, 0.5]])


def test_fitted_model_gp_matches_sklearn(model):
    gp = model.law_.gp
    kernel = ConstantKernel(1.0, "fixed") * RBF(1.0, "fixed") + WhiteKernel(model.noise, "fixed")
    peer = GaussianProcessRegressor(kernel, alpha=JITTER, optimizer=None).fit(gp.X, gp.Y)
    xq = gp.X[::7] + 0.003
    np.testing.assert_allclose(_compiled_mean(gp, xq), peer.predict(xq), atol=1e-9)
    assert len(gp.X) <= model.max_gp_points
    assert gp.X[-1] == pytest.approx([0.0, 0.0]) and np.all(gp.Y[-1] == 0)  # the anchor at the target
