"""Scheduled perturbation events for :func:`graspds.sim.episode.run_episode`.

Each event fires once, at the first control step whose time is >= ``time`` (s), before
the state for that step is read, so the policy sees the perturbed state at the scheduled
time. :meth:`Perturbation.apply` returns a one-line description for the episode log.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .episode import EpisodeContext


@dataclass(frozen=True)
class Perturbation:
    """Base class: an event at ``time`` (s)."""

    time: float

    def apply(self, ctx: EpisodeContext) -> str:
        """Change the simulation; return a description."""
        raise NotImplementedError


@dataclass(frozen=True)
class PushEndEffector(Perturbation):
    """Push the hand: an ``impulse`` (3,) N s spread over ``duration`` s as a constant
    force on the hand's palm body, or an instantaneous ``displacement`` (3,) m of the
    grasp frame (the arm is put, at rest, at the IK solution of the displaced pose)."""

    impulse: tuple[float, float, float] | None = None
    displacement: tuple[float, float, float] | None = None
    duration: float = 0.02

    def __post_init__(self) -> None:
        if (self.impulse is None) == (self.displacement is None):
            raise ParameterError("PushEndEffector: give exactly one of impulse, displacement")
        if self.duration <= 0:
            raise ParameterError(f"PushEndEffector: duration={self.duration} must be > 0 s")

    def apply(self, ctx: EpisodeContext) -> str:
        if self.impulse is not None:
            force = np.asarray(self.impulse, float) / self.duration
            ctx.push(force, self.time + self.duration)
            return f"push: impulse {np.round(self.impulse, 3).tolist()} N s over {self.duration} s"
        import mujoco

        from .kinematics import solve_ik
        from .scene import GRASP_SITE

        s = ctx.scene
        ctx.kinematics.sync()
        pos, quat = s.site_pose(GRASP_SITE)
        result = solve_ik(ctx.kinematics, pos + np.asarray(self.displacement, float), quat,
                          q0=s.q, restarts=0)
        s.data.qpos[s.arm_qpos] = result.q
        s.data.qvel[s.arm_dof] = 0.0
        mujoco.mj_forward(s.model, s.data)
        ctx.arm.reset()
        return (f"push: displacement {np.round(self.displacement, 3).tolist()} m "
                f"(IK error {result.position_error * 1e3:.2f} mm)")


@dataclass(frozen=True)
class MoveObject(Perturbation):
    """Teleport free object ``name`` to ``position`` (3,) m (and ``quat``), at rest."""

    name: str = ""
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] | None = None

    def apply(self, ctx: EpisodeContext) -> str:
        ctx.scene.set_object_pose(self.name, self.position, self.quat)
        return f"move {self.name!r} to {np.round(self.position, 3).tolist()}"


@dataclass(frozen=True)
class SwapTarget(Perturbation):
    """Make object ``target`` the policy's target (the thesis' two-ball switch)."""

    target: str = ""

    def apply(self, ctx: EpisodeContext) -> str:
        if self.target not in ctx.scene.objects:
            raise ParameterError(f"SwapTarget: {self.target!r} is not an object of the scene")
        old, ctx.scene.target = ctx.scene.target, self.target
        return f"target {old!r} -> {self.target!r}"


@dataclass(frozen=True)
class DropObject(Perturbation):
    """Release held object ``name``: it falls freely from then on."""

    name: str = ""

    def apply(self, ctx: EpisodeContext) -> str:
        ctx.scene.release(self.name)
        return f"drop {self.name!r}"


@dataclass(frozen=True)
class ChangeGraspType(Perturbation):
    """Switch the hand's grasp type (e.g. pinch -> power)."""

    grasp_type: str = ""

    def apply(self, ctx: EpisodeContext) -> str:
        ctx.scene.hand.grasp_type(self.grasp_type)  # raises, naming the choices
        old, ctx.scene.grasp_type = ctx.scene.grasp_type, self.grasp_type
        ctx.fingers.apply()
        return f"grasp type {old!r} -> {self.grasp_type!r}"
