import numpy as np

from graspds.mixtures.kmeans import kmeans_labels, kmeans_plus_plus


def _blobs(rng, n=100):
    centres = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    return np.vstack([rng.normal(size=(n, 2)) + c for c in centres]), np.repeat(np.arange(3), n)


def test_seeds_are_distinct_samples():
    rng = np.random.default_rng(0)
    X, _ = _blobs(rng)
    C = kmeans_plus_plus(X, 3, np.random.default_rng(3))
    assert C.shape == (3, 2)
    for c in C:
        assert np.any(np.all(X == c, axis=1))
    assert len({tuple(c) for c in C}) == 3


def test_labels_recover_separated_blobs():
    rng = np.random.default_rng(1)
    X, truth = _blobs(rng)
    labels = kmeans_labels(X, 3, np.random.default_rng(0))
    for k in range(3):  # each true blob maps onto exactly one cluster
        assert len(set(labels[truth == k])) == 1
    assert len(set(labels)) == 3


def test_identical_samples_do_not_break_seeding():
    X = np.ones((10, 2))
    labels = kmeans_labels(X, 3, np.random.default_rng(0))
    assert labels.shape == (10,)
