"""The compiled paths shared by every DS of the form ``f(x) = sum_k gamma_k(x) (A_k x + b_k)``.

GMR-based models (thesis Eqs. (2.5)-(2.6): :class:`graspds.ds.GMRDS`,
:class:`graspds.ds.SEDS`) and the LPV-DS (:class:`graspds.ds.LPVDS`) all mix local
linear systems with Gaussian posteriors over the position. A subclass builds the
packed field of :mod:`graspds.mixtures._gmr_kernels` (``pack_conditional`` or
``pack_components``) in ``self._field`` when it is fitted or loaded; this base
evaluates it with the one compiled GMR conditioning kernel.
"""

from __future__ import annotations

import numpy as np

from ..mixtures._gmr_kernels import conditional_mean_many, conditional_mean_one
from .base import DynamicalSystem


class LinearMixtureField(DynamicalSystem):
    """Compiled single-state and batch velocity of a mixture of local linear systems.

    Subclasses set ``self._field`` (a packed conditioning, ``p = q = d``) and call
    :meth:`_warm_up` after ``fit``/``load``, so the first :meth:`step` costs
    microseconds; they implement the NumPy reference ``_velocity_batch``.
    """

    def _warm_up(self) -> None:
        conditional_mean_one(self.attractor_, self._field)
        conditional_mean_many(self.attractor_[None, :], self._field)

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        try:
            return conditional_mean_one(x, self._field)
        except AttributeError:  # only when unfitted: step() skips validation
            self.check_fitted()
            raise

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        return conditional_mean_many(X, self._field)

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Closed-loop policy step (see :meth:`DynamicalSystem.step`): the compiled
        velocity at ``state`` (contiguous float64, shape ``(d,)``); ``dt`` is unused.
        Calls the kernel directly, saving the Python frame of :meth:`_velocity_one`;
        only the length is checked (:meth:`DynamicalSystem._step_field`)."""
        return conditional_mean_one(state, self._step_field(state))
