"""Cell functions: what one cell of a sweep computes, as a pure function of its parameters.

Three kinds (``[sweep] cell = ...``):

``estimator``
    Fit ``estimator`` (a name of :data:`ESTIMATORS`) with the cell's hyper-parameters
    and ``random_state = seed`` on one problem of ``data`` and score it with the
    evaluation of that data's benchmark. ``data = "lasa"``: the dsopt protocol of
    :mod:`graspds.bench.lasa` on the LASA shape named by the parameter ``shape``
    (its :func:`~graspds.bench.lasa.split_dsopt` and
    :func:`~graspds.bench.lasa.evaluate`), plus ``train_s`` (fit time, s) and
    ``n_components`` (the fitted K).
``bench``
    Run the bench suite ``suite`` (a name of :data:`SUITES`) through its ``run``
    function with the cell's parameters as keyword options (and ``seed`` when the
    suite takes one); the metrics are the keys of its JSON ``summary``, nested
    dictionaries flattened as ``outer.inner``.
``trivial``
    The cell of ``graspds bench sweep`` and of the tests: optional ``sleep_s`` and
    ``busy_ms`` of waiting/spinning, ``fail`` (raise a ``RuntimeError`` with that text),
    and a small deterministic least-squares problem of size ``n`` drawn from ``seed``;
    metrics ``value`` (a function of ``x`` and ``seed``) and ``residual``.
"""

from __future__ import annotations

import importlib
import inspect
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ESTIMATORS: dict[str, str] = {"seds": "SEDS", "gmr": "GMRDS"}
"""Estimator name -> class name in :mod:`graspds.ds`."""

DATASETS = ("lasa",)
"""Data sets an estimator cell can be scored on."""

SUITES: dict[str, str] = {
    "lasa": "graspds.bench.lasa",
    "sim": "graspds.bench.sim",
    "gsvm": "graspds.bench.gsvm",
    "cds": "graspds.bench.cds",
}
"""Bench suite name -> module whose ``run(json_path, plots_dir=None, **options)`` runs it."""

LASA_METRICS = ("vrmse_train", "vrmse_test", "edot_test", "dtwd_test", "dtwd_point_test", "sea_test",
                "final_error_test", "converged_test", "train_s", "n_components")
TRIVIAL_PARAMS = {"x", "n", "sleep_s", "busy_ms", "fail"}
TRIVIAL_METRICS = ("value", "residual")


def _estimator_class(name: str) -> type:
    from .. import ds

    return getattr(ds, ESTIMATORS[name])


def run_estimator(target: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """Fit and score one estimator cell (see the module docstring)."""
    from ..bench.lasa import evaluate, split_dsopt
    from ..data import load_lasa

    hyper = {k: v for k, v in params.items() if k not in ("shape", "seed")}
    model = _estimator_class(target["estimator"])(**hyper, random_state=params["seed"])
    train, test = split_dsopt(load_lasa(params["shape"]))
    t0 = time.perf_counter()
    model.fit(train)
    fit_s = time.perf_counter() - t0
    scores, _ = evaluate(model, train, test)
    return {**scores, "train_s": fit_s, "n_components": int(model.n_components_)}


def flatten_summary(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"seds": {"vrmse_test_mean": 1.0}}`` -> ``{"seds.vrmse_test_mean": 1.0}``."""
    flat = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten_summary(value, name + "."))
        else:
            flat[name] = value
    return flat


def _suite_run(suite: str) -> Callable[..., dict[str, Any]]:
    return importlib.import_module(SUITES[suite]).run


def run_bench(target: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """Run one bench suite cell in a scratch folder; its summary, flattened."""
    run = _suite_run(target["suite"])
    options = dict(params)
    if "show_progress" in inspect.signature(run).parameters:
        options["show_progress"] = False
    with tempfile.TemporaryDirectory(prefix="graspds-sweep-") as scratch:
        report = run(Path(scratch) / "report.json", None, **options)
    return flatten_summary(report["summary"])


def run_trivial(target: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """The trivial cell (see the module docstring)."""
    if params.get("sleep_s"):
        time.sleep(float(params["sleep_s"]))
    if params.get("busy_ms"):
        end = time.perf_counter() + float(params["busy_ms"]) / 1e3
        while time.perf_counter() < end:
            pass
    if params.get("fail"):
        raise RuntimeError(str(params["fail"]))
    x, seed = float(params.get("x", 0.0)), int(params.get("seed", 0))
    residual = 0.0
    n = int(params.get("n", 0))
    if n:
        rng = np.random.default_rng(seed)
        A, b = rng.standard_normal((n, 3)), rng.standard_normal(n)
        _, res, _, _ = np.linalg.lstsq(A, b, rcond=None)
        residual = float(res[0]) if res.size else 0.0
    return {"value": x * x + seed, "residual": residual}


RUNNERS: dict[str, Callable[[dict[str, Any], dict[str, Any]], dict[str, Any]]] = {
    "estimator": run_estimator,
    "bench": run_bench,
    "trivial": run_trivial,
}
"""Cell kind -> function ``(target, params) -> metrics``."""


def check_cell(spec, fail: Callable[[str, str], Exception]) -> None:
    """Check that the sweep's cell kind, target, parameters and metrics fit together.

    ``fail(key, message)`` builds the error to raise (named after the sweep file's key).
    """
    names = {*spec.fixed, *spec.grid, *spec.random}
    allowed_target = {"estimator": {"estimator", "data"}, "bench": {"suite"}, "trivial": set()}[spec.cell]
    unused = sorted(set(spec.target) - allowed_target)
    if unused:
        raise fail(f"[sweep] {unused[0]}", f"not used by cell = {spec.cell!r}")
    if spec.cell == "estimator":
        _check_estimator(spec, names, fail)
    elif spec.cell == "bench":
        _check_bench(spec, names, fail)
    else:
        unknown = sorted(names - TRIVIAL_PARAMS)
        if unknown:
            raise fail(f"parameter {unknown[0]}", f"the trivial cell takes {', '.join(sorted(TRIVIAL_PARAMS))}")
        _check_metrics(spec, TRIVIAL_METRICS, fail)


def _check_estimator(spec, names: set[str], fail) -> None:
    from ..data import LASA_SINGLE_SHAPES

    for key, options in (("estimator", ESTIMATORS), ("data", DATASETS)):
        value = spec.target.get(key)
        if value not in options:
            raise fail(f"[sweep] {key}", f"{value!r}: use one of {', '.join(options)}")
    if spec.seeds is None:
        raise fail("[seeds]", "missing; an estimator cell fits with random_state = seed")
    if "shape" not in names:
        raise fail("parameter shape", "missing; data = 'lasa' needs the LASA shape of each cell")
    for value in _values(spec, "shape"):
        if value not in LASA_SINGLE_SHAPES:
            raise fail("parameter shape", f"{value!r} is not a single-pattern LASA shape "
                                          f"({', '.join(LASA_SINGLE_SHAPES)})")
    accepted = set(inspect.signature(_estimator_class(spec.target["estimator"])).parameters) - {"random_state"}
    unknown = sorted(names - accepted - {"shape"})
    if unknown:
        raise fail(f"parameter {unknown[0]}", f"not a hyper-parameter of {spec.target['estimator']} "
                                              f"({', '.join(sorted(accepted))})")
    _check_metrics(spec, LASA_METRICS, fail)


def _check_bench(spec, names: set[str], fail) -> None:
    suite = spec.target.get("suite")
    if suite not in SUITES:
        raise fail("[sweep] suite", f"{suite!r}: use one of {', '.join(SUITES)}")
    accepted = set(inspect.signature(_suite_run(suite)).parameters) - {"json_path", "plots_dir", "show_progress"}
    if spec.seeds is not None and "seed" not in accepted:
        raise fail("[seeds]", f"bench {suite} takes no seed (its options: {', '.join(sorted(accepted))})")
    unknown = sorted(names - accepted)
    if unknown:
        raise fail(f"parameter {unknown[0]}", f"not an option of bench {suite} "
                                              f"({', '.join(sorted(accepted - {'seed'}))})")


def _check_metrics(spec, known: tuple[str, ...], fail) -> None:
    for key in spec.metrics:
        if key not in known:
            raise fail("[sweep] metrics", f"{key!r} is not a metric of this cell ({', '.join(known)})")
    if not spec.metrics and spec.best_by is not None and spec.best_by not in known:
        raise fail("[sweep] best_by", f"{spec.best_by!r} is not a metric of this cell ({', '.join(known)})")


def _values(spec, name: str) -> list[Any]:
    if name in spec.fixed:
        return [spec.fixed[name]]
    if name in spec.grid:
        return spec.grid[name]
    kind, args = spec.random[name]
    return args if kind == "choice" else []
