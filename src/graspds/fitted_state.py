"""Declarative specs of a model's fitted state, checked when a model file is loaded.

Every registered estimator lists its saved state (what ``_get_state`` returns) as a
class attribute ``_state_spec``, one entry per attribute::

    _state_spec = {
        "weights_": Array(("K",)),
        "means_": Array(("K", "D")),
        "covariances_": Array(("K", "D", "D")),
        "n_components_": Int(dim="K", minimum=1),
        ...
    }

Dimensions named by strings are bound by their first occurrence and must agree
everywhere else (``"2*d"`` is twice ``d``); ``None`` is any length. The check runs
on the arrays' declared shapes and dtypes before any array is read (so a wrong or
huge declaration is refused without allocating), then reads each array and checks
that float arrays are finite (``Array(..., finite=False)`` allows NaN/inf). Nested
models (``Nested("SEDS")``) are already built and checked when their parent is
checked. Relations the table cannot express (a parameter fixing ``K``, nested
models' dimensions agreeing) go in the class' ``_check_state_relations(params,
state, dims)``, which sees the read state and the bound dimensions.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import ParameterError

Dim = int | str | None

_SCALED = re.compile(r"(\d+)\*([A-Za-z_]\w*)\Z")


class Spec:
    """One state entry: :meth:`check` validates it (binding ``dims``) and returns the
    value with its arrays read by ``read``."""

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        raise NotImplementedError


def _bind(name: str, axis: int | None, dim: Dim, n: int, dims: dict[str, int]) -> None:
    """Bind or check dimension ``dim`` against ``n``: the length of ``name`` along
    ``axis``, or the value of ``name`` itself when ``axis`` is None."""
    if dim is None:
        return
    what = f"{name} is {n}" if axis is None else f"{name} has length {n} along axis {axis}"
    if isinstance(dim, int):
        if n != dim:
            raise ParameterError(f"{what}, expected {dim}")
        return
    factor, symbol = 1, dim
    m = _SCALED.match(dim)
    if m:
        factor, symbol = int(m.group(1)), m.group(2)
    if symbol not in dims:
        if n % factor:
            raise ParameterError(f"{what}, expected a multiple of {factor}")
        dims[symbol] = n // factor
    elif n != factor * dims[symbol]:
        raise ParameterError(f"{what}, expected {dim} = {factor * dims[symbol]} (from the other entries)")


def _kind(value: Any) -> str:
    return f"a {type(value).__name__}"


class Array(Spec):
    """An array of ``dtype`` (name or tuple of names) with ``shape`` (of :data:`Dim`)."""

    def __init__(self, shape: tuple[Dim, ...], dtype: str | tuple[str, ...] = "float64",
                 finite: bool = True) -> None:
        self.shape = shape
        self.dtypes = (dtype,) if isinstance(dtype, str) else dtype
        self.finite = finite

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if not (hasattr(value, "shape") and hasattr(value, "dtype")) or isinstance(value, np.generic):
            raise ParameterError(f"{name} must be an array, got {_kind(value)}")
        dtype = np.dtype(value.dtype).newbyteorder("=")
        if dtype.name not in self.dtypes:
            raise ParameterError(f"{name} must have dtype {' or '.join(self.dtypes)}, got {dtype.name}")
        if len(value.shape) != len(self.shape):
            raise ParameterError(f"{name} must have {len(self.shape)} dimension(s), got shape {tuple(value.shape)}")
        for axis, (dim, n) in enumerate(zip(self.shape, value.shape)):
            _bind(name, axis, dim, int(n), dims)
        array = read(value)
        if self.finite and array.dtype.kind == "f" and not np.all(np.isfinite(array)):
            raise ParameterError(f"{name} contains NaN or inf")
        return array


class Int(Spec):
    """A Python integer ``>= minimum``; with ``dim`` it binds (or must equal) that dimension."""

    def __init__(self, dim: str | None = None, minimum: int = 0) -> None:
        self.dim, self.minimum = dim, minimum

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
            raise ParameterError(f"{name} must be an integer, got {_kind(value)}")
        if value < self.minimum:
            raise ParameterError(f"{name} must be >= {self.minimum}, got {value}")
        if self.dim is not None:
            _bind(name, None, self.dim, int(value), dims)
        return int(value)


class Real(Spec):
    """A float (or integer); finite unless ``finite=False``."""

    def __init__(self, finite: bool = True) -> None:
        self.finite = finite

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParameterError(f"{name} must be a number, got {_kind(value)}")
        if self.finite and not np.isfinite(float(value)):
            raise ParameterError(f"{name} must be finite, got {value}")
        return float(value)


class Flag(Spec):
    """``True`` or ``False``."""

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if not isinstance(value, (bool, np.bool_)):
            raise ParameterError(f"{name} must be True or False, got {_kind(value)}")
        return bool(value)


class Text(Spec):
    """A string, one of ``options`` when given."""

    def __init__(self, options: tuple[str, ...] | None = None) -> None:
        self.options = options

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if not isinstance(value, str) or (self.options is not None and value not in self.options):
            allowed = "a string" if self.options is None else f"one of {list(self.options)}"
            raise ParameterError(f"{name} must be {allowed}, got {_kind(value)}")
        return value


class Nested(Spec):
    """A model (already built from the file) of one of the named classes."""

    def __init__(self, *classes: str) -> None:
        self.classes = classes

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if type(value).__name__ not in self.classes or not hasattr(value, "get_params"):
            raise ParameterError(f"{name} must be a {' or '.join(self.classes)} model, got {_kind(value)}")
        return value


class Optional(Spec):
    """None, or a value that satisfies ``spec``."""

    def __init__(self, spec: Spec) -> None:
        self.spec = spec

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        return None if value is None else self.spec.check(name, value, dims, read)


class ListOf(Spec):
    """A list whose items satisfy ``item`` (each with its own free dimensions; the
    named ones are shared), of length ``length`` (a :data:`Dim`)."""

    def __init__(self, item: Spec, length: Dim = None) -> None:
        self.item, self.length = item, length

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        if not isinstance(value, list):
            raise ParameterError(f"{name} must be a list, got {_kind(value)}")
        _bind(name, 0, self.length, len(value), dims)
        return [self.item.check(f"{name}[{i}]", v, dims, read) for i, v in enumerate(value)]


class AnyOf(Spec):
    """A value that satisfies one of ``specs`` (tried in order)."""

    def __init__(self, *specs: Spec) -> None:
        self.specs = specs

    def check(self, name: str, value: Any, dims: dict[str, int], read: Callable[[Any], Any]) -> Any:
        errors = []
        for spec in self.specs:
            trial = dict(dims)
            try:
                out = spec.check(name, value, trial, read)
            except ParameterError as exc:
                errors.append(str(exc))
                continue
            dims.update(trial)
            return out
        raise ParameterError("; or ".join(errors))


def check_state(spec: dict[str, Spec], state: dict[str, Any], read: Callable[[Any], Any]
                ) -> tuple[dict[str, Any], dict[str, int]]:
    """Validate ``state`` against ``spec``; return the state with arrays read, and the
    bound dimensions.

    Raises
    ------
    ParameterError
        A missing or unknown entry, or an entry that does not satisfy its spec.
    """
    missing = [k for k in spec if k not in state]
    unknown = sorted(str(k) for k in state if k not in spec)
    if missing or unknown:
        parts = ([f"missing {missing}"] if missing else []) + ([f"unknown {unknown[:5]}"] if unknown else [])
        raise ParameterError(f"state entries {' and '.join(parts)}")
    dims: dict[str, int] = {}
    out = {name: s.check(name, state[name], dims, read) for name, s in spec.items()}
    return out, dims
