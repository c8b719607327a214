"""Estimator base class shared by every fitted model.

Follows scikit-learn's conventions: hyper-parameters only in ``__init__`` and stored
as given, ``fit`` returns ``self``, learned state in attributes ending with ``_``.
Models that can be saved with :func:`graspds.save` also implement the two state
hooks below and are registered with :func:`graspds.io.register_model`.

Validation (the pattern every estimator follows, so ``fit`` and ``load`` agree):

- ``_parameter_constraints``: a table of :mod:`graspds.params` constraints for every
  ``__init__`` parameter; ``fit`` starts with ``self._validate_params()`` and
  :func:`graspds.load` calls :meth:`Model.validate_parameters` on the parameters
  read from a file. Data-independent relations between parameters go in
  ``_check_parameter_relations``.
- ``_state_spec``: a table of :mod:`graspds.fitted_state` specs for every entry of
  ``_get_state()`` (shapes with named dimensions, dtypes, finiteness), checked by
  :meth:`Model.check_state` when a file is loaded, before the arrays are read;
  relations the table cannot express go in ``_check_state_relations``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

from sklearn.base import BaseEstimator

from .errors import NotFittedError
from .fitted_state import Spec, check_state
from .params import validate_parameters


class Model(BaseEstimator):
    """Base of all graspds estimators.

    Subclasses list their fitted attribute names in ``_fitted_attributes`` (used by
    :meth:`check_fitted`) and override :meth:`_get_state` / :meth:`_set_state` when
    the fitted state is more than those attributes.
    """

    _fitted_attributes: tuple[str, ...] = ()
    _parameter_constraints: ClassVar[dict[str, list[Any]]] = {}
    _state_spec: ClassVar[dict[str, Spec] | None] = None

    @classmethod
    def validate_parameters(cls, params: dict[str, Any]) -> None:
        """Raise :class:`graspds.errors.ParameterError` unless ``params`` (name ->
        value, as ``get_params(deep=False)``) satisfy ``_parameter_constraints`` and
        ``_check_parameter_relations``."""
        validate_parameters(cls.__name__, cls._parameter_constraints, params)
        cls._check_parameter_relations(params)

    @classmethod
    def _check_parameter_relations(cls, params: dict[str, Any]) -> None:
        """Data-independent relations between parameters (ParameterError); none by default."""

    def _validate_params(self) -> None:
        """:meth:`validate_parameters` on this estimator's parameters (``fit`` calls it first)."""
        type(self).validate_parameters(self.get_params(deep=False))

    @classmethod
    def check_state(cls, params: dict[str, Any], state: dict[str, Any],
                    read: Callable[[Any], Any]) -> dict[str, Any]:
        """Validate a fitted ``state`` read from a file against ``_state_spec`` and
        the (valid) ``params``; returns it with its arrays read by ``read``.

        Raises :class:`graspds.errors.ParameterError` on the first problem. A class
        without ``_state_spec`` only gets its arrays read (sizes are still bounded by
        the archive reader).
        """
        if cls._state_spec is None:
            return read(state)
        checked, dims = check_state(cls._state_spec, state, read)
        cls._check_state_relations(params, checked, dims)
        return checked

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        """Relations between state entries, dimensions and parameters (ParameterError); none by default."""

    def check_fitted(self) -> None:
        """Raise :class:`NotFittedError` unless ``fit`` (or ``load``) has run."""
        missing = [a for a in self._fitted_attributes if not hasattr(self, a)]
        if missing:
            raise NotFittedError(
                f"{type(self).__name__} is not fitted yet: call fit(...) first "
                f"(missing {', '.join(missing)})"
            )

    def __sklearn_is_fitted__(self) -> bool:
        return all(hasattr(self, a) for a in self._fitted_attributes)

    def _get_state(self) -> dict[str, Any]:
        """Fitted state for a model file.

        Values may be NumPy arrays, JSON scalars/strings/None, other registered
        models, and lists/dicts of those. The default returns every attribute in
        ``_fitted_attributes``.
        """
        self.check_fitted()
        return {name: getattr(self, name) for name in self._fitted_attributes}

    def _set_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`_get_state` returned (inverse of it)."""
        for name, value in state.items():
            setattr(self, name, value)
        self._on_loaded()

    def _on_loaded(self) -> None:
        """Hook run after the state is restored (e.g. to warm up compiled paths)."""
