"""Application 2 of the gsvm bench: implicit surface of a cup from points and normals (Sec. 4.4.2).

Thesis setup: ``h(x_i) = 1`` at 300 surface points and ``grad h(x_i) = n_i`` (unit
normals), i.e. 300 value-equality and 300 x 3 gradient-equality constraints; errors
(value, gradient) with and without normals. Our choices, where the text is silent:

* The cup is :func:`graspds.data.synthetic_cup.synthetic_cup` (radius 1, height 2,
  wall and bottom 0.25, handle on +x); training and held-out test points are independent
  area-uniform draws of the same generator.
* Bias fixed, ``b = 2`` (``fit_bias=False``). With a learned bias the values-only
  problem is solved exactly by the constant ``h = 1`` (``w = 0``), which says nothing
  about the surface; and with ``b <= 1`` the level set ``h = 1`` grows a second, outer
  shell where ``h`` falls back to ``b`` away from the data. ``b = 2 > 1`` keeps
  ``h > 1`` everywhere off the object, so the 1-level set is the surface itself.
* rbf width ``sigma = 0.25`` (about the spacing of 300 points on this cup's ~30 square
  units), tubes ``epsilon = 0.01`` on values and ``0.1`` on gradient components (the
  wider gradient tube makes the gradient multipliers sparse, cf. the thesis' 374 of
  900), ``C = 100`` on both.
* Errors on held-out surface points: value RMSE ``sqrt(mean (h - 1)^2)`` and gradient
  RMSE ``sqrt(mean |grad h - n|^2)``.
* Quick mode: 150 training points, 300 test points, a 36^3 grid (full: 300, 2,000, 72^3).
* The figure is the marching-cubes mesh (``skimage.measure.marching_cubes``) of ``h``
  at level 1 on a regular grid over the cup's bounding box plus a margin.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...data.synthetic_cup import sample_synthetic_cup, synthetic_cup
from ...errors import MissingExtraError
from ...svm import GradientEquality, GradientSVM, ValueEquality

try:
    from skimage.measure import marching_cubes
except ImportError as exc:  # the optional extra "bench"
    raise MissingExtraError('the gsvm bench meshes the cup surface with scikit-image, which is '
                            'not installed: pip install "graspds[bench]"') from exc

SIGMA = 0.25
BIAS = 2.0
EPSILON_VALUE = 0.01
EPSILON_GRADIENT = 0.1
C = 100.0


def surface_sets(points: np.ndarray, normals: np.ndarray, with_normals: bool) -> list:
    """``h = 1`` on the points, plus ``grad h = n`` if ``with_normals``."""
    sets = [ValueEquality(points, np.ones(len(points)), epsilon=EPSILON_VALUE, C=C)]
    if with_normals:
        sets.append(GradientEquality(points, normals, epsilon=EPSILON_GRADIENT, C=C))
    return sets


def fit_surface(sets: list) -> GradientSVM:
    """The fixed-bias rbf GradientSVM used for both variants."""
    return GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * SIGMA**2), fit_bias=False,
                       bias=BIAS, solver="smo", tol=1e-3, max_iter=3_000_000).fit(sets)


def surface_errors(model: GradientSVM, points: np.ndarray, normals: np.ndarray):
    """Value and gradient RMSE on held-out surface points (see module docstring)."""
    value = model.decision_function(points)
    grad = model.gradient(points)
    return (float(np.sqrt(np.mean((value - 1.0) ** 2))),
            float(np.sqrt(np.mean(np.sum((grad - normals) ** 2, axis=1)))))


def level_set(model: GradientSVM, bounds: np.ndarray, resolution: int):
    """Marching-cubes mesh of ``h = 1`` inside ``bounds`` (2, 3); empty if never crossed."""
    axes = [np.linspace(bounds[0, k], bounds[1, k], resolution) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = np.concatenate([model.decision_function(chunk)
                             for chunk in np.array_split(grid, max(1, len(grid) // 20000))])
    volume = values.reshape(resolution, resolution, resolution)
    if not (volume.min() < 1.0 < volume.max()):
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
    spacing = tuple(float(a[1] - a[0]) for a in axes)
    verts, faces, _, _ = marching_cubes(volume, level=1.0, spacing=spacing)
    return verts + bounds[0], faces


def run_surface(quick: bool, rng: np.random.Generator):
    """Fit with and without normals; rows, summary and the plot inputs."""
    cup = synthetic_cup()
    points, normals = sample_synthetic_cup(150 if quick else 300, cup=cup, random_state=rng)
    test_p, test_n = sample_synthetic_cup(300 if quick else 2000, cup=cup, random_state=rng)
    margin = 0.3
    bounds = np.array([points.min(axis=0) - margin, points.max(axis=0) + margin])
    resolution = 36 if quick else 72
    rows: list[dict[str, Any]] = []
    panels = []
    summary: dict[str, Any] = {}
    for with_normals in (True, False):
        model = fit_surface(surface_sets(points, normals, with_normals))
        value_err, grad_err = surface_errors(model, test_p, test_n)
        verts, faces = level_set(model, bounds, resolution)
        tag = "with normals" if with_normals else "without normals"
        n_alpha, n_beta = model.n_support_value_, model.n_support_gradient_
        rows.append({"app": "surface", "normals": with_normals, "n_points": len(points),
                     "value_err": value_err, "grad_err": grad_err, "n_sv_alpha": n_alpha,
                     "n_sv_beta": n_beta, "n_iter": int(model.n_iter_),
                     "mesh_faces": int(len(faces)), "grid": resolution})
        suffix = "" if with_normals else "_nonormals"
        summary[f"surface_value_err{suffix}"] = value_err
        summary[f"surface_grad_err{suffix}"] = grad_err
        summary[f"surface_n_sv{suffix}"] = f"{n_alpha},{n_beta}"
        panels.append((f"{tag}: value err {value_err:.3f}, gradient err {grad_err:.2f}\n"
                       f"{n_alpha} value SVs, {n_beta} gradient SV components",
                       verts, faces))
    return rows, summary, (panels, points, normals, bounds)
