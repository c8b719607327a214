"""What a perturbation event sees of a running episode: the :class:`EpisodeContext`
protocol.

:mod:`graspds.sim.perturbations` acts on this protocol only; the episode loop of
:mod:`graspds.sim.episode` implements it, so the events and the loop do not import each
other.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from .control import ArmController, FingerController
from .kinematics import Kinematics
from .scene import Scene


class EpisodeContext(Protocol):
    """The scene, the controllers and a kinematics copy of a running episode, with the
    two ways an event can outlast its control step: a push in progress and a watch."""

    scene: Scene
    arm: ArmController
    fingers: FingerController
    kinematics: Kinematics

    def push(self, force: np.ndarray, until: float) -> None:
        """Apply ``force`` (3,) N to the palm body until simulation time ``until`` (s)."""
        ...  # pragma: no cover

    def watch(self, check: Callable[[EpisodeContext], str | None]) -> None:
        """Call ``check(ctx)`` at every later control step until it returns a
        description (an event that happened, logged in the episode's events); then it
        is dropped."""
        ...  # pragma: no cover
