"""Positions and velocities of demonstrations given in any of the accepted forms."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..data import Demo, DemoSet
from ..errors import DemoError


def demonstration_arrays(demos: Any) -> tuple[np.ndarray, np.ndarray]:
    """Stack the samples of demonstrations into positions and velocities.

    Parameters
    ----------
    demos : DemoSet, Demo, or sequence of DemoSet / Demo
        Demonstrations of one state space. Several ``DemoSet`` (e.g. one per goal) are
        concatenated.

    Returns
    -------
    X, Xdot : ndarray (M, d)
        Every sample's position and velocity.

    Raises
    ------
    DemoError
        No demonstration, or demonstrations of different dimensions (named by index).
    """
    if isinstance(demos, (DemoSet, Demo)):
        demos = [demos]
    if not isinstance(demos, Sequence) or isinstance(demos, (str, bytes)) or len(demos) == 0:
        raise DemoError("demos must be a DemoSet, a Demo or a non-empty sequence of them")
    xs, vs = [], []
    for k, item in enumerate(demos):
        if isinstance(item, DemoSet):
            xs.append(item.positions())
            vs.append(item.velocities())
        elif isinstance(item, Demo):
            xs.append(item.x)
            vs.append(item.xdot)
        else:
            raise DemoError(f"demos[{k}] is a {type(item).__name__}; expected a DemoSet or a Demo")
        if xs[-1].shape[1] != xs[0].shape[1]:
            raise DemoError(f"demos[{k}] has dimension {xs[-1].shape[1]}, demos[0] has {xs[0].shape[1]}")
    return np.ascontiguousarray(np.vstack(xs)), np.ascontiguousarray(np.vstack(vs))
