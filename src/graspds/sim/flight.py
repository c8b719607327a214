"""Free flight of a thrown object and where a robot hand can intercept it.

Prediction (thesis Sec. 2.4 / 3.5.4, after Kim et al. 2010, "catching objects in
flight"): a rigid body released with the pose ``(p_0, R_0)``, origin velocity ``v_0``
and world angular velocity ``omega_0`` flies under gravity ``g`` alone (no drag, no
contact). Its centre of mass ``c`` follows the parabola

    c(t) = c_0 + v_c0 t + g t^2 / 2,     v_c0 = v_0 + omega_0 x (R_0 r_c),

(``r_c`` the centre of mass in the body frame) and its rotation the torque-free Euler
equations in the principal frame, ``I wdot = (I w) x w``, ``Rdot = [omega]_x R``
(:func:`predict_flight`; with no inertia given, or a spherical one, ``omega`` stays
constant and ``R(t) = exp(omega_0 t) R_0`` exactly). The body origin is
``p(t) = c(t) - R(t) r_c``.

Interception (:func:`plan_interception`): of the predicted path sampled every ``dt``,
the catch point is the earliest sample inside the catch zone (an axis-aligned box, the
part of the workspace the arm can catch in; optionally only where the object is slower
than a hand can hold) that the hand can reach in time. The time
the hand needs is estimated from the arm's real joint-speed limits through the
Jacobian at the current configuration: moving the hand straight along the unit direction
``u`` needs joint rates ``s J^+ u`` (``J`` the linear Jacobian (3, n), ``J^+`` its
least-norm pseudo-inverse), so its fastest speed is

    s_max(u) = min_j  qdot_max_j / |(J^+ u)_j|          (:func:`max_hand_speed`),

and a distance ``d`` takes at least ``d / s_max(u)``. With joint acceleration limits
``qddot_max`` the hand's acceleration along ``u`` is bounded the same way,
``a_max(u) = min_j qddot_max_j / |(J^+ u)_j|``, and a start from rest
takes at least the time of the fastest speed-and-acceleration-limited profile,

    T(d) = d / s_max + s_max / (2 a_max)   if d >= s_max^2 / (2 a_max),
    T(d) = sqrt(2 d / a_max)               otherwise

(accelerate at ``a_max`` up to ``s_max``, then cruise; arriving at speed is allowed).
A sample at time ``t`` is reachable when ``T(d) + lead_time <= t``. This is an
estimate from the limits at the current configuration, not a proof either way: it
ignores the controller's lag and the orientation the hand must also reach (so a point
it calls reachable may be missed), and the change of ``J`` along the way and joint
rates other than the least-norm ones (a redundant arm could sometimes do better).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..geometry import exp_so3, matrix_to_quat, quat_to_matrix

GRAVITY = np.array([0.0, 0.0, -9.81])
"""Standard gravity (m/s^2, world frame, z up)."""


@dataclass(frozen=True)
class FlightState:
    """Pose and twist of a free body at one instant (world frame).

    Attributes
    ----------
    position : ndarray (3,)
        Body origin, m.
    quat : ndarray (4,)
        Orientation (w, x, y, z).
    linear_velocity : ndarray (3,)
        Velocity of the body origin, m/s.
    angular_velocity : ndarray (3,)
        World-frame angular velocity, rad/s.
    """

    position: np.ndarray
    quat: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray

    def __post_init__(self) -> None:
        for name, size in (("position", 3), ("quat", 4), ("linear_velocity", 3),
                           ("angular_velocity", 3)):
            value = np.asarray(getattr(self, name), float)
            if value.shape != (size,) or not np.all(np.isfinite(value)):
                raise ParameterError(f"FlightState.{name} must be a finite ({size},) array, "
                                     f"got {getattr(self, name)!r}")
            object.__setattr__(self, name, value)
        norm = float(np.linalg.norm(self.quat))
        if not np.isclose(norm, 1.0, atol=1e-6):
            raise ParameterError(f"FlightState.quat must be a unit quaternion, its norm is {norm:.6g}")


@dataclass(frozen=True)
class BodyInertia:
    """Mass distribution of a rigid body, as MuJoCo stores it.

    Attributes
    ----------
    principal : ndarray (3,)
        Principal moments of inertia, kg m^2 (``body_inertia``).
    frame_quat : ndarray (4,)
        Orientation of the principal frame in the body frame (``body_iquat``).
    com : ndarray (3,)
        Centre of mass in the body frame, m (``body_ipos``).
    """

    principal: np.ndarray
    frame_quat: np.ndarray = (1.0, 0.0, 0.0, 0.0)
    com: np.ndarray = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name, size in (("principal", 3), ("frame_quat", 4), ("com", 3)):
            value = np.asarray(getattr(self, name), float)
            if value.shape != (size,) or not np.all(np.isfinite(value)):
                raise ParameterError(f"BodyInertia.{name} must be a finite ({size},) array")
            object.__setattr__(self, name, value)
        if np.any(self.principal <= 0.0):
            raise ParameterError(f"BodyInertia.principal must be > 0, got {self.principal}")

    @classmethod
    def of_body(cls, model, body: int) -> BodyInertia:
        """The inertia of body ``body`` (id) of a compiled MuJoCo ``model``."""
        return cls(np.array(model.body_inertia[body]), np.array(model.body_iquat[body]),
                   np.array(model.body_ipos[body]))


@dataclass(frozen=True)
class Flight:
    """A predicted flight sampled at n times.

    Attributes
    ----------
    time : ndarray (n,)
        Time since the release, s.
    position, linear_velocity : ndarray (n, 3)
        Body origin (m) and its velocity (m/s), world.
    quat : ndarray (n, 4)
    angular_velocity : ndarray (n, 3)
        World frame, rad/s.
    """

    time: np.ndarray
    position: np.ndarray
    linear_velocity: np.ndarray
    quat: np.ndarray
    angular_velocity: np.ndarray

    def state(self, k: int) -> FlightState:
        """The predicted state at sample ``k``."""
        return FlightState(self.position[k], self.quat[k], self.linear_velocity[k],
                           self.angular_velocity[k])


def _euler_rate(w: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """Torque-free Euler equations in the principal frame: ``I^-1 ((I w) x w)``."""
    return np.cross(inertia * w, w) / inertia


def _rotations(R0: np.ndarray, omega0: np.ndarray, times: np.ndarray,
               inertia: BodyInertia | None, max_step: float) -> tuple[np.ndarray, np.ndarray]:
    """World rotations (n, 3, 3) and angular velocities (n, 3) at sorted ``times``."""
    n = times.size
    if inertia is None or np.ptp(inertia.principal) <= 1e-12 * np.max(inertia.principal):
        return np.array([exp_so3(omega0 * t) @ R0 for t in times]), np.tile(omega0, (n, 1))
    R_ip = quat_to_matrix(inertia.frame_quat)
    P = R0 @ R_ip  # principal frame in the world
    w = P.T @ omega0  # principal-frame components
    Rs, Ws = np.empty((n, 3, 3)), np.empty((n, 3))
    t = 0.0
    I = inertia.principal
    for k, t_k in enumerate(times):
        while t < t_k - 1e-15:
            h = min(max_step, t_k - t)
            # RK4 on w; the rotation advances by the midpoint rate (second order, and the
            # exponential keeps it orthonormal).
            k1 = _euler_rate(w, I)
            k2 = _euler_rate(w + 0.5 * h * k1, I)
            k3 = _euler_rate(w + 0.5 * h * k2, I)
            k4 = _euler_rate(w + h * k3, I)
            w_mid = w + 0.5 * h * k1
            P = P @ exp_so3(w_mid * h)
            w = w + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
            t += h
        Rs[k] = P @ R_ip.T
        Ws[k] = P @ w
    return Rs, Ws


def predict_flight(state: FlightState, times, gravity=GRAVITY, inertia: BodyInertia | None = None,
                   max_step: float = 1e-3) -> Flight:
    """Ballistic flight of a rigid body from ``state`` (module docstring).

    Parameters
    ----------
    state : FlightState
        The body at the release (time 0).
    times : array-like (n,)
        Times since the release, s, >= 0 and increasing.
    gravity : array-like (3,) or float
        Gravity vector (m/s^2, world); a float ``g`` means ``(0, 0, -g)``.
    inertia : BodyInertia, optional
        The body's inertia; ``None``: constant angular velocity (exact for a spherical
        inertia or a spin about a principal axis), centre of mass at the origin.
    max_step : float
        Largest integration step of the rotation, s.

    Returns
    -------
    Flight
    """
    t = np.asarray(times, float).ravel()
    if t.size == 0 or np.any(t < 0) or np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)):
        raise ParameterError("predict_flight: times must be finite, >= 0 and increasing")
    g = np.array([0.0, 0.0, -float(gravity)]) if np.ndim(gravity) == 0 else np.asarray(gravity, float)
    if g.shape != (3,):
        raise ParameterError(f"predict_flight: gravity must be a float or a (3,) vector, got {gravity!r}")
    if max_step <= 0:
        raise ParameterError(f"predict_flight: max_step={max_step} must be > 0 s")
    R0 = quat_to_matrix(state.quat)
    com = np.zeros(3) if inertia is None else inertia.com
    r0 = R0 @ com
    c0 = state.position + r0
    vc0 = state.linear_velocity + np.cross(state.angular_velocity, r0)
    c = c0 + vc0 * t[:, None] + 0.5 * g * t[:, None] ** 2
    vc = vc0 + g * t[:, None]
    Rs, W = _rotations(R0, state.angular_velocity, t, inertia, max_step)
    r = Rs @ com
    return Flight(t, c - r, vc - np.cross(W, r), matrix_to_quat(Rs), W)


def fall_time(drop: np.ndarray | float, gravity: float) -> np.ndarray | float:
    """Time (s) an object released at rest takes to fall ``drop`` m: ``sqrt(2 drop / g)``
    (0 for ``drop <= 0``); the vertical case of :func:`predict_flight`."""
    return np.sqrt(2.0 * np.maximum(drop, 0.0) / gravity)


def travel_time(distance: float, max_speed: float, max_acceleration: float = float("inf")) -> float:
    """Least time (s) to move ``distance`` m from rest with speed and acceleration
    bounds ``max_speed`` (m/s) and ``max_acceleration`` (m/s^2), arriving at any speed
    (module docstring)."""
    if distance <= 0.0:
        return 0.0
    if not np.isfinite(max_acceleration):
        return distance / max_speed
    ramp = max_speed * max_speed / (2.0 * max_acceleration)
    if distance >= ramp:
        return distance / max_speed + max_speed / (2.0 * max_acceleration)
    return float(np.sqrt(2.0 * distance / max_acceleration))


def max_hand_speed(jacobian: np.ndarray, direction: np.ndarray, joint_speed_limit: np.ndarray) -> float:
    """Fastest speed (m/s) of a straight hand motion along ``direction`` (3,) that keeps
    every joint rate within ``joint_speed_limit`` (n,) rad/s, with the linear Jacobian
    ``jacobian`` (3, n) m/rad: ``min_j qdot_max_j / |(J^+ u)_j|`` (module docstring).
    ``inf`` for a zero direction."""
    u = np.asarray(direction, float)
    norm = float(np.linalg.norm(u))
    if norm == 0.0:
        return float("inf")
    rates = np.abs(np.linalg.pinv(np.asarray(jacobian, float)) @ (u / norm))
    with np.errstate(divide="ignore"):
        return float(np.min(np.where(rates > 0, np.asarray(joint_speed_limit, float) / rates, np.inf)))


@dataclass(frozen=True)
class CatchZone:
    """Axis-aligned box (world, m) in which the arm catches: ``lower <= p <= upper``."""

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(lo < hi):
            raise ParameterError(f"CatchZone: lower {self.lower!r} must be below upper {self.upper!r} "
                                 "in x, y and z ((3,) each)")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (n, 3) lies in the box, (n,) bool."""
        P = np.asarray(points, float)
        return np.all((P >= self.lower) & (P <= self.upper), axis=-1)


@dataclass(frozen=True)
class Interception:
    """Where and when a hand meets a predicted flight (:func:`plan_interception`).

    Attributes
    ----------
    state : FlightState or None
        The object's predicted state at the catch (None if its path never enters the
        zone).
    time : float
        Catch time after the release, s: the time the arm had (nan if never in the zone).
    reachable : bool
        Whether the hand can be there in time (within the joint-speed bound).
    time_needed : float
        Lower bound (s) of the hand's travel to the catch point, ``lead_time`` included.
    entry_time : float
        When the path first enters the zone, s (nan if never).
    grasp_index : int
        The grasp point (of those given) the bound was met for (-1 if never in the zone).
    """

    state: FlightState | None
    time: float
    reachable: bool
    time_needed: float
    entry_time: float
    grasp_index: int


def plan_interception(release: FlightState, zone: CatchZone, hand_position, jacobian,
                      joint_speed_limit, *, joint_acceleration_limit=None, gravity=GRAVITY, grasp_points=None,
                      inertia: BodyInertia | None = None, lead_time: float = 0.0,
                      max_object_speed: float = float("inf"), dt: float = 0.005,
                      horizon: float = 2.0) -> Interception:
    """The catch point and time of a thrown object (module docstring).

    Parameters
    ----------
    release : FlightState
        The object at the release (time 0).
    zone : CatchZone
        Where the object may be caught (its origin must be inside).
    hand_position : array-like (3,)
        The hand point that must meet a grasp point, m (world, now).
    jacobian : array-like (3, n)
        Linear Jacobian of that hand point at the arm's current configuration, m/rad.
    joint_speed_limit : array-like (n,)
        The arm's joint-speed limits, rad/s.
    joint_acceleration_limit : array-like (n,), optional
        The arm's joint-acceleration limits, rad/s^2 (default: none, speed bound only).
    gravity : array-like (3,) or float
        See :func:`predict_flight`.
    grasp_points : array-like (k, 3), optional
        Grasp points in the object frame (m); the hand may meet any of them (default:
        the origin).
    inertia : BodyInertia, optional
        See :func:`predict_flight`.
    lead_time : float
        Time (s) the hand must be at the grasp point before the object is (e.g. the
        fingers' pre-closing).
    max_object_speed : float
        Only samples where the object flies at most this fast (m/s) count as in the zone
        (a hand that cannot hold an object arriving faster; default: any speed).
    dt, horizon : float
        Sampling step and length (s) of the predicted path.

    Returns
    -------
    Interception
        The earliest reachable in-zone sample; if none is reachable, the in-zone sample
        of smallest shortfall ``time_needed - time`` (``reachable=False``).
    """
    if dt <= 0 or horizon <= dt:
        raise ParameterError(f"plan_interception: need 0 < dt < horizon, got dt={dt}, horizon={horizon}")
    if lead_time < 0 or not max_object_speed > 0:
        raise ParameterError(f"plan_interception: lead_time={lead_time} must be >= 0 s and "
                             f"max_object_speed={max_object_speed} > 0 m/s")
    J = np.asarray(jacobian, float)
    limit = np.asarray(joint_speed_limit, float)
    if J.ndim != 2 or J.shape[0] != 3 or limit.shape != (J.shape[1],) or np.any(limit <= 0):
        raise ParameterError(f"plan_interception: jacobian must be (3, n) and joint_speed_limit (n,) > 0; "
                             f"got {J.shape} and {limit.shape}")
    G = np.zeros((1, 3)) if grasp_points is None else np.asarray(grasp_points, float).reshape(-1, 3)
    hand = np.asarray(hand_position, float)
    flight = predict_flight(release, np.arange(0.0, horizon + 0.5 * dt, dt), gravity, inertia)
    slow = np.linalg.norm(flight.linear_velocity, axis=1) <= max_object_speed
    inside = np.flatnonzero(zone.contains(flight.position) & slow)
    if inside.size == 0:
        return Interception(None, float("nan"), False, float("nan"), float("nan"), -1)
    R = quat_to_matrix(flight.quat[inside])
    points = flight.position[inside, None, :] + np.einsum("nij,kj->nki", R, G)  # (n, k, 3)
    offsets = points - hand
    dist = np.linalg.norm(offsets, axis=-1)
    acc_limit = (None if joint_acceleration_limit is None
                 else np.asarray(joint_acceleration_limit, float))
    if acc_limit is not None and (acc_limit.shape != limit.shape or np.any(acc_limit <= 0)):
        raise ParameterError(f"plan_interception: joint_acceleration_limit must be ({J.shape[1]},) > 0")
    needed = np.array([[travel_time(d, max_hand_speed(J, o, limit),
                                    float("inf") if acc_limit is None else max_hand_speed(J, o, acc_limit))
                        for d, o in zip(drow, orow)] for drow, orow in zip(dist, offsets)]) + lead_time
    best = needed.argmin(axis=1)
    need = needed[np.arange(inside.size), best]
    t = flight.time[inside]
    ok = np.flatnonzero(need <= t)
    i = int(ok[0]) if ok.size else int(np.argmin(need - t))
    k = int(inside[i])
    return Interception(flight.state(k), float(t[i]), bool(ok.size), float(need[i]),
                        float(flight.time[inside[0]]), int(best[i]))
