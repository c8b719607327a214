"""Where the hand goes to grasp a sphere: a top (palm-down) power grasp.

The grasp frame (x along the fingers, z out of the palm) is turned palm down,
``z = -e_z``, with the fingers along the horizontal heading

    psi = atan2(c_y - b_y, c_x - b_x) + yaw_offset     (default HandSpec.top_grasp_yaw),

where ``c`` is the sphere's centre and ``b`` the arm's base. A sphere of radius ``r`` is
held against the palm: its centre sits at the grasp-frame point
``h(r) = palm_point + r e_z`` (:attr:`HandSpec.palm_point`), so the grasp frame goes to
``p = c - R h(r)``, where the palm just touches the sphere.

Why palm down and why the yaw offset (the Panda with the Inspire hand, balls on the
table 0.35-0.7 m from the base, within +-40 degrees of its x axis): a ball resting on
the table leaves no room for a thumb or fingers under it, so only a grasp from above
can wrap it; with the fingers pointing radially away from the base the wrist has to be
held flat and low, out of IK reach from the home pose for most such poses, while turning
the fingers 45-90 degrees clockwise (seen from above) lets the forearm come in from the
side. The Inspire hand's ``top_grasp_yaw`` = -60 degrees sits in the middle of that
range (chosen, with ``YAW_STEPS``, by the share of those poses IK reaches collision free
from the home pose). A hand that is symmetric about its approach
axis (``HandSpec.grasp_symmetry``, the parallel-jaw gripper) takes the equivalent
heading nearest a reference, the hand's heading when the reach starts, so that the
wrist does not run into its joint limit.

With other objects on the table the hand and forearm, which lie flat over the table
behind the fingers, can land on one of them;
:class:`graspds.sim.grasp_planner.TopGraspPlanner` then turns the heading within that
range to one whose arm configuration is collision free.
"""

from __future__ import annotations

import numpy as np

from ..geometry import quat_from_axes, quat_to_matrix
from .robots import HandSpec

#: Steps (rad) from a hand's default heading offset to candidate offsets, smallest first.
YAW_STEPS = tuple(sorted(np.deg2rad(np.arange(-45.0, 41.0, 5.0)), key=abs))


def top_grasp_quat(heading: float) -> np.ndarray:
    """Grasp-frame orientation (4,) (w, x, y, z): palm down, fingers along the horizontal
    direction at ``heading`` rad from the world x axis."""
    x = (np.cos(heading), np.sin(heading), 0.0)
    return quat_from_axes(x, (0.0, 0.0, -1.0))


def sphere_hold_point(hand: HandSpec, radius: float) -> np.ndarray:
    """Grasp-frame point (3,) m where the centre of a held sphere of ``radius`` m sits."""
    return np.asarray(hand.palm_point, float) + np.array([0.0, 0.0, radius])


def _heading(centre: np.ndarray, base_position) -> float:
    rel = centre - np.asarray(base_position, float)
    return float(np.arctan2(rel[1], rel[0]))


def yaw_candidates(hand: HandSpec) -> tuple[float, ...]:
    """Heading offsets (rad) to try for a top grasp, the hand's default first."""
    return tuple(float(hand.top_grasp_yaw + step) for step in YAW_STEPS)


def sphere_top_grasp(hand: HandSpec, centre, radius: float, base_position=(0.0, 0.0, 0.0),
                     yaw_offset: float | None = None,
                     reference_heading: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Grasp-frame pose for a top grasp of a sphere (see the module docstring).

    Parameters
    ----------
    hand : HandSpec
    centre : array-like (3,)
        Sphere centre, m (world).
    radius : float
        Sphere radius, m.
    base_position : array-like (3,)
        The arm base's position, m (world).
    yaw_offset : float, optional
        Heading of the grasp frame's x axis relative to the base-to-sphere direction, rad
        (default ``hand.top_grasp_yaw``).
    reference_heading : float, optional
        For a symmetric hand: the heading (rad) the result should be nearest to.

    Returns
    -------
    position : ndarray (3,)
        Grasp-frame origin, m.
    quat : ndarray (4,)
        Grasp-frame orientation (w, x, y, z).
    """
    c = np.asarray(centre, float)
    offset = hand.top_grasp_yaw if yaw_offset is None else yaw_offset
    heading = _heading(c, base_position) + offset
    if hand.grasp_symmetry > 1 and reference_heading is not None:
        period = 2.0 * np.pi / hand.grasp_symmetry
        heading = reference_heading + (heading - reference_heading + period / 2) % period \
            - period / 2
    quat = top_grasp_quat(heading)
    return c - quat_to_matrix(quat) @ sphere_hold_point(hand, radius), quat
