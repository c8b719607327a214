"""Estimator base class shared by every fitted model.

Follows scikit-learn's conventions: hyper-parameters only in ``__init__`` and stored
as given, ``fit`` returns ``self``, learned state in attributes ending with ``_``.
Models that can be saved with :func:`graspds.save` also implement the two state
hooks below and are registered with :func:`graspds.io.register_model`.
"""

from __future__ import annotations

from typing import Any

from sklearn.base import BaseEstimator

from .errors import NotFittedError


class Model(BaseEstimator):
    """Base of all graspds estimators.

    Subclasses list their fitted attribute names in ``_fitted_attributes`` (used by
    :meth:`check_fitted`) and override :meth:`_get_state` / :meth:`_set_state` when
    the fitted state is more than those attributes.
    """

    _fitted_attributes: tuple[str, ...] = ()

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
