"""Experiment 3: grasp points on 3-D objects (thesis Figs. 3.9, 3.11) and the query cost.

* ``pitcher``: the three grasp sites of :class:`graspds.sim.Pitcher` (body from -x,
  handle from +x, rim from above), 5 approaches x 15 points = 75 points per class;
* ``glass``: a champagne-glass-like object with two grasp points (the stem from the
  side, the bowl's rim from above), same sampling.

Demonstrations are closed-form funnel approaches in the object frame
(:func:`graspds.data.synthetic_multi_attractor.synthetic_grasp_approaches`); each class
gets a SEDS base DS. The kernel width is chosen as in experiment 2 (CV modulation
error <= 5 %, largest mean r_ROA). The single-state query of the pitcher's full
modulated field (``step``: h_m of every class, the active gradient, SEDS, Eqs. 3.1-3.2)
is timed against the same field evaluated by the NumPy reference
(``_velocity_batch`` on one state): ``query_us_p50_3d_vs_numpy``; the world-frame query
through an object pose (:func:`graspds.multi.world_velocity`) against the same NumPy
reference: ``query_us_p50_3d_object_pose_vs_numpy``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...data.synthetic_multi_attractor import synthetic_grasp_approaches
from ...ds import SEDS
from ...multi import MultiAttractorDS, boundary_crossings, region_of_attraction, world_velocity
from ...multi.roa import grid_values
from ..timing import per_call_us
from .plots import plot_object_3d
from .selection import choose, sigma_of

GAMMAS = [25.0, 100.0, 400.0]
"""RBF gamma candidates in 1/m^2 (sigma 3.5-14 cm, the size of the objects), set before any run."""
MAX_ERROR_PCT = 5.0
ROA = dict(n_levels=5, resolution=28, max_points=24, dt=0.02, max_steps=1000, tol=1e-2)
FLOW = dict(dt=0.02, max_steps=1000, tol=1e-2)
GLASS = {"stem": ((0.0, 0.0, 0.07), (-1.0, 0.0, 0.0)), "bowl rim": ((0.0, 0.0, 0.20), (0.3, 0.0, 1.0))}


def _pitcher_sites() -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    from ...sim import Pitcher

    sites = Pitcher(name="pitcher", position=(0.0, 0.0, 0.0)).grasp_sites()
    approach = {"body": (-1.0, 0.0, 0.0), "handle": (1.0, 0.0, 0.0), "rim": (0.0, 0.0, 1.0)}
    return {k: (sites[k], approach[k]) for k in ("handle", "body", "rim")}


def _problem(name: str, sites: dict, rng: np.random.Generator, plots: Path | None
             ) -> tuple[list[dict[str, Any]], dict[str, Any], MultiAttractorDS]:
    P = np.array([p for p, _ in sites.values()])
    N = np.array([n for _, n in sites.values()])
    sets, _ = synthetic_grasp_approaches(P, N, n_trajectories=5, points_per_trajectory=15,
                                         random_state=int(rng.integers(2**31)))
    bases = [SEDS(n_init=1, random_state=int(rng.integers(2**31))).fit(s) for s in sets]
    X = np.concatenate([s.positions() for s in sets])
    lo, hi = X.min(axis=0) - 0.05, X.max(axis=0) + 0.05
    choice, rows = choose(name, MultiAttractorDS(base_ds=bases), sets, GAMMAS, lo, hi, ROA, rng, "base",
                          MAX_ERROR_PCT)
    gamma = choice.gamma
    cv = choice.cv[list(choice.gammas).index(gamma)]
    asvm = MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets)
    roa = [region_of_attraction(asvm, m, lo, hi, **ROA) for m in range(len(sets))]
    starts = lo + rng.uniform(size=(200, 3)) * (hi - lo)
    cross = boundary_crossings(asvm, starts, **FLOW)
    for m, site in enumerate(sites):
        rows.append({"experiment": name, "kind": "class", "class": m, "site": site, "n_points": sets[m].n_samples,
                     "n_sv": int(asvm.n_support_[m]), "cv_error_pct_modulation": float(cv.test_mean[m]),
                     "r_roa": roa[m].r_roa, "n_spurious_ends": roa[m].n_spurious})
    summary = {f"gamma_{name}": gamma, f"sigma_{name}_m": float(sigma_of(gamma)),
               f"n_sv_{name}": int(asvm.n_support_.sum()), f"cv_error_pct_{name}_modulation": float(cv.test_mean.mean()),
               f"r_roa_mean_{name}": float(np.mean([r.r_roa for r in roa])),
               f"crossing_rate_asvm_{name}": cross.rate, f"converged_rate_asvm_{name}": float(cross.converged.mean())}
    if plots is not None:
        surfaces = []
        for m in range(len(sets)):
            _, values = grid_values(asvm, m, lo, hi, 40)
            surfaces.append(_surface(values, lo, hi))
        flows_from = starts[:40]
        flows = [asvm.rollout(x, dt=0.02, max_steps=800, tol=1e-2).x for x in flows_from]
        plot_object_3d(plots / f"multi_{name}_3d.png",
                       f"{name}: {len(sets)} grasp points, {asvm.n_support_.sum()} SVs, sigma = "
                       f"{100 * sigma_of(gamma):.1f} cm (thesis Figs. 3.9 / 3.11)",
                       surfaces, sets, flows, np.asarray(asvm.region(flows_from)), asvm.attractors_, lo, hi)
    return rows, summary, asvm


def _surface(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from skimage.measure import marching_cubes

    if not values.min() < 0.0 < values.max():
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    verts, faces, _, _ = marching_cubes(values, 0.0, spacing=tuple((hi - lo) / (np.array(values.shape) - 1)))
    return lo + verts, faces


def run(rng: np.random.Generator, plots: Path | None) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    rows, summary, pitcher = _problem("pitcher", _pitcher_sites(), rng, plots)
    more_rows, more, _ = _problem("glass", GLASS, rng, plots)
    rows += more_rows
    summary.update(more)
    x = np.ascontiguousarray(pitcher.attractors_[0] + np.array([0.12, 0.05, 0.04]))
    fast = per_call_us(lambda: pitcher.step(x, 0.001), calls=5000)
    x2 = x[None, :]
    numpy_ref = per_call_us(lambda: pitcher._velocity_batch(x2), calls=300)
    R = np.eye(3)
    p = np.array([0.4, 0.1, 0.3])
    pose = per_call_us(lambda: world_velocity(pitcher, x + p, p, R), calls=2000)
    summary.update({"query_us_p50_3d": fast, "query_us_p50_3d_numpy": numpy_ref,
                    "query_us_p50_3d_vs_numpy": fast / numpy_ref, "query_us_p50_3d_object_pose": pose,
                    "query_us_p50_3d_object_pose_vs_numpy": pose / numpy_ref,
                    "query_n_sv_3d": int(pitcher.n_support_.sum()),
                    "query_base_components_3d": [int(b.n_components_) for b in pitcher.base_ds_]})
    return rows, summary
