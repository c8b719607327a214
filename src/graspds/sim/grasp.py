"""Hand-object contacts and a grasp outcome a person would accept.

A grasp of object ``o`` succeeds when (i) ``o`` is enclosed by the hand: its centre (or
its ``grasp_point``, :mod:`graspds.sim.objects`) lies in the hollow of the hand, the
convex hull of the bounding boxes of palm and phalanges (an open, flat hand has almost
no such volume; a closed one wraps it), (ii) at least
two different fingers touch it, and (iii) it stays in the hand while the arm lifts it by
``LIFT_HEIGHT`` = 10 cm: it rises with the hand to within ``LIFT_TOLERANCE``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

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


def hand_contact_points(scene: Scene, name: str) -> np.ndarray:
    """World positions (k, 3) of the current contacts between the hand and ``name``."""
    d = scene.data
    n = d.ncon
    if n == 0:
        return np.zeros((0, 3))
    k = scene.object_names.index(name)
    geoms = d.contact.geom[:n]
    part, obj = scene.part_of_geom[geoms], scene.object_of_geom[geoms]
    mask = ((part[:, 0] > 0) & (obj[:, 1] == k)) | ((part[:, 1] > 0) & (obj[:, 0] == k))
    return d.contact.pos[:n][mask].copy()


def hand_hull_points(scene: Scene) -> np.ndarray:
    """Corners (8 g, 3) of the oriented bounding boxes of the hand's collision geoms."""
    m, d = scene.model, scene.data
    geoms = np.flatnonzero(scene.part_of_geom > 0)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    out = []
    for g in geoms:
        centre, half = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
        local = centre + signs * half
        R = d.geom_xmat[g].reshape(3, 3)
        out.append(d.geom_xpos[g] + local @ R.T)
    return np.vstack(out)


def grasp_sites(scene: Scene, name: str) -> list[int]:
    """Ids of the grasp-point sites of object ``name``: ``"<name>/grasp"`` and every
    ``"<name>/grasp/<part>"`` (an object with several grasp points, e.g.
    :class:`~graspds.sim.objects.Dumbbell`)."""
    m = scene.model
    prefix = f"{name}/grasp/"
    return [k for k in range(m.nsite) if m.site(k).name == f"{name}/grasp"
            or m.site(k).name.startswith(prefix)]


def enclosure_margin(scene: Scene, name: str) -> float:
    """Signed distance (m) of the grasped point of object ``name`` inside the convex hull
    of the hand's bounding-box corners (:func:`hand_hull_points`): positive inside,
    negative outside; ``-inf`` if the hull is degenerate. The grasped point is the
    object's grasp site nearest inside the hull (:func:`grasp_sites`; an object with
    several is held by any of them), else its centre of mass."""
    m = scene.model
    sites = grasp_sites(scene, name)
    points = (scene.data.site_xpos[sites] if sites
              else scene.data.xipos[m.body(name).id][None, :])
    try:
        hull = ConvexHull(hand_hull_points(scene))
    except QhullError:
        return float("-inf")
    inside = -np.max(points @ hull.equations[:, :3].T + hull.equations[:, 3], axis=1)
    return float(np.max(inside))


def is_enclosed(scene: Scene, name: str) -> bool:
    """Whether the centre of object ``name`` lies inside the hand: in the convex hull of
    the bounding boxes of the palm and phalanges (the hollow a closed hand forms)."""
    return enclosure_margin(scene, name) >= 0.0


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
    enclosure_margin : float
        :func:`enclosure_margin` at the end of the lift, m (diagnostic).
    """

    object: str
    enclosed: bool
    fingers: tuple[str, ...]
    object_rise: float
    hand_rise: float
    success: bool
    enclosure_margin: float = float("nan")

    @classmethod
    def evaluate(cls, scene: Scene, name: str, object_rise: float,
                 hand_rise: float) -> GraspOutcome:
        """Judge the current scene after a lift of ``hand_rise`` m."""
        margin = enclosure_margin(scene, name)
        enclosed = margin >= 0.0
        fingers = tuple(f for f in fingers_touching(scene, name) if f != "palm")
        lifted = (hand_rise >= LIFT_HEIGHT - LIFT_TOLERANCE
                  and abs(object_rise - hand_rise) <= LIFT_TOLERANCE)
        return cls(name, enclosed, fingers, float(object_rise), float(hand_rise),
                   bool(enclosed and len(fingers) >= 2 and lifted), margin)
