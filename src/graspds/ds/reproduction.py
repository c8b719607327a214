"""Reproduction error: how well a fitted DS reproduces its demonstrations.

The DS is integrated from each demonstration's start and the rollout is compared
with the demonstration by DTW (:func:`graspds.metrics.dtw_distance`). SEDS uses it
to choose among restarts (:class:`graspds.ds.SEDS`, step 4: its objectives are
non-convex and restarts of similar training loss can reproduce the demonstrations
very differently), and :mod:`graspds.ds.seds_choose_k` to choose the number of
Gaussians among candidates.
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
        ``mean_i DTWD(rollout_i, demo_i)`` (unnormalised DTW sum, position units);
        ``inf`` when a rollout leaves the floating-point range.
    """
    dt = float(np.median(np.concatenate([np.diff(d.t) for d in demos])))
    duration = max(float(d.t[-1] - d.t[0]) for d in demos)
    lo, hi = demos.bounding_box()
    out = model.rollout_batch(demos.starts(), dt=dt, max_steps=max(1, int(np.ceil(horizon * duration / dt))),
                              tol=1e-3 * float(np.linalg.norm(hi - lo)), keep_paths=True)
    paths = [out.paths[: out.steps[i] + 1, i] for i in range(len(demos))]
    if not all(np.all(np.isfinite(p)) for p in paths):
        return float("inf")  # a rollout that overflows reproduces nothing
    return float(np.mean([metrics.dtw_distance(p, d.x) for p, d in zip(paths, demos)]))
