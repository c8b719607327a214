"""k-means++ seeding (Arthur & Vassilvitskii, 2007) followed by Lloyd iterations.

Used to initialise EM in :class:`graspds.mixtures.GaussianMixture`.
"""

from __future__ import annotations

import numpy as np


def _sq_dists(X: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances ``(n, k)`` between samples and centres."""
    d2 = (X * X).sum(1)[:, None] - 2.0 * X @ centers.T + (centers * centers).sum(1)[None, :]
    return np.maximum(d2, 0.0)


def kmeans_plus_plus(X: np.ndarray, n_clusters: int, rng: np.random.Generator) -> np.ndarray:
    """Seed ``n_clusters`` centres by D^2 sampling.

    The first centre is a uniformly drawn sample; each next one is drawn with
    probability proportional to the squared distance to the nearest centre so far
    (a uniform draw when every sample coincides with a centre).

    Parameters
    ----------
    X : (n, D) ndarray
        Samples, ``n >= n_clusters``.
    n_clusters : int
        Number of centres.
    rng : numpy.random.Generator
        Source of randomness.

    Returns
    -------
    (n_clusters, D) ndarray
        Centres (copies of samples).
    """
    n = X.shape[0]
    idx = [int(rng.integers(n))]
    d2 = _sq_dists(X, X[idx])[:, 0]
    for _ in range(1, n_clusters):
        total = d2.sum()
        p = d2 / total if total > 0 else np.full(n, 1.0 / n)
        i = int(rng.choice(n, p=p))
        idx.append(i)
        d2 = np.minimum(d2, _sq_dists(X, X[i : i + 1])[:, 0])
    return X[idx].copy()


def kmeans_labels(X: np.ndarray, n_clusters: int, rng: np.random.Generator,
                  n_iter: int = 20) -> np.ndarray:
    """Cluster labels from k-means++ seeding and up to ``n_iter`` Lloyd iterations.

    A cluster that loses all its samples keeps its previous centre.

    Returns
    -------
    (n,) int ndarray
        Index of the nearest final centre of each sample.
    """
    centers = kmeans_plus_plus(X, n_clusters, rng)
    labels = _sq_dists(X, centers).argmin(1)
    for _ in range(n_iter):
        counts = np.bincount(labels, minlength=n_clusters)
        sums = np.zeros_like(centers)
        np.add.at(sums, labels, X)
        filled = counts > 0
        centers[filled] = sums[filled] / counts[filled, None]
        new = _sq_dists(X, centers).argmin(1)
        if np.array_equal(new, labels):
            break
        labels = new
    return labels
