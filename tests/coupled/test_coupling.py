import numpy as np
import pytest

from graspds.coupled import check_coupling, euclidean_norm
from graspds.errors import ParameterError


def test_default_is_the_euclidean_norm():
    assert check_coupling(None, 3, 1.0) is euclidean_norm
    X = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(euclidean_norm(X), [5.0, 0.0])


@pytest.mark.parametrize("psi", [
    lambda X: (X ** 2).sum(axis=1),
    lambda X: np.abs(X).max(axis=1),
    lambda X: np.linalg.norm(X * [1.0, 2.0, 0.5], axis=1),
    lambda X: np.abs(X[:, 2]),
])
def test_distance_like_couplings_are_accepted(psi):
    assert check_coupling(psi, 3, 0.6) is psi


@pytest.mark.parametrize("psi, match", [
    (lambda X: np.linalg.norm(X, axis=1) + 0.1, r"Psi\(0\) = 0.1"),
    (lambda X: np.linalg.norm(X, axis=1) + 1e-8, r"Psi\(0\)"),
    (lambda X: np.sin(20.0 * np.linalg.norm(X, axis=1)), "not monotonic"),
    (lambda X: -np.linalg.norm(X, axis=1), "not monotonic"),
    (lambda X: X[:, 0], "not monotonic"),
    (lambda X: np.zeros(X.shape[0]), "zero at every"),
    (lambda X: np.linalg.norm(X), "shape"),
    (lambda X: np.linalg.norm(X, axis=1)[:, None], "shape"),
    (lambda X: np.full(X.shape[0], np.nan), "NaN"),
    (lambda X: X.missing, "failed"),
    ("norm", "callable"),
])
def test_violations_are_rejected(psi, match):
    with pytest.raises(ParameterError, match=match):
        check_coupling(psi, 3, 0.6)


def test_tiny_psi0_within_tolerance_is_accepted():
    psi = lambda X: np.linalg.norm(X, axis=1) + 1e-12  # noqa: E731
    assert check_coupling(psi, 2, 1.0) is psi
