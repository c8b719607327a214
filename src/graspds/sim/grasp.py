"""Hand-object contacts and a grasp outcome a person would accept.

A grasp of object ``o`` succeeds when (i) ``o`` is enclosed by the hand: its centre lies
inside the convex hull of the hand's collision geoms (palm and phalanges), (ii) at least
two different fingers touch it, and (iii) it stays in the hand while the arm lifts it by
``LIFT_HEIGHT`` = 10 cm: it rises with the hand to within ``LIFT_TOLERANCE``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import Delaunay

from .scene import Scene

LIFT_HEIGHT = 0.10  # m
LIFT_TOLERANCE = 0.02  # m of allowed slip during the lift


def contact_pairs(scene: Scene) -> set[tuple[int, int]]:
    """Current (robot part index, object index) contact pairs (see ``Scene.parts`` and
    ``Scene.object_names``)."""
    d = scene.data
    n = d.ncon
    if n == 0:
        return set()
    geoms = d.contact.geom[:n]
    g1, g2 = geoms[:, 0], geoms[:, 1]
    p1, p2 = scene.part_of_geom[g1], scene.part_of_geom[g2]
    o1, o2 = scene.object_of_geom[g1], scene.object_of_geom[g2]
    pairs = set()
    for part, obj in ((p1, o2), (p2, o1)):
        mask = (part >= 0) & (obj >= 0)
        if mask.any():
            pairs.update(zip(part[mask].tolist(), obj[mask].tolist()))
    return pairs


def fingers_touching(scene: Scene, name: str) -> tuple[str, ...]:
    """Hand parts (palm, thumb, index, ...) currently touching object ``name``."""
    k = scene.object_names.index(name)
    return tuple(sorted({scene.parts[p] for p, o in contact_pairs(scene) if o == k and p > 0}))


def is_enclosed(scene: Scene, name: str) -> bool:
    """Whether the centre of object ``name`` lies inside the convex hull of the hand's
    collision geoms (their frame origins)."""
    d, m = scene.data, scene.model
    geoms = np.flatnonzero(scene.part_of_geom > 0)
    points = d.geom_xpos[geoms]
    centre = d.xipos[m.body(name).id]
    try:
        hull = Delaunay(points)
    except Exception:  # degenerate (flat) hand posture: nothing is enclosed
        return False
    return bool(hull.find_simplex(centre) >= 0)


@dataclass(frozen=True)
class GraspOutcome:
    """Result of a grasp check on one object.

    Attributes
    ----------
    object : str
    enclosed : bool
        Centre inside the hand's hull at the end of the lift.
    fingers : tuple of str
        Fingers touching the object at the end of the lift (palm excluded).
    object_rise, hand_rise : float
        Vertical displacement (m) of object and grasp frame during the lift test.
    success : bool
        enclosed, >= 2 fingers in contact and the object rose with the hand.
    """

    object: str
    enclosed: bool
    fingers: tuple[str, ...]
    object_rise: float
    hand_rise: float
    success: bool

    @classmethod
    def evaluate(cls, scene: Scene, name: str, object_rise: float,
                 hand_rise: float) -> GraspOutcome:
        """Judge the current scene after a lift of ``hand_rise`` m."""
        enclosed = is_enclosed(scene, name)
        fingers = tuple(f for f in fingers_touching(scene, name) if f != "palm")
        lifted = (hand_rise >= LIFT_HEIGHT - LIFT_TOLERANCE
                  and abs(object_rise - hand_rise) <= LIFT_TOLERANCE)
        return cls(name, enclosed, fingers, float(object_rise), float(hand_rise),
                   bool(enclosed and len(fingers) >= 2 and lifted))
