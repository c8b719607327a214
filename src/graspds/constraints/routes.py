"""Critical configuration routes (CC): the parts of the successful demonstrations that
every other success passes close to (Eqs. (3) and (4)).

Constraint paper (seed 001, Sec. II-B). States are relative to the target,
``p_rel = [r_tar - r, log(R^T R_tar)]`` (6,) m and rad (:func:`graspds.geometry.relative_state`),
so every success demonstration ends at the origin. Readings stated here:

* **Which samples.** A demonstration enters Eqs. (3)-(4) from the start of its
  sustained grasp on (:mod:`.graspable`): the CC are defined after grasping (Fig. 2),
  and the free approach before it varies from demo to demo by design.
* **Targets.** A success demonstration is relative to its own last sample. A fail
  demonstration never reaches the target (footnote 4), so it is taken relative to the
  mean target of the success demonstrations (:func:`.centroid.mean_pose`); relative to
  its own end it would meet every success at the origin and Eq. (3) would be 0.
* **Eq. (3)**, ``d_bound = max_i max_j min_k min_n |p_ik - p_jn|`` over success ``i``
  and fail ``j``: the largest closest approach of a fail to a success demonstration.
* **Eq. (4a)**, ``d_{i_k,max} = max_{j != i} min_n |p_ik - p_jn|``: the max runs over the
  *other* success demonstrations ``j``, so a sample is critical when every other success
  passes within ``d_thrd`` of it (4b). With a single success demonstration nothing can
  be compared, which is an error.
* **The route.** The last sample of a success is always critical (every other success
  ends at the origin too, ``d = 0``). The CC of a demonstration is its **last run** of
  consecutive critical samples, the one that leads to the target; earlier isolated
  critical samples (crossings of other demos) are not part of a route.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.distance import cdist

from ..errors import DemoError


def threshold_bound(success: Sequence[np.ndarray], fail: Sequence[np.ndarray]) -> float:
    """``d_bound`` of Eq. (3) from relative states of success (each (T_i, 6)) and fail
    (each (T_j, 6)) demonstrations.

    Raises
    ------
    DemoError
        No fail demonstration (Eq. (3) is then undefined).
    """
    if not fail:
        raise DemoError("d_bound (Eq. (3)) needs at least one fail demonstration; record one, or "
                        "pass d_thrd explicitly (it is then not bounded)")
    return float(max(cdist(p_i, p_j).min() for p_i in success for p_j in fail))


def nearest_table(success: Sequence[np.ndarray]) -> list[list[np.ndarray | None]]:
    """``table[i][j] = min_n |p_ik - p_jn|`` (T_i,) for every ordered pair of success
    demonstrations (None on the diagonal): the terms of Eq. (4a), computed once so
    that subsets of the demonstrations (cross-validation folds) reuse them. Memory and
    time grow as the sum of ``T_i T_j`` over the pairs."""
    return [[None if i == j else cdist(p_i, p_j).min(axis=1) for j, p_j in enumerate(success)]
            for i, p_i in enumerate(success)]


def route_distances(success: Sequence[np.ndarray], table: list[list[np.ndarray | None]] | None = None,
                    members: Sequence[int] | None = None) -> list[np.ndarray]:
    """``d_{i_k,max}`` of Eq. (4a), one (T_i,) array per success demonstration ``i`` in
    ``members`` (all by default), the max running over the other members; ``table``
    from :func:`nearest_table` (computed if None).

    Raises
    ------
    DemoError
        Fewer than two members.
    """
    members = list(range(len(success))) if members is None else list(members)
    if len(members) < 2:
        raise DemoError(f"critical routes (Eq. (4)) compare success demonstrations with each other; "
                        f"got {len(members)}, at least 2 are needed")
    table = nearest_table(success) if table is None else table
    return [np.max([table[i][j] for j in members if j != i], axis=0) for i in members]


def last_run_start(mask: np.ndarray) -> int:
    """Start index of the run of True that ends at the last sample of ``mask`` (which
    must be True)."""
    false = np.flatnonzero(~mask)
    return int(false[-1]) + 1 if len(false) else 0


def critical_routes(distances: Sequence[np.ndarray], d_thrd: float) -> list[int]:
    """Start index of each success demonstration's CC (Eq. (4b), module docstring) from
    its ``d_{i_k,max}`` (:func:`route_distances`): the CC of demo ``i`` is its relative
    states from ``start_i`` on."""
    return [last_run_start(d <= d_thrd) for d in distances]


__all__ = ["critical_routes", "last_run_start", "nearest_table", "route_distances", "threshold_bound"]
