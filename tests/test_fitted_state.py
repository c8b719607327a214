"""Declarative fitted-state specs (graspds.fitted_state): shapes with named dimensions,
dtypes and finiteness, checked on declared shapes before arrays are read."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.fitted_state import AnyOf, Array, Flag, Int, ListOf, Nested, Optional, Real, Text, check_state


class Declared:
    """What an archive member declares (shape, dtype) without data."""

    def __init__(self, shape, dtype="float64"):
        self.shape, self.dtype = shape, np.dtype(dtype)


SPEC = {
    "w": Array(("K",)),
    "m": Array(("K", "2*d")),
    "x": Array(("d",)),
    "k": Int(dim="K", minimum=1),
    "flag": Flag(),
    "loss": Real(finite=False),
    "kinds": ListOf(Text(("a", "b")), "K"),
    "extra": Optional(Array((None,), "int64")),
}


def _state(**changes):
    state = dict(w=np.ones(2) / 2, m=np.zeros((2, 6)), x=np.zeros(3), k=2, flag=True, loss=float("nan"),
                 kinds=["a", "b"], extra=None)
    state.update(changes)
    return state


def _read(v):
    return v if isinstance(v, np.ndarray) else np.zeros(v.shape, v.dtype)


def test_a_consistent_state_passes_and_binds_the_dimensions():
    out, dims = check_state(SPEC, _state(), _read)
    assert dims == {"K": 2, "d": 3}
    assert out["k"] == 2 and out["flag"] is True


@pytest.mark.parametrize("changes, message", [
    (dict(m=np.zeros((2, 5))), "m has length 5 along axis 1, expected a multiple of 2"),
    (dict(x=np.zeros(4)), r"x has length 4 along axis 0, expected d = 3"),
    (dict(k=3), "k is 3, expected K = 2"),
    (dict(k=True), "k must be an integer"),
    (dict(w=np.array([1, 0])), "w must have dtype float64, got int64"),
    (dict(w=np.array([np.nan, 1.0])), "w contains NaN or inf"),
    (dict(w=np.ones((2, 1))), r"w must have 1 dimension\(s\)"),
    (dict(flag=1), "flag must be True or False"),
    (dict(loss="x"), "loss must be a number"),
    (dict(kinds=["a", "c"]), r"kinds\[1\] must be one of"),
    (dict(kinds=["a"]), "kinds has length 1 along axis 0, expected K = 2"),
    (dict(extra=np.zeros(2)), "extra must have dtype int64"),
    (dict(w={"__array__": "w"}), "w must be an array"),
])
def test_inconsistent_entries_are_refused_by_name(changes, message):
    with pytest.raises(ParameterError, match=message):
        check_state(SPEC, _state(**changes), _read)


def test_missing_and_unknown_entries_are_refused():
    state = _state()
    del state["x"]
    state["evil"] = 1
    with pytest.raises(ParameterError, match=r"missing \['x'\] and unknown \['evil'\]"):
        check_state(SPEC, state, _read)


def test_declared_shapes_are_checked_before_anything_is_read():
    reads = []

    def read(v):
        reads.append(v)
        return _read(v)

    with pytest.raises(ParameterError, match="w has length 1099511627776"):
        check_state({"x": Array(("K",)), "w": Array(("K",))},
                    {"x": Declared((2,)), "w": Declared((2**40,))}, read)
    assert len(reads) == 1  # only x, whose declaration was fine


def test_any_of_and_nested():
    spec = {"c": ListOf(AnyOf(Array((None,)), Array((None, "d"))), None), "n": Nested("Thing")}

    class Thing:
        def get_params(self):
            return {}

    out, dims = check_state(spec, {"c": [np.zeros(3), np.zeros((2, 4))], "n": Thing()}, _read)
    assert dims == {"d": 4}
    with pytest.raises(ParameterError, match="n must be a Thing model"):
        check_state(spec, {"c": [], "n": "Thing"}, _read)
