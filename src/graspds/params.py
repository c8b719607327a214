"""Declarative hyper-parameter constraints, checked the same way by ``fit`` and ``load``.

In the spirit of scikit-learn's ``_parameter_constraints``: every estimator lists,
for each ``__init__`` parameter, the constraints of which the value must satisfy at
least one, as a class attribute::

    class GaussianMixture(Model):
        _parameter_constraints = {
            "n_components": [Interval(Integral, 1, None), Options("bic")],
            "reg_covar": [Interval(Real, 0, None)],
            "random_state": RANDOM_STATE,
            ...
        }

and its ``fit`` starts with ``self._validate_params()``; :func:`graspds.load` calls
the same :meth:`graspds.base.Model.validate_parameters` on the parameters read from a
file, before building the model. Relations between parameters that do not depend on
the data (e.g. candidate ``K`` only with SEDS) go in the class'
``_check_parameter_relations``; checks that need the data stay in ``fit``. A test
checks that every registered class constrains every one of its parameters, so a new
estimator (LPVDS, MeanTrajectoryDS, MultiAttractorDS, ...) follows the pattern by
writing its table.

Constraints: :class:`Interval` (integer or real range; bools are never numbers,
NaN is in no interval), :class:`Options` (one of fixed values), ``None``,
:class:`Boolean`, :class:`IntSequence` (distinct integers in a range, e.g.
candidate ``K``), :class:`Items` (a sequence of constrained items),
:class:`Mapping` (a dict with keys from a fixed set, each value
checked by its own constraints), :class:`ArrayLike` (finite numbers of a given
dimension), :class:`Callable` and :class:`RandomStates`.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import ParameterError

Integral = numbers.Integral
Real = numbers.Real


class Constraint:
    """A set of admissible values: :meth:`holds` tests membership, ``str`` describes it."""

    def holds(self, value: Any) -> bool:
        raise NotImplementedError

    def problem(self, value: Any) -> str | None:
        """What ``value`` must be, more precisely than ``str(self)``, when its type is
        right but its content is not (used in messages), or None."""
        return None


def _is_int(v: Any) -> bool:
    return isinstance(v, Integral) and not isinstance(v, (bool, np.bool_))


def _is_real(v: Any) -> bool:
    return isinstance(v, Real) and not isinstance(v, (bool, np.bool_))


class Interval(Constraint):
    """Numbers of ``kind`` (:data:`Integral` or :data:`Real`) between ``left`` and
    ``right`` (None: unbounded); ``closed`` is ``"both"``, ``"left"``, ``"right"`` or
    ``"neither"``. Real intervals accept integers and hold finite numbers only (NaN
    and inf are in none)."""

    def __init__(self, kind: type, left: float | None, right: float | None, closed: str = "both") -> None:
        if kind not in (Integral, Real) or closed not in ("both", "left", "right", "neither"):
            raise TypeError("Interval(kind=Integral|Real, left, right, closed='both'|'left'|'right'|'neither')")
        self.kind, self.left, self.right, self.closed = kind, left, right, closed

    def holds(self, value: Any) -> bool:
        if not (_is_int(value) if self.kind is Integral else _is_real(value)):
            return False
        v = float(value) if self.kind is Real else int(value)
        if not np.isfinite(v):
            return False
        if self.left is not None:
            if v < self.left or (v == self.left and self.closed in ("right", "neither")):
                return False
        if self.right is not None:
            if v > self.right or (v == self.right and self.closed in ("left", "neither")):
                return False
        return True

    def __str__(self) -> str:
        what = "an integer" if self.kind is Integral else "a finite number"
        lo = "" if self.left is None else (">= " if self.closed in ("both", "left") else "> ") + f"{self.left:g}"
        hi = "" if self.right is None else (("<= " if self.closed in ("both", "right") else "< ") + f"{self.right:g}")
        bounds = " and ".join(b for b in (lo, hi) if b)
        return f"{what} {bounds}".strip()


class Options(Constraint):
    """One of the given values (compared with ``==``, strings only matched by strings)."""

    def __init__(self, *values: Any) -> None:
        self.values = values

    def holds(self, value: Any) -> bool:
        return any(type(value) is type(v) and value == v for v in self.values)

    def __str__(self) -> str:
        return "one of " + ", ".join(repr(v) for v in self.values)


class Boolean(Constraint):
    """``True`` or ``False`` (Python or NumPy bool)."""

    def holds(self, value: Any) -> bool:
        return isinstance(value, (bool, np.bool_))

    def __str__(self) -> str:
        return "True or False"


class _NoneConstraint(Constraint):
    def holds(self, value: Any) -> bool:
        return value is None

    def __str__(self) -> str:
        return "None"


class IntSequence(Constraint):
    """A non-empty list or tuple of distinct integers ``>= minimum`` (e.g. candidate
    numbers of Gaussians), at most ``max_length`` long."""

    def __init__(self, minimum: int = 1, max_length: int = 100) -> None:
        self.minimum, self.max_length = minimum, max_length

    def holds(self, value: Any) -> bool:
        return isinstance(value, (list, tuple)) and 0 < len(value) <= self.max_length \
            and all(_is_int(v) and v >= self.minimum for v in value) and len(set(value)) == len(value)

    def __str__(self) -> str:
        return f"a sequence of distinct integers >= {self.minimum}"


class Mapping(Constraint):
    """A dict whose keys are among ``constraints`` and whose values satisfy them."""

    def __init__(self, constraints: dict[str, Sequence[Any]]) -> None:
        self.constraints = constraints

    def holds(self, value: Any) -> bool:
        return self.problem(value) is None and isinstance(value, dict)

    def problem(self, value: Any) -> str | None:
        if not isinstance(value, dict):
            return None
        unknown = sorted(str(k) for k in value if k not in self.constraints)
        if unknown:
            return f"{self} (unknown keys {unknown})"
        for k, v in value.items():
            failure = _failure(self.constraints[k], v)
            if failure:
                return f"a dict whose entry {k!r} is {failure}"
        return None

    def __str__(self) -> str:
        return f"a dict with keys among {list(self.constraints)}"


class ArrayLike(Constraint):
    """Finite numbers (a list or an array) with ``ndim`` dimensions (any if None)."""

    def __init__(self, ndim: int | None = None) -> None:
        self.ndim = ndim

    def holds(self, value: Any) -> bool:
        if isinstance(value, (str, bytes, dict)) or value is None:
            return False
        if isinstance(value, np.ndarray):
            a = value
        else:
            try:
                a = np.asarray(value)
            except (ValueError, TypeError, OverflowError, RecursionError, MemoryError):
                return False
        if a.dtype.kind not in "biuf" or a.dtype.kind == "b":
            return False
        return (self.ndim is None or a.ndim == self.ndim) and bool(np.all(np.isfinite(a)))

    def __str__(self) -> str:
        return "finite numbers" + ("" if self.ndim is None else f" of {self.ndim} dimension(s)")


class Items(Constraint):
    """A list or tuple (at most ``max_length`` long) whose every item satisfies one
    of ``constraints``."""

    def __init__(self, constraints: Sequence[Any], max_length: int = 10_000) -> None:
        self.constraints, self.max_length = constraints, max_length

    def holds(self, value: Any) -> bool:
        return isinstance(value, (list, tuple)) and len(value) <= self.max_length \
            and all(_failure(self.constraints, v) is None for v in value)

    def __str__(self) -> str:
        return "a sequence of items each " + " or ".join(str(NONE if c is None else c) for c in self.constraints)


class Callable(Constraint):
    """A callable object."""

    def holds(self, value: Any) -> bool:
        return callable(value)

    def __str__(self) -> str:
        return "a callable"


class InstanceOf(Constraint):
    """An instance of ``cls`` (e.g. a fitted model passed as a parameter)."""

    def __init__(self, cls: type) -> None:
        self.cls = cls

    def holds(self, value: Any) -> bool:
        return isinstance(value, self.cls)

    def __str__(self) -> str:
        return f"a {self.cls.__name__}"


class RandomStates(Constraint):
    """A ``numpy.random.Generator`` or a ``numpy.random.SeedSequence``-style seed (an
    integer >= 0); None is listed separately."""

    def holds(self, value: Any) -> bool:
        return isinstance(value, np.random.Generator) or (_is_int(value) and value >= 0)

    def __str__(self) -> str:
        return "an integer seed >= 0 or a numpy Generator"


NONE = _NoneConstraint()
"""The constraint ``value is None``."""
RANDOM_STATE = [NONE, RandomStates()]
"""Constraints of every ``random_state`` parameter."""
POSITIVE_INT = [Interval(Integral, 1, None)]
"""An integer >= 1 (iteration limits, restarts, numbers of components)."""
POSITIVE_REAL = [Interval(Real, 0, None, closed="neither")]
"""A finite number > 0 (tolerances, gains, regularisation)."""
NON_NEGATIVE_REAL = [Interval(Real, 0, None)]
"""A finite number >= 0."""
FINITE_REAL = [Interval(Real, None, None)]
"""Any finite number."""
UNIT_INTERVAL = [Interval(Real, 0, 1, closed="right")]
"""A number in (0, 1] (e.g. the nu of a nu-SVM, thesis Eq. (4.19))."""
FLAG = [Boolean()]
"""True or False."""


def _failure(constraints: Sequence[Any], value: Any) -> str | None:
    """None if ``value`` satisfies one of ``constraints``, else what it must be."""
    cs = [NONE if c is None else c for c in constraints]
    if any(c.holds(value) for c in cs):
        return None
    details = [p for p in (c.problem(value) for c in cs) if p]
    if details:
        return details[0]
    return " or ".join(str(c) for c in cs)


def validate_parameters(owner: str, constraints: dict[str, Sequence[Any]], params: dict[str, Any]) -> None:
    """Raise :class:`ParameterError` naming the first parameter of ``params`` that
    satisfies none of its ``constraints`` (parameters without constraints are not
    checked here).

    Parameters
    ----------
    owner : str
        Estimator name for the message.
    constraints : dict
        Parameter name -> list of constraints (``None`` stands for "may be None").
    params : dict
        Parameter name -> value, e.g. ``get_params(deep=False)``.
    """
    for name, value in params.items():
        if name not in constraints:
            continue
        failure = _failure(constraints[name], value)
        if failure:
            text = repr(value)
            text = text if len(text) <= 60 else text[:57] + "..."
            raise ParameterError(f"{owner}: {name} must be {failure}, got {text}")
