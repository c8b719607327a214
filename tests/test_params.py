"""Declarative hyper-parameter constraints (graspds.params) and their use by every estimator."""

import inspect

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.io import MODEL_REGISTRY, _import_model_packages
from graspds.params import (
    NONE,
    POSITIVE_INT,
    ArrayLike,
    Boolean,
    Integral,
    Interval,
    IntSequence,
    Items,
    Mapping,
    Options,
    Real,
    validate_parameters,
)


@pytest.mark.parametrize("constraint, good, bad", [
    (Interval(Integral, 1, None), [1, 7, np.int64(3)], [0, 1.0, True, "2", None, np.nan]),
    (Interval(Real, 0, 1, closed="right"), [1, 0.5, np.float32(0.1)], [0, 1.5, np.nan, np.inf, False, "0.5"]),
    (Interval(Real, None, None), [-1e300, 0], [np.inf, -np.inf, np.nan, [1.0]]),
    (Options("bic", 3), ["bic", 3], ["BIC", 3.0, True, None]),
    (Boolean(), [True, np.bool_(False)], [0, 1, "True", None]),
    (IntSequence(1), [[1, 2], (3,)], [[], [1, 1], [0], [1.5], "12", [True]]),
    (Items([None, Interval(Real, 0, 1)]), [[None, 0.5], ()], [[2.0], "ab", [[0.5]]]),
    (Mapping({"tol": [Interval(Real, 0, None)]}), [{}, {"tol": 1.0}], [{"tol": -1}, {"x": 1}, [("tol", 1)]]),
    (ArrayLike(ndim=2), [[[1.0]], np.eye(2)], [[1.0], [[np.nan]], [["a"]], {"a": 1}, None, [[1], [1, 2]]]),
    (NONE, [None], [0, "None", False]),
])
def test_constraints_accept_and_refuse(constraint, good, bad):
    for v in good:
        assert constraint.holds(v), v
    for v in bad:
        assert not constraint.holds(v), v


def test_messages_name_the_owner_the_parameter_and_what_it_must_be():
    table = {"n": [None, *POSITIVE_INT], "opts": [Mapping({"tol": [Interval(Real, 0, None, closed="neither")]})]}
    with pytest.raises(ParameterError, match=r"^Est: n must be None or an integer >= 1, got 'x'$"):
        validate_parameters("Est", table, {"n": "x"})
    with pytest.raises(ParameterError, match=r"opts must be a dict whose entry 'tol' is a finite number > 0"):
        validate_parameters("Est", table, {"opts": {"tol": 0}})
    with pytest.raises(ParameterError, match=r"unknown keys \['x'\]"):
        validate_parameters("Est", table, {"opts": {"x": 1}})
    with pytest.raises(ParameterError, match=r"got \{'a': 0, 'b': 1.*\.\.\.$"):
        validate_parameters("Est", table, {"n": {k: i for i, k in enumerate("abcdefghijklmnopqrstuvwxyz")}})


def _registered():
    _import_model_packages()
    return sorted(MODEL_REGISTRY.items())


@pytest.mark.parametrize("name, cls", _registered())
def test_every_parameter_is_constrained_defaults_pass_and_wrong_types_fail(name, cls):
    signature = {k: p.default for k, p in inspect.signature(cls.__init__).parameters.items() if k != "self"}
    assert set(cls._parameter_constraints) == set(signature), name
    cls.validate_parameters(signature)
    for param in signature:
        if param in ("A", "x_star"):  # LinearDS: arrays, None by default
            continue
        with pytest.raises(ParameterError, match=param):
            cls.validate_parameters({**signature, param: {"a": 1}})


def test_fit_and_load_refuse_the_same_parameter_with_the_same_message():
    from graspds.ds import GMRDS

    X = np.random.default_rng(0).normal(size=(30, 2))
    with pytest.raises(ParameterError, match=r"GMRDS: max_iter must be an integer >= 1, got \{'a': 1\}"):
        GMRDS(2, max_iter={"a": 1}).fit(X, -X)
