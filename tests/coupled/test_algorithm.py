import numpy as np
import pytest

from graspds.coupled.algorithm import SUBSTEP_SHARE, replay_fingers, step_reference, substep_count, update_hand


def test_substep_count_keeps_each_substep_within_the_share_of_the_euler_limit():
    assert substep_count(0.01, 1.0) == 1 and isinstance(substep_count(0.01, 1.0), int)
    assert substep_count(0.01, 0.001) == 20
    assert substep_count(0.01, 1.0, at_least=4) == 4
    limits = np.array([1.0, 0.004, 0.0039, 1e-4])
    n = substep_count(0.01, limits)
    np.testing.assert_array_equal(n, [1, 5, 6, 200])
    assert n.dtype == np.int64
    assert np.all(0.01 / n <= SUBSTEP_SHARE * limits * (1 + 1e-12))
    assert np.all((n == 1) | (0.01 > SUBSTEP_SHARE * limits * (n - 1)))


@pytest.mark.parametrize("n", [1, 3])
def test_compiled_finger_replay_equals_the_numpy_reference_step(cds3d, n):
    """Each sub-step is one Algorithm 2.1 iteration with the hand at the given updated
    position: the reference step at dt = 0 there gives the slave rate."""
    rng = np.random.default_rng(2)
    T = 6
    X = rng.normal(size=(T, n, 3)) * 0.15
    h = rng.uniform(0.002, 0.02, size=T)
    f0 = rng.normal(size=6) * 0.2
    alpha, beta = np.array([0.5, 1.0, 3.0]), np.array([2.0, 1.0, 0.4])
    got = replay_fingers(cds3d, X, h, f0, alpha, beta)
    assert got.shape == (3, T + 1, 6)
    fingers = cds3d.finger_slice
    for r in range(3):
        f = f0.copy()
        want = [f.copy()]
        for k in range(T):
            for j in range(n):
                S = np.zeros((1, cds3d.dim))
                S[0, cds3d.hand_slice], S[0, fingers] = X[k, j], f
                f = f + h[k] * step_reference(cds3d, S, 0.0, alpha[r], beta[r])[0, fingers]
            want.append(f.copy())
        np.testing.assert_allclose(got[r], want, rtol=0, atol=1e-10)


def test_update_hand_is_the_euler_step_of_the_master_ds_through_the_filter(cds3d):
    X = np.random.default_rng(4).normal(size=(5, 3)) * 0.2
    V = cds3d.hand_ds_.velocity(X)
    np.testing.assert_array_equal(update_hand(cds3d, X, 0.02), X + 0.02 * V)
    halved = update_hand(cds3d, X, 0.02, lambda v, x: 0.5 * v)
    np.testing.assert_array_equal(halved, X + 0.02 * (0.5 * V))
