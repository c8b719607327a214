"""Cost map of Berenson et al. (2011): normalised distance to the demonstrations.

c(x) = min_i |x - x_i| / s, with s the diagonal of the demonstrations' bounding box, so
c = 0 on a demonstration and about 1 a box-diagonal away. Cost-map planners (hRRT,
T-RRT, GRRT) use it on the same data the energy map is learned from (thesis Sec. 5.7.1);
GRRT also follows its gradient, (x - x_nn) / (|x - x_nn| s), a unit vector scaled by
1/s (zero on a sample).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from ..base import Model
from ..errors import ParameterError
from ..fitted_state import Array, Int, Real
from ..io import register_model
from ..params import POSITIVE_REAL
from .demonstrations import demonstration_arrays


@register_model
class DemonstrationCostMap(Model):
    """Normalised distance to the nearest demonstrated sample.

    Parameters
    ----------
    scale : float or None, default None
        Normalisation s (state units); None: the bounding-box diagonal of the samples.

    Attributes
    ----------
    points_ : ndarray (M, d)
        The demonstrated samples.
    scale_ : float
    n_features_in_ : int
    """

    _fitted_attributes = ("points_", "scale_", "n_features_in_")
    _parameter_constraints = {"scale": [None, *POSITIVE_REAL]}
    _state_spec = {"points_": Array(("n", "d")), "scale_": Real(), "n_features_in_": Int(dim="d", minimum=1)}

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        if dims["n"] < 1 or not state["scale_"] > 0:
            raise ParameterError("points_ must hold at least one sample and scale_ must be > 0")

    def __init__(self, scale: float | None = None) -> None:
        self.scale = scale

    def fit(self, demos: Any) -> DemonstrationCostMap:
        """Store the samples of ``demos`` (DemoSet, Demo or a sequence of them)."""
        self._validate_params()
        X, _ = demonstration_arrays(demos)
        if self.scale is None:
            scale = float(np.linalg.norm(X.max(axis=0) - X.min(axis=0)))
            if scale <= 0:
                raise ParameterError("all demonstrated samples coincide: pass scale explicitly")
        else:
            scale = float(self.scale)
        self.points_ = X
        self.scale_ = scale
        self.n_features_in_ = X.shape[1]
        self._on_loaded()
        return self

    def _on_loaded(self) -> None:
        self._tree = cKDTree(self.points_)

    def cost(self, X: Any) -> np.ndarray | float:
        """c(x): float for one state (d,), ndarray (n,) for (n, d)."""
        self.check_fitted()
        d, _ = self._tree.query(np.asarray(X, dtype=float))
        return d / self.scale_ if np.ndim(d) else float(d) / self.scale_

    def gradient(self, X: Any) -> np.ndarray:
        """grad c(x): (d,) or (n, d); zero where x is a sample."""
        self.check_fitted()
        x = np.asarray(X, dtype=float)
        d, i = self._tree.query(x)
        diff = x - self.points_[i]
        with np.errstate(invalid="ignore", divide="ignore"):
            g = diff / (np.asarray(d)[..., None] * self.scale_)
        return np.where(np.asarray(d)[..., None] > 0, g, 0.0)
