"""The planners the errt bench compares, built for one problem's maps."""

from __future__ import annotations

from ...planning import ERRT, GRRT, HRRT, RRT, TRRT
from ...planning.ompl_adapter import OMPLPlanner
from .problems import Maps

PLANNERS = ("eRRT", "eRRT-thesis", "RRT", "hRRT", "T-RRT", "GRRT1", "GRRT30", "OMPL-RRT", "OMPL-RRTConnect")
"""GRRTn: GRRT with nFailMax = n (Fig. 5.5); eRRT-thesis: eRRT on the margin-0 map."""


def make_planner(name: str, maps: Maps):
    """The planner ``name`` (one of :data:`PLANNERS`) on the maps of one problem."""
    if name == "eRRT":
        return ERRT(maps.energy)
    if name == "eRRT-thesis":
        return ERRT(maps.energy_thesis)
    if name == "RRT":
        return RRT()
    if name == "hRRT":
        return HRRT(maps.cost)
    if name == "T-RRT":
        return TRRT(maps.cost)
    if name.startswith("GRRT"):
        return GRRT(maps.cost, n_fail_max=int(name[4:]))
    if name.startswith("OMPL-"):
        return OMPLPlanner(name[5:])
    raise KeyError(name)


def available(names: tuple[str, ...]) -> tuple[str, ...]:
    """``names`` without the OMPL planners when the planning extra is not installed."""
    try:
        import ompl  # noqa: F401
    except ImportError:
        return tuple(n for n in names if not n.startswith("OMPL-"))
    return names
