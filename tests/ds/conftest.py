"""Shared fixtures for the mixture-based DS tests: small synthetic demonstrations."""

import numpy as np
import pytest

SPIRAL = np.array([[-1.0, -3.0], [3.0, -1.0]])


def spiral_demos(n_demos: int = 4, n_samples: int = 150, dt: float = 0.02, seed: int = 0,
                 attractor=(0.0, 0.0)):
    """Positions ``(N, 2)`` and velocities of a stable spiral ``xdot = SPIRAL (x - x*)``."""
    rng = np.random.default_rng(seed)
    xs = np.asarray(attractor, dtype=float)
    X, V = [], []
    for _ in range(n_demos):
        x = xs + rng.uniform(5.0, 8.0) * np.array([np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)])
        for _ in range(n_samples):
            v = SPIRAL @ (x - xs)
            X.append(x.copy())
            V.append(v)
            x = x + dt * v
    return np.asarray(X), np.asarray(V)


@pytest.fixture(scope="session")
def spiral():
    return spiral_demos()
