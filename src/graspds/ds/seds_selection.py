"""Choosing among SEDS restarts by how well they reproduce the demonstrations.

The SEDS objectives are non-convex: restarts from different EM initialisations
reach local optima of similar training loss whose *reproductions* (trajectories
integrated from the demonstrations' starts) differ widely, and the reproduction
error on the training demonstrations predicts the one on new demonstrations far
better than the loss does (measured on LASA). :func:`reproduction_error` is that
criterion.
"""

from __future__ import annotations

import numpy as np

from .. import metrics
from ..data import DemoSet
from .base import DynamicalSystem


def reproduction_error(model: DynamicalSystem, demos: DemoSet, horizon: float = 3.0) -> float:
    """Mean DTW distance between each demonstration and the rollout from its start.

    Rollouts use explicit Euler with the demonstrations' median sampling period as
    step, for at most ``horizon`` times the longest demonstration's duration, and
    stop within ``1e-3`` of the bounding-box diagonal of the attractor.

    Parameters
    ----------
    model : DynamicalSystem
        A fitted model of the demonstrations' dimension.
    demos : DemoSet
        The demonstrations (positions in the model's units).
    horizon : float
        Rollout length as a multiple of the longest demonstration.

    Returns
    -------
    float
        ``mean_i DTWD(rollout_i, demo_i)`` (unnormalised DTW sum, position units).
    """
    dt = float(np.median(np.concatenate([np.diff(d.t) for d in demos])))
    duration = max(float(d.t[-1] - d.t[0]) for d in demos)
    lo, hi = demos.bounding_box()
    out = model.rollout_batch(demos.starts(), dt=dt, max_steps=max(1, int(np.ceil(horizon * duration / dt))),
                              tol=1e-3 * float(np.linalg.norm(hi - lo)), keep_paths=True)
    return float(np.mean([metrics.dtw_distance(out.paths[: out.steps[i] + 1, i], d.x)
                          for i, d in enumerate(demos)]))
