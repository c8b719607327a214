"""Motion classes of a multi-attractor problem: validation and the pooled data.

Thesis Sec. 3.4: P labelled points ``{x_i, xdot_i, l_i}`` from M motion classes,
each with its own attractor. Here a class is one :class:`~graspds.data.DemoSet`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..data import DemoSet
from ..errors import DemoError
from ..svm import MIN_DIRECTION_NORM

ATTRACTOR_SEPARATION = 1e-6
"""Two attractors closer than this (relative to the data's bounding-box diagonal) are shared."""


@dataclass(frozen=True)
class MotionClasses:
    """Pooled data of M motion classes.

    Attributes
    ----------
    X : (P, d) ndarray
        Positions of all classes, class after class.
    Xdot : (P, d) ndarray
        Velocities aligned with ``X``.
    labels : (P,) int ndarray
        Class index ``l_i`` in ``0..M-1`` of each point.
    attractors : (M, d) ndarray
        ``x*_m`` of each class.
    """

    X: np.ndarray
    Xdot: np.ndarray
    labels: np.ndarray
    attractors: np.ndarray

    @property
    def n_classes(self) -> int:
        return int(self.attractors.shape[0])

    @property
    def dim(self) -> int:
        return int(self.X.shape[1])

    def one_vs_all_labels(self, m: int) -> np.ndarray:
        """``y_i = +1`` for class m, ``-1`` otherwise (thesis Sec. 3.4), shape (P,)."""
        return np.where(self.labels == m, 1.0, -1.0)


def motion_classes(demosets: Any) -> MotionClasses:
    """Validate a list of DemoSets (one per motion class) and pool their data.

    Raises
    ------
    DemoError
        Not a sequence of DemoSets, fewer than two classes, classes of different
        dimension, two classes sharing an attractor, or a class whose velocities
        are all (near) zero (below ``graspds.svm.MIN_DIRECTION_NORM``), which gives
        no Lyapunov constraint (3.4).
    """
    if isinstance(demosets, DemoSet) or not isinstance(demosets, Sequence):
        raise DemoError("fit takes a list of DemoSets, one per motion class (attractor); "
                        f"got {type(demosets).__name__}")
    sets = list(demosets)
    for m, s in enumerate(sets):
        if not isinstance(s, DemoSet):
            raise DemoError(f"motion class {m} is a {type(s).__name__}, not a DemoSet")
    if len(sets) < 2:
        raise DemoError(f"a multi-attractor DS needs at least two motion classes, got {len(sets)}; "
                        "for one attractor use a single-attractor DS such as graspds.ds.SEDS")
    dim = sets[0].dim
    for m, s in enumerate(sets[1:], start=1):
        if s.dim != dim:
            raise DemoError(f"motion class {m} has dimension {s.dim} but class 0 has {dim}; "
                            "all classes must live in the same state space")
    X = [s.positions() for s in sets]
    V = [s.velocities() for s in sets]
    for m, v in enumerate(V):
        if not (np.linalg.norm(v, axis=1) >= MIN_DIRECTION_NORM).any():
            raise DemoError(f"motion class {m} has no usable velocities (all {v.shape[0]} have norm < "
                            f"{MIN_DIRECTION_NORM}); its demos must move")
    attractors = np.array([s.attractor for s in sets], dtype=float)
    allx = np.concatenate(X)
    scale = max(float(np.linalg.norm(allx.max(axis=0) - allx.min(axis=0))), 1e-12)
    for m in range(len(sets)):
        for k in range(m):
            gap = float(np.linalg.norm(attractors[m] - attractors[k]))
            if gap <= ATTRACTOR_SEPARATION * scale:
                raise DemoError(f"motion classes {k} and {m} share the attractor "
                                f"{np.array2string(attractors[m], precision=4)}; each class needs its own")
    labels = np.concatenate([np.full(x.shape[0], m, dtype=np.int64) for m, x in enumerate(X)])
    return MotionClasses(allx, np.concatenate(V), labels, attractors)
