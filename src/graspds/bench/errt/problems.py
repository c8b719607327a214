"""The 2-D problems of thesis Sec. 5.7.1: demonstrations, their energy and cost maps,
and start states drawn around the demonstrations.

Constants chosen from outcomes on the development seeds (DESIGN.md "Honest
benchmarks"; the report runs them and their ablation on the report seeds):

* ``ENERGY_MARGIN = 1.0``: the energy constraint's slope <grad h, x^> <= -1. With the
  thesis' 0 the map is a flat valley along the demonstrations and eRRT explores most
  of it; margins 0 / 1 / 3 were compared on development seeds. The bench also runs
  eRRT on the margin-0 map (``eRRT-thesis``).
* ``KERNEL_SIGMA = 0.06`` (of the unit square): wide enough to join neighbouring demos,
  narrow enough to keep the U-turn's arms apart; not tuned further.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...data.synthetic_planning import TARGETS, synthetic_planning_demos
from ...energy import DemonstrationCostMap, EnergyMap
from ...planning import BoxWorld, PlanningProblem, PointGoal

KINDS = ("simple", "wavy", "localmin")
KERNEL_SIGMA = 0.06
ENERGY_MARGIN = 1.0
ENERGY_C = 10.0
STEP = 0.02
GOAL_TOL = 0.03
START_SD = 0.05
"""Standard deviation of the start states around the demonstrations' starts (unit square)."""
LOWER, UPPER = np.zeros(2), np.ones(2)


@dataclass
class Maps:
    """The learned maps of one problem."""

    kind: str
    demos: object
    energy: EnergyMap
    energy_thesis: EnergyMap
    cost: DemonstrationCostMap
    fit_s: float


def fit_maps(kind: str, rng: np.random.Generator) -> Maps:
    """Draw the demonstrations of ``kind`` and learn the energy maps and the cost map
    (with the kind's point target when it has one; goal-region kinds have none)."""
    import time

    demos = synthetic_planning_demos(kind, random_state=rng)
    gamma = 1.0 / (2.0 * KERNEL_SIGMA**2)
    t0 = time.perf_counter()
    target = TARGETS.get(kind)
    energy = EnergyMap(gamma=gamma, C=ENERGY_C, margin=ENERGY_MARGIN).fit(demos, targets=target)
    fit_s = time.perf_counter() - t0
    thesis = EnergyMap(gamma=gamma, C=ENERGY_C, margin=0.0).fit(demos, targets=target)
    return Maps(kind, demos, energy, thesis, DemonstrationCostMap().fit(demos), fit_s)


def draw_start(maps: Maps, sd: float, rng: np.random.Generator) -> np.ndarray:
    """A free start: a demonstration start plus N(0, sd^2) noise, redrawn until inside."""
    starts = maps.demos.starts()
    while True:
        x = starts[rng.integers(len(starts))] + rng.normal(0.0, sd, 2)
        if np.all(x > LOWER) and np.all(x < UPPER):
            return x


def problem(maps: Maps, start: np.ndarray, time_limit: float) -> PlanningProblem:
    """The planning query from ``start`` to the kind's target in the free unit square."""
    return PlanningProblem(start, PointGoal(np.asarray(TARGETS[maps.kind], dtype=float), GOAL_TOL),
                           LOWER, UPPER, BoxWorld(LOWER, UPPER), step=STEP, time_limit=time_limit,
                           name=maps.kind)
