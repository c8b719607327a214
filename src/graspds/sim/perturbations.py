"""Scheduled perturbation events for :func:`graspds.sim.episode.run_episode`.

Each event fires once, at the first control step whose time is >= ``time`` (s), before
the state for that step is read, so the policy sees the perturbed state at the scheduled
time. :meth:`Perturbation.apply` acts on the running episode through the
:class:`~graspds.sim.episode_context.EpisodeContext` protocol and returns a one-line
description for the episode log.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from .episode_context import EpisodeContext
from .grasp import fingers_touching
from .kinematics import solve_ik
from .scene import GRASP_SITE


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
class ThrowObject(Perturbation):
    """Release free object ``name`` (if held) with ``linear_velocity`` (3,) m/s of its
    origin and world ``angular_velocity`` (3,) rad/s: a throw; it flies freely from then
    on (:func:`graspds.sim.flight.predict_flight` predicts the flight)."""

    name: str = ""
    linear_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angular_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def apply(self, ctx: EpisodeContext) -> str:
        scene = ctx.scene
        h = scene.handles.get(self.name)
        if h is None or h.qpos_adr is None:
            raise ParameterError(f"ThrowObject: {self.name!r} is not a free object of the scene")
        if h.weld is not None:
            scene.release(self.name)
        d = scene.data
        R = d.xmat[h.body].reshape(3, 3)
        d.qvel[h.dof_adr:h.dof_adr + 3] = np.asarray(self.linear_velocity, float)
        # A free joint's angular velocity is in the body frame.
        d.qvel[h.dof_adr + 3:h.dof_adr + 6] = R.T @ np.asarray(self.angular_velocity, float)
        return (f"throw {self.name!r}: v {np.round(self.linear_velocity, 2).tolist()} m/s, "
                f"omega {np.round(self.angular_velocity, 2).tolist()} rad/s")


@dataclass(frozen=True)
class ChangeGraspType(Perturbation):
    """Switch the hand's grasp type (e.g. pinch -> power)."""

    grasp_type: str = ""

    def apply(self, ctx: EpisodeContext) -> str:
        ctx.scene.hand.grasp_type(self.grasp_type)  # raises, naming the choices
        old, ctx.scene.grasp_type = ctx.scene.grasp_type, self.grasp_type
        ctx.fingers.apply()
        return f"grasp type {old!r} -> {self.grasp_type!r}"


@dataclass(frozen=True)
class SlowFall(Perturbation):
    """From ``time`` on, an upward force ``fraction m g`` on free object ``name``: it
    falls (and weighs, in the hand) with ``(1 - fraction) g``.

    The force is written to the object's row of ``xfrc_applied``, which the episode loop
    leaves alone (it only writes the palm's), so it stays until the next reset, or, with
    ``until_touch``, until the object first touches the hand (palm or a finger; checked
    every control step, :meth:`EpisodeContext.watch`), from when on it has its real
    weight.
    """

    name: str = ""
    fraction: float = 0.0
    until_touch: bool = False

    def apply(self, ctx: EpisodeContext) -> str:
        scene = ctx.scene
        body = scene.handles[self.name].body
        weight = float(scene.model.body_subtreemass[body]) * 9.81
        scene.data.xfrc_applied[body, 2] = self.fraction * weight
        if self.until_touch:
            ctx.watch(self._full_weight_on_touch)
        return f"{self.name!r} falls with {1 - self.fraction:.2f} g" + (
            " until it touches the hand" if self.until_touch else "")

    def _full_weight_on_touch(self, ctx: EpisodeContext) -> str | None:
        if not fingers_touching(ctx.scene, self.name):
            return None
        ctx.scene.data.xfrc_applied[ctx.scene.handles[self.name].body, 2] = 0.0
        return f"{self.name!r} touches the hand: full weight"
