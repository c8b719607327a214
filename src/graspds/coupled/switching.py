"""A set of CDS models, one per object or grasp type, switched at run time.

The thesis builds one CDS per object ``g in G`` and, when the target or the grasp
type changes ("if perturbation then update g", Algorithm 2.1), simply queries the
new model from the current state: no re-planning, the next step already follows
the new model (thesis Sec. 2.5.3, Figs. 2.15-2.17). Every model works in its own
coordinates (hand relative to its target, fingers relative to its grasp posture,
orientation relative to its grasp orientation); :meth:`CDSSet.switch_state`
re-expresses a state for another model when both targets share the frame.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, MutableMapping
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..geometry import quat_exp, quat_multiply, relative_rotation_vector

LAYOUT = ("hand_slice", "orientation_slice", "finger_slice", "grasp_posture_", "grasp_quat_", "step")
"""Attributes a model must have to join a set (the joint-state layout of
:class:`graspds.coupled.CDS`, :mod:`graspds.coupled.layout`)."""


class UnknownKeyError(ParameterError, KeyError):
    """A key with no model in a :class:`CDSSet` (a ParameterError, and a KeyError so
    that ``in``, ``get`` and ``pop`` behave as for a dict)."""

    def __str__(self) -> str:
        return str(self.args[0])


class CDSSet(MutableMapping):
    """Models with the CDS layout (:class:`CDS`, :class:`ImplicitCouplingDS`) by key.

    Parameters
    ----------
    models : mapping of key to model, optional
        Fitted models; keys are object or grasp names (any hashable).

    Raises
    ------
    ParameterError
        A model without the CDS layout attributes, an unfitted model, or an unknown
        key in :meth:`step`, ``set[key]`` or :meth:`switch_state`.
    """

    def __init__(self, models: Mapping[Any, Any] | None = None) -> None:
        self._models: dict[Any, Any] = {}
        for key, model in (models or {}).items():
            self[key] = model

    def __getitem__(self, key: Any) -> Any:
        try:
            return self._models[key]
        except KeyError:
            raise UnknownKeyError(f"CDSSet: no model for key {key!r}; known keys: {list(self._models)}") from None

    def __setitem__(self, key: Any, model: Any) -> None:
        if callable(getattr(model, "check_fitted", None)):
            model.check_fitted()
        missing = [a for a in LAYOUT if not hasattr(model, a)]
        if missing:
            raise ParameterError(f"CDSSet: the model for {key!r} ({type(model).__name__}) lacks {missing}; "
                                 "use a fitted CDS or ImplicitCouplingDS")
        self._models[key] = model

    def __delitem__(self, key: Any) -> None:
        self[key]
        del self._models[key]

    def __iter__(self) -> Iterator[Any]:
        return iter(self._models)

    def __len__(self) -> int:
        return len(self._models)

    def __repr__(self) -> str:
        return f"CDSSet({ {k: type(m).__name__ for k, m in self._models.items()} })"

    def step(self, key: Any, state: np.ndarray, dt: float) -> np.ndarray:
        """``sdot = self[key].step(state, dt)``: the rates of model ``key`` at ``state``
        (in that model's coordinates). Switching ``key`` between calls makes the very
        next step follow the new model from the given state."""
        return self[key].step(state, dt)

    def switch_state(self, state: Any, from_key: Any, to_key: Any) -> np.ndarray:
        """Re-express the state of model ``from_key`` for model ``to_key``.

        The hand position is kept (both models must use the same object frame, i.e.
        the caller moves ``x`` when the target itself changes), the fingers keep
        their absolute posture (``f' = f + posture_from - posture_to``) and the hand
        keeps its absolute orientation (``o' = log(R_to^T R_from exp(o))``; a model
        without orientation gets none, a model with orientation coming from one
        without starts at ``o' = log(R_to^T R_from)``).

        Parameters
        ----------
        state : (dim_from,) array_like
        from_key, to_key : keys of the set

        Returns
        -------
        (dim_to,) ndarray
        """
        a, b = self[from_key], self[to_key]
        s = np.asarray(state, dtype=np.float64)
        if s.shape != (a.finger_slice.stop,):
            raise ParameterError(f"CDSSet.switch_state: state has shape {s.shape}, model {from_key!r} "
                                 f"expects ({a.finger_slice.stop},)")
        if a.hand_slice != b.hand_slice:
            raise ParameterError(f"CDSSet.switch_state: models {from_key!r} and {to_key!r} have different hand "
                                 "dimensions")
        if a.grasp_posture_.shape != b.grasp_posture_.shape:
            raise ParameterError(f"CDSSet.switch_state: models {from_key!r} and {to_key!r} have different numbers "
                                 "of finger joints")
        out = np.zeros(b.finger_slice.stop)
        out[b.hand_slice] = s[a.hand_slice]
        out[b.finger_slice] = s[a.finger_slice] + a.grasp_posture_ - b.grasp_posture_
        if b.orientation_slice is not None:
            hand = np.asarray(a.grasp_quat_, dtype=np.float64)
            if a.orientation_slice is not None:
                hand = quat_multiply(hand, quat_exp(s[a.orientation_slice]))
            out[b.orientation_slice] = relative_rotation_vector(b.grasp_quat_, hand)
        return out
