"""Closed-loop episodes: any ``policy.step(state, dt) -> Command`` drives the robot.

Per control period ``dt = 1 / rate_hz`` the loop fires due perturbation events, reads
the :class:`RobotState` (after ``mj_step1``, so kinematics and contacts are current),
times the policy's ``step``, hands the command to the arm and finger controllers and
integrates ``dt / timestep`` physics steps; the arm's torque law runs at every physics
step (servo rate), the policy at ``rate_hz``.

With ``lift_test=True`` the scripted lift of :mod:`graspds.sim.lift` follows the
policy's ``duration``: the grasp frame rises by 10 cm at 0.1 m/s with the last finger
target held, then holds still for 0.5 s; the :class:`~graspds.sim.grasp.GraspOutcome` of
the target object is judged then.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from ..errors import ParameterError
from .control import ArmController, FingerController
from .episode_context import EpisodeContext
from .grasp import GraspOutcome, contact_pairs
from .kinematics import Kinematics
from .lift import LIFT_DURATION, LiftTest
from .observation import StateReader
from .perturbations import Perturbation
from .render import CameraView, SceneRenderer
from .robots import FINGER_DIM
from .scene import Scene
from .state import Command, RobotState


class Policy(Protocol):
    """Anything that maps a robot state to a command."""

    def step(self, state: RobotState, dt: float) -> Command:  # pragma: no cover
        ...


@dataclass(frozen=True)
class Recording:
    """Frame capture of an episode: ``fps`` frames per second of simulated time, image
    size in pixels and the camera view (a :class:`CameraView` or a preset name)."""

    fps: float = 20.0
    width: int = 480
    height: int = 360
    view: CameraView | str = "front"


@dataclass(frozen=True)
class ContactEvent:
    """A hand part (or ``"arm"``) starting (``"begin"``) or ending (``"end"``) contact
    with an object at ``time`` s."""

    time: float
    part: str
    object: str
    kind: str


@dataclass
class Episode:
    """Time series of one closed-loop run (n control steps).

    Attributes
    ----------
    time : ndarray (n,)
    q, qdot : ndarray (n, 7)
    ee_position : ndarray (n, 3)
    ee_quat : ndarray (n, 4)
    fingers, finger_target : ndarray (n, 6)
    objects : dict of str to ndarray (n, 7)
        Free objects' poses (x, y, z, qw, qx, qy, qz).
    target, grasp_type : ndarray of str (n,)
    phase : ndarray of str (n,)
        ``"policy"`` or ``"lift"``.
    policy_time : ndarray (n,)
        Wall time of each ``policy.step`` call, s (nan during the lift).
    contact_events : list of ContactEvent
    events : list of (float, str)
        Fired perturbations: (time, description).
    grasp : GraspOutcome or None
    frames : list of ndarray (h, w, 3) uint8
    frame_times : list of float
    rate_hz, timestep : float
    wall_time : float
        Wall time of the whole loop, s (rendering included).
    """

    time: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    ee_position: np.ndarray
    ee_quat: np.ndarray
    fingers: np.ndarray
    finger_target: np.ndarray
    objects: dict[str, np.ndarray]
    target: np.ndarray
    grasp_type: np.ndarray
    phase: np.ndarray
    policy_time: np.ndarray
    contact_events: list[ContactEvent] = field(default_factory=list)
    events: list[tuple[float, str]] = field(default_factory=list)
    grasp: GraspOutcome | None = None
    frames: list[np.ndarray] = field(default_factory=list)
    frame_times: list[float] = field(default_factory=list)
    rate_hz: float = 0.0
    timestep: float = 0.0
    wall_time: float = 0.0

    @property
    def duration(self) -> float:
        """Simulated time covered, s."""
        return len(self.time) / self.rate_hz if self.rate_hz else 0.0

    @property
    def realtime_factor(self) -> float:
        """Simulated time / wall time."""
        return self.duration / self.wall_time if self.wall_time > 0 else float("nan")


class LoopContext:
    """The episode loop's :class:`~graspds.sim.episode_context.EpisodeContext`: what
    perturbation events may act on (the scene, controllers, a kinematics copy), the
    external pushes in progress and the watches (conditions checked every control
    step)."""

    def __init__(self, scene: Scene, arm: ArmController, fingers: FingerController) -> None:
        self.scene, self.arm, self.fingers = scene, arm, fingers
        self.kinematics = Kinematics(scene)
        self.palm_body = int(scene.hand_bodies[0])
        self._pushes: list[tuple[np.ndarray, float]] = []
        self._watches: list[Callable[[EpisodeContext], str | None]] = []

    def watch(self, check: Callable[[EpisodeContext], str | None]) -> None:
        """Call ``check(ctx)`` at every later control step until it returns a
        description (an event that happened, logged in :attr:`Episode.events`); then it
        is dropped. For perturbations that wait for a condition, e.g. a first contact."""
        self._watches.append(check)

    def run_watches(self) -> list[str]:
        """One round of the watches: the descriptions of those that fired (and are
        dropped)."""
        fired, kept = [], []
        for check in self._watches:
            what = check(self)
            if what is None:
                kept.append(check)
            else:
                fired.append(what)
        self._watches = kept
        return fired

    def push(self, force: np.ndarray, until: float) -> None:
        """Apply ``force`` (3,) N to the palm body until simulation time ``until``."""
        self._pushes.append((force, until))

    def update_forces(self, t: float) -> None:
        """Write the pushes active at time ``t`` into ``xfrc_applied``."""
        self._pushes = [(f, u) for f, u in self._pushes if t < u - 1e-12]
        total = sum((f for f, _ in self._pushes), np.zeros(3))
        self.scene.data.xfrc_applied[self.palm_body, :3] = total


def run_episode(
    policy: Policy,
    scene: Scene,
    rate_hz: float = 100.0,
    duration: float = 5.0,
    perturbations: Sequence[Perturbation] = (),
    record: Recording | bool | None = None,
    *,
    mode: str = "ik",
    reset: bool = True,
    q0: np.ndarray | None = None,
    fingers0: np.ndarray | None = None,
    lift_test: bool = False,
    controller_options: dict | None = None,
) -> Episode:
    """Run ``policy`` in closed loop on ``scene``.

    Parameters
    ----------
    policy : object with ``step(state, dt) -> Command``
    scene : Scene
    rate_hz : float
        Control (policy) rate, Hz; ``1 / (rate_hz * timestep)`` must be an integer.
    duration : float
        Simulated time the policy runs, s.
    perturbations : sequence of Perturbation
        Scheduled events (any order).
    record : Recording, bool or None
        Capture frames (``True``: default :class:`Recording`).
    mode : {"ik", "impedance"}
        Arm control mode (:class:`~graspds.sim.control.ArmController`).
    reset : bool
        Reset the scene first (to ``q0``/``fingers0``, default home and open hand).
    lift_test : bool
        Append the lift test and judge the grasp of the target object.
    controller_options : dict, optional
        Keyword arguments for :class:`~graspds.sim.control.ArmController`.

    Returns
    -------
    Episode
    """
    if not callable(getattr(policy, "step", None)):
        raise ParameterError("policy must have a step(state, dt) -> Command method")
    if rate_hz <= 0 or duration <= 0:
        raise ParameterError(f"rate_hz={rate_hz} and duration={duration} must be > 0")
    h = scene.model.opt.timestep
    ratio = 1.0 / (rate_hz * h)
    nsub = int(round(ratio))
    if nsub < 1 or abs(ratio - nsub) > 1e-6:
        raise ParameterError(
            f"rate_hz={rate_hz} does not divide the physics rate {1 / h:g} Hz; choose "
            f"rate_hz = {1 / h:g} / k for an integer k"
        )
    if lift_test and scene.target is None:
        raise ParameterError("lift_test needs a target object in the scene")
    if reset:
        scene.reset(q0, fingers0)
    dt = 1.0 / rate_hz
    arm = ArmController(scene, mode, **(controller_options or {}))
    fingers = FingerController(scene)
    ctx = LoopContext(scene, arm, fingers)
    events = sorted(perturbations, key=lambda e: e.time)
    for event in events:
        if not isinstance(event, Perturbation):
            raise ParameterError(f"perturbations: {event!r} is not a Perturbation")
    if record is True:
        record = Recording()
    renderer = SceneRenderer(scene, record.width, record.height) if record else None
    frame_every = max(1, int(round(rate_hz / record.fps))) if record else 0

    n_policy = int(round(duration * rate_hz))
    n_lift = int(round(LIFT_DURATION * rate_hz)) if lift_test else 0
    n = n_policy + n_lift
    free = [name for name in scene.object_names if scene.handles[name].qpos_adr is not None]
    ep = Episode(
        time=np.empty(n), q=np.empty((n, 7)), qdot=np.empty((n, 7)),
        ee_position=np.empty((n, 3)), ee_quat=np.empty((n, 4)),
        fingers=np.empty((n, FINGER_DIM)), finger_target=np.empty((n, FINGER_DIM)),
        objects={name: np.empty((n, 7)) for name in free},
        target=np.empty(n, dtype=object), grasp_type=np.empty(n, dtype=object),
        phase=np.array(["policy"] * n_policy + ["lift"] * n_lift, dtype=object),
        policy_time=np.full(n, np.nan), rate_hz=rate_hz, timestep=h,
    )
    reader = StateReader(scene)
    m, d = scene.model, scene.data
    active: set[tuple[int, int]] = set()
    next_event = 0
    lift: LiftTest | None = None
    t_wall = _time.perf_counter()
    try:
        for k in range(n):
            t = d.time
            while next_event < len(events) and events[next_event].time <= t + 1e-9:
                event = events[next_event]
                ep.events.append((float(t), event.apply(ctx)))
                next_event += 1
            ep.events.extend((float(t), what) for what in ctx.run_watches())
            ctx.update_forces(t)
            mujoco.mj_step1(m, d)
            pairs = contact_pairs(scene)
            for kind, changed in (("begin", pairs - active), ("end", active - pairs)):
                for p, o in sorted(changed):
                    ep.contact_events.append(
                        ContactEvent(float(t), scene.parts[p], scene.object_names[o], kind))
            active = pairs
            state = reader.read(dt, pairs)
            if k == n_policy and lift_test:
                lift = LiftTest(state, scene.target)
            if lift is None:
                t0 = _time.perf_counter()
                command = policy.step(state, dt)
                ep.policy_time[k] = _time.perf_counter() - t0
                if not isinstance(command, Command):
                    raise ParameterError(
                        f"policy.step returned {type(command).__name__}, expected Command")
            else:
                command = lift.step(state, dt)
            arm.set_command(command)
            fingers.set_command(command, dt)
            ep.time[k] = t
            ep.q[k], ep.qdot[k] = state.q, state.qdot
            ep.ee_position[k], ep.ee_quat[k] = state.ee_position, state.ee_quat
            ep.fingers[k], ep.finger_target[k] = state.fingers, fingers.target
            for name in free:
                o = state.objects[name]
                ep.objects[name][k, :3], ep.objects[name][k, 3:] = o.position, o.quat
            ep.target[k], ep.grasp_type[k] = state.target, state.grasp_type
            if renderer is not None and k % frame_every == 0:
                ep.frames.append(renderer.render(record.view))
                ep.frame_times.append(float(t))
            arm.apply(h)
            mujoco.mj_step2(m, d)
            for _ in range(nsub - 1):
                mujoco.mj_step1(m, d)
                arm.apply(h)
                mujoco.mj_step2(m, d)
        ep.wall_time = _time.perf_counter() - t_wall
        if lift is not None:
            mujoco.mj_forward(m, d)
            ep.grasp = lift.outcome(scene)
    finally:
        if renderer is not None:
            renderer.close()
    return ep
