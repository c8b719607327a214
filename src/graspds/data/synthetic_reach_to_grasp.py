"""Synthetic human-like reach-to-grasp demonstrations, with optional target switches.

There is no public human reach-to-grasp data set with perturbations, so this module
generates demonstrations with the features thesis Sec. 2.5.2 reports for human
subjects (and Sec. 2.3.2 recalls from the literature), in SI units and robot-like
magnitudes. Everything is drawn from ``random_state``.

Hand transport (minimum jerk)
    A movement is a start position plus a sum of minimum-jerk segments
    ``d_k m((t - t_k) / D_k)``, ``m(u) = 10 u^3 - 15 u^4 + 6 u^5`` (``u`` clipped to
    [0, 1]; Flash and Hogan 1985), so position, velocity and acceleration are smooth
    and the hand starts and stops at rest. Without an approach axis one segment brings
    the start ``x0`` to the grasp point 0 in ``D`` seconds (straight line, bell-shaped
    speed, peak at ``D / 2``). With an approach axis ``a`` (unit vector in the object
    frame, the direction the hand moves in at the end, e.g. ``(0, 0, -1)``: from
    above) two overlapping segments go through the pre-grasp point ``p = -h a``
    (``h = approach_distance``): ``x0 -> p`` over ``[0, 0.75 D]`` and ``p -> 0`` over
    ``[0.4 D, D]``; the last quarter of the motion runs exactly along ``a``.

Fingers (biphasic aperture coupled to the hand's progress)
    The hand's progress ``P(t)`` is its arc length travelled over the path length
    (0 at the start, 1 at the grasp, monotone) and its phase is
    ``phi(t) = m^{-1}(P(t))`` (:func:`hand_phase`; for a straight minimum-jerk reach
    ``phi = t / D``, otherwise a monotone re-timing of the progress that spreads the
    end of the motion, where the hand covers little ground). Each finger joint ``j``
    (normalised curl, 0 open, 1 closed) is the piecewise minimum-jerk profile of the
    phase::

        g_j(phi) = r_j + (o_j - r_j) m(phi / phi*)                 phi <= phi*  (opening)
        g_j(phi) = o_j + (c_j - o_j) m((phi - phi*) / (1 - phi*))  phi >  phi*  (closing)

    from the rest posture ``r`` through the maximum aperture ``o`` (smallest curls) to
    the grasp posture ``c``. ``phi*`` is the phase at the time of peak aperture
    ``t* = t_v + lag D``, a subject-specific ``lag`` after the time ``t_v`` of peak
    hand speed: a wide opening that peaks after peak hand velocity, then a slower
    closure that ends with the hand (Sec. 2.2, 2.3.2). ``g`` is C2 and the fingers
    are at rest at both ends; as a function of the hand's distance to the target the
    curl tends to the grasp linearly.

Orientation (optional, hand_dim 3)
    ``o(t) = o_0 (1 - P(t))``: the rotation vector of ``R_grasp^T R_hand`` decays to 0
    with the hand's progress (a geodesic rotation about a fixed axis), ``o_0`` drawn
    around ``start_orientation``.

Subjects
    Demo ``i`` belongs to subject ``i % n_subjects``. Each subject has a mean duration
    (uniform in ``duration``), a peak-aperture lag (uniform in ``peak_lag``) and a
    maximum aperture (``open_posture`` plus a Gaussian offset of sd
    ``aperture_spread``, the same for every joint); each demo jitters the duration by
    a relative Gaussian of sd ``duration_jitter`` and draws its start around
    ``start_mean`` (isotropic Gaussian, sd ``start_spread``).

Target switches (Sec. 2.5.2, Fig. 2.1(b), Figs. 2.9-2.11)
    In a perturbed demo the hand first reaches for target A, located at
    ``switch_offset`` in the frame of the final target B; its start is drawn around
    ``start_mean`` relative to A, so before the switch it is an unperturbed reach for
    A. At ``T_p`` the target jumps to B and the hand re-aims by superposition of one
    more reach by ``-switch_offset`` (through B's pre-grasp point if there is an
    approach axis) that starts at ``T_p`` and lasts ``D_2 = switch_duration D``
    (Flash and Henis 1991); it arrives at ``T_end = max(D, T_p + D_2)``. The fingers
    follow ``g`` of the phase towards A until ``T_p``; ``switch_fingers`` selects
    what they do next. ``vbar`` is the mean hand speed over ``[0, T_p]`` (m/s).

    ``"reset"`` (default; the thesis' own description): "the fingers first 'reset'
    to a location that corresponds to the expected location for the fingers given
    the new hand-target distance. Once reset, fingers and hand resume their usual
    coupled hand-finger dynamics". The expected posture is the unperturbed
    distance-to-fingers mapping of the demo, ``f_exp(t) = g(phi_A(||x(t)||))``:
    ``phi_A(r)`` is the phase at which the planned reach for A was ``r`` from A
    (its distance to A made non-increasing and interpolated; for a straight reach
    of length ``L``, ``phi_A(r) = m^{-1}(1 - r / L)``, clipped to [0, 1]), so
    ``f_exp`` is exactly the posture an unperturbed reach of this demo has at the
    hand's distance to B. For ``reaction_time`` after ``T_p`` the fingers keep
    their plan for A; then every joint follows the first-order lag::

        df/dt = k (f_exp(t) - f),   k = clip(k_0 + k_1 vbar + N(0, sd_k), k_lo, k_hi)

    (1/s; ``(k_0, k_1) = reset_rate``, default (8, -30); ``sd_k =
    reset_rate_noise``, default 0.3; ``(k_lo, k_hi) = reset_rate_range``, default
    (0.5, 30)): the fingers move towards the expected (wider) posture, reopen until
    they meet it (the curl turning point, where ``f = f_exp``) and are then pulled
    along with it while the hand closes in. ``k_1 < 0``: the faster the hand before
    the switch, the slower the reset and, as ``f_exp`` starts closing before the
    fingers reach it, the smaller the reopening (Fig. 2.11(a)); a larger ``k``
    reopens both faster (the peak speed ``k (f - f_exp)`` is at the onset) and
    further (Fig. 2.11(b)). Once a joint has met its expected posture the usual
    coupling resumes: from there it follows the same lag with ``k = resume_rate``
    (default 10 /s, i.e. it tracks the unperturbed mapping with a ~0.1 s lag, so
    the post-switch fingers stay in the envelope of the unperturbed demos,
    Fig. 2.10); ``resume_rate=None`` keeps the reset rate to the end (a single
    lag, as the CDS finger slave; the fingers then close late, and a small ``k``
    holds the hand at the grasp for seconds). The velocity is continuous at the resumption
    (``f = f_exp`` there) and jumps at the onset, as the CDS slave's does when its
    inferred posture jumps. The lag is integrated exactly (the exponential update
    of a target linear between sub-steps, :data:`RESET_SUBSTEPS` per sample), so
    curls stay in [0, 1]. After the hand has arrived it holds still at the grasp
    and the demo is extended until every joint is within :data:`RESET_END_TOL`
    (0.001 curl) of the grasp posture (exactly, with the closed-form decay).

    ``"amplitude"``: a scripted reopening. If they were closing, the fingers stop
    within ``reaction_time`` (a quintic that continues their curl and velocity and
    ends at rest ``v_0 reaction_time / 2`` further), reopen: the mean curl
    ``fbar = mean_j f_j`` falls by the amplitude ``A`` (every joint by ``A w_j``,
    ``w_j = (c_j - o_j) / mean_k (c_k - o_k)``) along a minimum-jerk move of
    duration ``D_r = 1.875 A / S``, whose peak speed is ``S``; and close to the grasp
    posture in step with the hand, ``f(t) = f_min + (c - f_min) m(q(t))``, ``q`` the
    phase of the hand's remaining path. (Fingers still opening at ``T_p`` go
    straight into the reopening with a quintic of the same duration.) Amplitude and
    speed follow the linear relations of thesis Fig. 2.11 (a) and (b)::

        A = a_0 + a_1 vbar + N(0, sd_A)
        S = s_0 + s_1 A    + N(0, sd_S)    (curl, curl/s)

    with ``(a_0, a_1) = reopen_amplitude`` (default (0.25, -0.6); ``a_1 < 0``: the
    faster the hand, the less the fingers reopen), ``(s_0, s_1) = reopen_speed``
    (default (0.2, 4.0); ``s_1 > 0``: the faster the fingers reopen, the larger the
    amplitude) and ``(sd_A, sd_S) = reopen_noise``. The fingers reopen towards, never
    past, the aperture that fits the new distance (the closing branch of ``g`` at the
    phase of a reach of the same length that is ``||x(T_p)||`` from its target): ``A``
    is capped by it, raised to at least 0.01 (the fingers always reopen) and capped
    so that curls stay >= 0; ``D_r`` is kept in ``[0.02 s, (T_end - T_p) / 2]``. With
    the default parameters (switches at 75-90 % of the reach, in the closing phase)
    no cap binds, and :func:`graspds.data.reach_grasp_demos.reopening_stats` measures
    ``vbar``, ``A`` and ``S`` back from the demos (exactly without sensor noise), so
    a linear regression recovers the coefficients. This reopening is much smaller
    than the reset's, which a CDS fitted on unperturbed demos (it infers the expected
    posture for the new distance) does not reproduce.

    Each switch draws two N(0, 1) numbers in either model (the reset model uses the
    first), so a seed gives the same hands and switch times in both.
    Perturbed demos are expressed in the frame of B and carry ``T_p``.

Sensor noise
    Independent Gaussian noise of sd ``hand_noise`` (m), ``finger_noise`` (curl) and
    ``orientation_noise`` (rad) on every sample, including the last (noisy curls may
    leave [0, 1] by a few sd), from child generators seeded per demo and channel
    from the main stream (so no draw depends on a demo's length); velocities are
    finite differences of the noisy hand positions (:meth:`Demo.from_positions`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import lfilter

from ..errors import ParameterError
from .demo import Demo
from .demoset import DemoSet
from .reach_grasp_demos import FINGERS, ORIENTATION, ReachGraspDemoSet

APPROACH_FIRST_END = 0.75
"""End of the segment to the pre-grasp point, as a fraction of the duration."""

APPROACH_SECOND_START = 0.4
"""Start of the segment from the pre-grasp point to the grasp, fraction of the duration."""

MIN_AMPLITUDE = 0.01
"""Smallest reopening amplitude (curl): the fingers always reopen (Sec. 2.5.2)."""

MIN_REOPEN_DURATION = 0.02
"""Shortest reopening phase, s."""

RESET_SUBSTEPS = 10
"""Sub-steps per sample of the reset lag (exact for a target linear between sub-steps)."""

RESET_END_TOL = 1e-3
"""Reset model: the demo ends once every finger joint is this close to the grasp, curl."""

MIN_JERK_PEAK = 1.875
"""Peak of ``m'(u)``: a minimum-jerk move of size ``A`` in ``D`` s peaks at ``1.875 A / D``."""

_DEFAULT_START = {1: (0.4,), 2: (-0.3, 0.25), 3: (-0.3, 0.2, 0.25)}
_DEFAULT_OFFSET = {1: (0.15,), 2: (0.0, 0.2), 3: (0.0, 0.2, 0.0)}


def min_jerk(u: ArrayLike, order: int = 0) -> np.ndarray:
    """The minimum-jerk profile ``m(u) = 10 u^3 - 15 u^4 + 6 u^5`` or a derivative.

    Parameters
    ----------
    u : array_like
        Normalised time; clipped to [0, 1] (``m = 0`` before, 1 after, derivatives 0).
    order : {0, 1, 2}
        Derivative order with respect to ``u``.

    Returns
    -------
    ndarray, shape of ``u``
    """
    u = np.asarray(u, dtype=np.float64)
    inside = (u > 0.0) & (u < 1.0)
    v = np.clip(u, 0.0, 1.0)
    if order == 0:
        return v**3 * (10.0 - 15.0 * v + 6.0 * v**2)
    if order == 1:
        return np.where(inside, 30.0 * v**2 * (1.0 - v) ** 2, 0.0)
    if order == 2:
        return np.where(inside, 60.0 * v * (1.0 - v) * (1.0 - 2.0 * v), 0.0)
    raise ParameterError(f"min_jerk: order must be 0, 1 or 2, got {order}")


@dataclass(frozen=True)
class _Segment:
    start: float
    duration: float
    displacement: np.ndarray


def _hand(t: np.ndarray, x0: np.ndarray, segments: Sequence[_Segment], order: int) -> np.ndarray:
    """Position (order 0) or velocity (order 1) of a segment sum, (n, d)."""
    out = np.zeros((t.shape[0], x0.shape[0])) + (x0 if order == 0 else 0.0)
    for seg in segments:
        u = (t - seg.start) / seg.duration
        out += np.outer(min_jerk(u, order) / seg.duration**order, seg.displacement)
    return out


_PHASE_GRID = np.linspace(0.0, 1.0, 20001)


def hand_phase(progress: ArrayLike) -> np.ndarray:
    """The inverse of the minimum-jerk profile: ``phi`` with ``m(phi) = progress``.

    For a single straight minimum-jerk reach the hand's progress (path fraction) is
    ``m(t / D)``, so its phase is the normalised time ``t / D``; for other paths it
    is a monotone re-timing of the progress that spreads the end of the motion (where
    the hand covers little ground) as a human's fingers do.

    Parameters
    ----------
    progress : array_like
        Path fractions, clipped to [0, 1].

    Returns
    -------
    ndarray, shape of ``progress``
        Phases in [0, 1] (interpolated in a table of 20001 points).
    """
    return np.interp(np.clip(progress, 0.0, 1.0), min_jerk(_PHASE_GRID), _PHASE_GRID)


def _arc_length(t: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Cumulative trapezoid integral of the speed, (n,), 0 at ``t[0]``."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])


def _profile(p: np.ndarray, rest: np.ndarray, opened: np.ndarray, grasp: np.ndarray,
             p_peak: float, order: int = 0) -> np.ndarray:
    """Biphasic finger profile ``g`` of the phase ``p`` (module docstring), or dg/dp, (n, d_f)."""
    p = np.atleast_1d(p)[:, None]
    first = p <= p_peak
    u1 = p / p_peak
    u2 = (p - p_peak) / (1.0 - p_peak)
    scale1, scale2 = p_peak**-order, (1.0 - p_peak) ** -order
    m1, m2 = min_jerk(u1, order) * scale1, min_jerk(u2, order) * scale2
    base1, base2 = (rest, opened) if order == 0 else (0.0, 0.0)
    return np.where(first, base1 + (opened - rest) * m1, base2 + (grasp - opened) * m2)


def _quintic(f0: np.ndarray, v0: np.ndarray, f1: np.ndarray, duration: float,
             tau: np.ndarray) -> np.ndarray:
    """Quintic from curl ``f0``, velocity ``v0`` and zero acceleration to ``f1`` at rest.

    ``tau`` in [0, 1] is the normalised time over ``duration`` s; returns (n, d_f).
    """
    c0, c1 = f0, v0 * duration
    lhs = np.array([[1.0, 1.0, 1.0], [3.0, 4.0, 5.0], [6.0, 12.0, 20.0]])
    rhs = np.stack([f1 - c0 - c1, -c1, np.zeros_like(c1)])
    c3, c4, c5 = np.linalg.solve(lhs, rhs)
    tau = tau[:, None]
    return c0 + c1 * tau + c3 * tau**3 + c4 * tau**4 + c5 * tau**5


def _vector(value, n: int, name: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number or a ({n},) array, got {value!r}") from None
    arr = np.full(n, float(arr)) if arr.ndim == 0 else arr
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a finite number or a ({n},) array, got {value!r}")
    return arr


def _pair(value, name: str, positive: bool = False,
          increasing: bool = False) -> tuple[float, float]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a pair of finite numbers, got {value!r}") from None
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a pair of finite numbers, got {value!r}")
    if positive and np.any(arr < 0):
        raise ParameterError(f"{name} must be >= 0, got {value!r}")
    if increasing and not arr[0] <= arr[1]:
        raise ParameterError(f"{name} must be a (low, high) range with low <= high, got {value!r}")
    return float(arr[0]), float(arr[1])


def _nonneg(value, name: str) -> float:
    if not (isinstance(value, (int, float, np.integer, np.floating)) and value >= 0):
        raise ParameterError(f"{name} must be a number >= 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class _AmplitudeModel:
    """Post-switch fingers reopening by the Fig. 2.11 lines (``switch_fingers="amplitude"``)."""

    amplitude: tuple[float, float]
    speed: tuple[float, float]
    noise: tuple[float, float]


@dataclass(frozen=True)
class _ResetModel:
    """Post-switch fingers lagging to the expected posture (``switch_fingers="reset"``)."""

    rate: tuple[float, float]
    noise: float
    bounds: tuple[float, float]
    resume: float | None


@dataclass(frozen=True)
class _Switch:
    """A demo's target switch: ``T_p`` (s), reaction time (s), finger model, two N(0, 1) draws."""

    t_p: float
    reaction: float
    model: _AmplitudeModel | _ResetModel
    z: np.ndarray


@dataclass(frozen=True)
class _Subject:
    duration: float
    lag: float
    opened: np.ndarray


@dataclass(frozen=True)
class _Postures:
    """Finger curls (n_fingers,) at the grasp, at rest and at maximum aperture."""

    grasp: np.ndarray
    rest: np.ndarray
    opened: np.ndarray


@dataclass(frozen=True)
class _Spread:
    """Trial-to-trial sds: start (m), relative duration, aperture (curl), start
    orientation (rad)."""

    start: float
    duration: float
    aperture: float
    orientation: float


@dataclass(frozen=True)
class _SensorNoise:
    """Sensor noise sds: hand (m), fingers (curl), orientation (rad)."""

    hand: float
    fingers: float
    orientation: float


@dataclass(frozen=True)
class _Schedule:
    """When demos switch target: a drawn ``T_p / D`` window with a probability, or given
    per-demo times; the re-aiming reach's duration as a fraction of ``D``."""

    probability: float
    times: Sequence[float | None] | None
    window: tuple[float, float]
    duration: float


@dataclass(frozen=True)
class _GeneratorSettings:
    """Validated settings of one :func:`synthetic_reach_to_grasp` call (its parameters,
    grouped; units as there)."""

    n_demos: int
    hand_dim: int
    n_subjects: int
    start: np.ndarray
    offset: np.ndarray
    pre_grasp: np.ndarray | None
    postures: _Postures
    duration: tuple[float, float]
    peak_lag: tuple[float, float]
    sample_rate: float
    schedule: _Schedule
    finger_model: _AmplitudeModel | _ResetModel
    reaction: float
    orientation_channel: bool
    start_orientation: np.ndarray
    grasp_quat: ArrayLike | None
    spread: _Spread
    noise: _SensorNoise


def _check_counts(n_demos, hand_dim, n_fingers, n_subjects, orientation) -> None:
    if not isinstance(n_demos, (int, np.integer)) or n_demos < 1:
        raise ParameterError(f"n_demos must be an int >= 1, got {n_demos!r}")
    if hand_dim not in (1, 2, 3):
        raise ParameterError(f"hand_dim must be 1, 2 or 3, got {hand_dim!r}")
    for name, value in (("n_fingers", n_fingers), ("n_subjects", n_subjects)):
        if not isinstance(value, (int, np.integer)) or value < 1:
            raise ParameterError(f"{name} must be an int >= 1, got {value!r}")
    if orientation and hand_dim != 3:
        raise ParameterError("orientation=True needs hand_dim=3 (a rotation of a 3-D hand)")


def _postures(grasp_posture, rest_posture, open_posture, n_fingers: int) -> _Postures:
    grasp = _vector(grasp_posture, n_fingers, "grasp_posture")
    rest = _vector(rest_posture, n_fingers, "rest_posture")
    opened = _vector(open_posture, n_fingers, "open_posture")
    for name, arr in (("grasp_posture", grasp), ("rest_posture", rest), ("open_posture", opened)):
        if np.any(arr < 0) or np.any(arr > 1):
            raise ParameterError(f"{name} must hold curls in [0, 1], got {arr}")
    if np.any(opened >= rest) or np.any(opened >= grasp):
        raise ParameterError(
            "open_posture (maximum aperture) must be below rest_posture and grasp_posture "
            f"for every joint (curl 0 is open), got open {opened}, rest {rest}, grasp {grasp}"
        )
    return _Postures(grasp, rest, opened)


def _pre_grasp(approach, approach_distance, hand_dim: int) -> np.ndarray | None:
    """The pre-grasp point ``-h a`` (3,) m of the approach axis ``a``, or None."""
    if approach is None:
        return None
    if hand_dim != 3:
        raise ParameterError("approach needs hand_dim=3")
    axis = _vector(approach, 3, "approach")
    if np.linalg.norm(axis) == 0:
        raise ParameterError("approach must be a non-zero (3,) vector")
    return -_nonneg(approach_distance, "approach_distance") * axis / np.linalg.norm(axis)


def _time_ranges(duration, peak_lag,
                 switch_window) -> tuple[tuple[float, float], tuple[float, float],
                                         tuple[float, float]]:
    dur = _pair(duration, "duration", positive=True, increasing=True)
    if dur[0] <= 0:
        raise ParameterError(f"duration must be a range of positive times, got {duration!r}")
    lag = _pair(peak_lag, "peak_lag", positive=True, increasing=True)
    window = _pair(switch_window, "switch_window", positive=True, increasing=True)
    if not (0 < window[0] and window[1] < 1):
        raise ParameterError(f"switch_window must lie inside (0, 1), got {switch_window!r}")
    return dur, lag, window


def _finger_model(switch_fingers, reset_rate, reset_rate_noise, reset_rate_range, resume_rate,
                  reopen_amplitude, reopen_speed,
                  reopen_noise) -> _AmplitudeModel | _ResetModel:
    """The post-switch finger model named by ``switch_fingers`` (module docstring)."""
    amplitude_model = _AmplitudeModel(_pair(reopen_amplitude, "reopen_amplitude"),
                                      _pair(reopen_speed, "reopen_speed"),
                                      _pair(reopen_noise, "reopen_noise", positive=True))
    rate_lo, rate_hi = _pair(reset_rate_range, "reset_rate_range", positive=True, increasing=True)
    if rate_lo <= 0:
        raise ParameterError(f"reset_rate_range must be a range of rates > 0 (1/s), got "
                             f"{reset_rate_range!r}")
    if resume_rate is not None and not (
            isinstance(resume_rate, (int, float, np.integer, np.floating)) and resume_rate > 0):
        raise ParameterError(f"resume_rate must be None or a rate > 0 (1/s), got {resume_rate!r}")
    reset_model = _ResetModel(_pair(reset_rate, "reset_rate"),
                              _nonneg(reset_rate_noise, "reset_rate_noise"), (rate_lo, rate_hi),
                              None if resume_rate is None else float(resume_rate))
    models = {"reset": reset_model, "amplitude": amplitude_model}
    if not isinstance(switch_fingers, str) or switch_fingers not in models:
        raise ParameterError(
            f"switch_fingers must be 'reset' or 'amplitude', got {switch_fingers!r}")
    return models[switch_fingers]


def _schedule(switch_probability, switch_times, window, switch_duration, sample_rate,
              n_demos: int) -> _Schedule:
    if not (isinstance(sample_rate, (int, float, np.integer, np.floating)) and sample_rate > 0):
        raise ParameterError(f"sample_rate must be > 0, got {sample_rate!r}")
    if not (isinstance(switch_duration, (int, float, np.integer, np.floating))
            and switch_duration > 0):
        raise ParameterError(f"switch_duration must be > 0, got {switch_duration!r}")
    if not 0 <= switch_probability <= 1:
        raise ParameterError(f"switch_probability must be in [0, 1], got {switch_probability!r}")
    if switch_times is not None and len(switch_times) != n_demos:
        raise ParameterError(
            f"switch_times has {len(switch_times)} entries for {n_demos} demos; give one per "
            "demo (None for an unperturbed one)"
        )
    return _Schedule(switch_probability, switch_times, window, switch_duration)


def _reaction(reaction_time) -> float:
    reaction = _nonneg(reaction_time, "reaction_time")
    if reaction == 0:
        raise ParameterError("reaction_time must be > 0 (the closing fingers need time to stop)")
    return reaction


def _draw_subjects(rng: np.random.Generator, s: _GeneratorSettings) -> list[_Subject]:
    """Each subject's mean duration, peak-aperture lag and maximum aperture."""
    p = s.postures
    return [
        _Subject(
            duration=float(rng.uniform(*s.duration)),
            lag=float(rng.uniform(*s.peak_lag)),
            opened=np.clip(p.opened + rng.normal(0.0, s.spread.aperture), 0.0,
                           np.minimum(p.rest, p.grasp) - 1e-3),
        )
        for _ in range(s.n_subjects)
    ]


def _draw_switch_time(rng: np.random.Generator, s: _GeneratorSettings, i: int,
                      total: float) -> float | None:
    """Demo ``i``'s switch time ``T_p`` (s) or None: drawn, or given and checked."""
    sched = s.schedule
    if sched.times is None:
        return total * rng.uniform(*sched.window) if rng.random() < sched.probability else None
    t_p = sched.times[i]
    if t_p is not None and not 0 < t_p < total:
        raise ParameterError(
            f"switch_times[{i}] = {t_p!r} s is outside (0, {total:.3g}) s, the duration "
            f"drawn for demo {i}; use earlier switch times or a longer duration range"
        )
    return t_p


def _sensed_demo(rng: np.random.Generator, s: _GeneratorSettings, t, x, f, o) -> Demo:
    """The demo as a sensor records it: noise from child streams, one per channel (so no
    draw depends on the length of another channel or demo); velocities from the noisy
    positions."""
    noise = [np.random.default_rng(seed) for seed in rng.integers(2**63, size=3)]
    x = x + noise[0].normal(0.0, s.noise.hand, x.shape)
    channels = {FINGERS: f + noise[1].normal(0.0, s.noise.fingers, f.shape)}
    if o is not None:
        channels[ORIENTATION] = o + noise[2].normal(0.0, s.noise.orientation, o.shape)
    return Demo.from_positions(t, x, channels)


def _draw_demo(rng: np.random.Generator, s: _GeneratorSettings, subject: _Subject,
               i: int) -> tuple[Demo, float | None]:
    """Demo ``i`` by ``subject`` and its switch time (None if unperturbed)."""
    total = subject.duration * max(0.2, 1.0 + rng.normal(0.0, s.spread.duration))
    y0 = s.start + rng.normal(0.0, s.spread.start, s.hand_dim)
    o0 = s.start_orientation + rng.normal(0.0, s.spread.orientation, 3)
    t_p = _draw_switch_time(rng, s, i, total)
    # two N(0, 1) draws per switch in either finger model, so a seed gives the same
    # hands (and switch times) in both
    switch = None if t_p is None else _Switch(float(t_p), s.reaction, s.finger_model,
                                              rng.standard_normal(2))
    p = s.postures
    t, x, f, o = _demo(y0, total, subject, p.rest, p.grasp, s.pre_grasp, s.offset,
                       float(s.sample_rate), s.schedule.duration, switch,
                       o0 if s.orientation_channel else None)
    return _sensed_demo(rng, s, t, x, f, o), None if t_p is None else float(t_p)


def synthetic_reach_to_grasp(
    n_demos: int,
    *,
    random_state: int | np.random.Generator | None = None,
    hand_dim: int = 3,
    n_fingers: int = 6,
    n_subjects: int = 5,
    start_mean: ArrayLike | None = None,
    start_spread: float = 0.04,
    approach: ArrayLike | None = None,
    approach_distance: float = 0.08,
    duration: tuple[float, float] = (2.0, 4.0),
    duration_jitter: float = 0.05,
    sample_rate: float = 100.0,
    grasp_posture: ArrayLike = 0.9,
    rest_posture: ArrayLike = 0.2,
    open_posture: ArrayLike = 0.05,
    aperture_spread: float = 0.02,
    peak_lag: tuple[float, float] = (0.03, 0.12),
    orientation: bool = False,
    start_orientation: ArrayLike = (0.0, 0.0, 0.6),
    orientation_spread: float = 0.1,
    grasp_quat: ArrayLike | None = None,
    switch_probability: float = 0.0,
    switch_times: Sequence[float | None] | None = None,
    switch_window: tuple[float, float] = (0.75, 0.9),
    switch_offset: ArrayLike | None = None,
    switch_duration: float = 0.7,
    switch_fingers: str = "reset",
    reset_rate: tuple[float, float] = (8.0, -30.0),
    reset_rate_noise: float = 0.3,
    reset_rate_range: tuple[float, float] = (0.5, 30.0),
    resume_rate: float | None = 10.0,
    reopen_amplitude: tuple[float, float] = (0.25, -0.6),
    reopen_speed: tuple[float, float] = (0.2, 4.0),
    reopen_noise: tuple[float, float] = (0.005, 0.02),
    reaction_time: float = 0.1,
    hand_noise: float = 1e-4,
    finger_noise: float = 2e-3,
    orientation_noise: float = 2e-3,
) -> ReachGraspDemoSet:
    """Generate human-like reach-to-grasp demonstrations (model: module docstring).

    Parameters
    ----------
    n_demos : int
        Number of demonstrations (>= 1); demo ``i`` is by subject ``i % n_subjects``.
    random_state : int, numpy.random.Generator or None
        Source of every random draw.
    hand_dim : {1, 2, 3}
        Dimension of the hand position (3 for a robot; 1 with ``n_fingers=1`` gives
        the thesis' 2-D minimal example, Sec. 2.4.3).
    n_fingers : int
        Finger joints ``d_f`` (6 in the thesis: thumb, index prox/dist, middle
        prox/dist, ring+little).
    n_subjects : int
        Number of simulated subjects (>= 1).
    start_mean : array_like, shape (hand_dim,), optional
        Mean start of the hand relative to the first-reached target, m. Default
        (-0.3, 0.2, 0.25) (0.44 m away), (-0.3, 0.25) or (0.4,).
    start_spread : float
        Sd of the start around ``start_mean`` per axis, m.
    approach : array_like, shape (3,), optional
        Direction the hand moves in during the final part of the reach, object frame
        (normalised here), e.g. ``(0, 0, -1)`` for a grasp from above. ``None``: a
        straight reach. Needs ``hand_dim == 3``.
    approach_distance : float
        Distance of the pre-grasp point from the grasp point along ``-approach``, m.
    duration : (float, float)
        Range of the subjects' mean movement durations, s.
    duration_jitter : float
        Relative sd of each demo's duration around its subject's mean.
    sample_rate : float
        Samples per second (the last sample is the first at or after the arrival,
        or, in the "reset" model, the first with the fingers at the grasp).
    grasp_posture, rest_posture, open_posture : float or array_like, shape (n_fingers,)
        Finger curls at the grasp, at rest (start) and at maximum aperture, in [0, 1].
    aperture_spread : float
        Sd of a subject's maximum-aperture curl around ``open_posture``.
    peak_lag : (float, float)
        Range of the subjects' delay of peak aperture after peak hand speed, as a
        fraction of the duration.
    orientation : bool
        Add the ``"orientation"`` channel (needs ``hand_dim == 3``).
    start_orientation : array_like, shape (3,)
        Mean start rotation vector of ``R_grasp^T R_hand``, rad.
    orientation_spread : float
        Sd of the start rotation vector per axis, rad.
    grasp_quat : array_like, shape (4,), optional
        Grasp orientation (w, x, y, z) stored in the set (informational).
    switch_probability : float
        Probability that a demo has a target switch (ignored if ``switch_times``).
    switch_times : sequence of (float or None), optional
        Per demo, the switch time ``T_p`` in s (``0 < T_p < D`` of that demo) or
        ``None``. Default: drawn, ``T_p = D U(switch_window)`` with probability
        ``switch_probability``.
    switch_window : (float, float)
        Range of drawn ``T_p / D`` (the default starts after the latest peak aperture).
    switch_offset : array_like, shape (hand_dim,), optional
        Position of the first target A in the frame of the final target B, m.
        Default (0, 0.2, 0), (0, 0.2) or (0.15,).
    switch_duration : float
        Duration of the re-aiming segment as a fraction of ``D`` (> 0).
    switch_fingers : {"reset", "amplitude"}
        Post-switch finger model (module docstring): a first-order lag to the
        expected posture for the hand's distance to the new target (the thesis'
        description), or a scripted reopening on the Fig. 2.11 lines.
    reset_rate : (float, float)
        ``(k_0, k_1)``: reset rate ``k = k_0 + k_1 vbar`` (1/s; ``vbar`` in m/s) of
        the "reset" model.
    reset_rate_noise : float
        Sd of the trial-to-trial scatter of ``k`` around the line, 1/s.
    reset_rate_range : (float, float)
        ``(k_lo, k_hi)``, ``0 < k_lo <= k_hi``: ``k`` is clipped to it, 1/s.
    resume_rate : float or None
        Rate (1/s, > 0) of the lag once a joint has met its expected posture
        ("reset" model); None keeps ``k``.
    reopen_amplitude : (float, float)
        ``(a_0, a_1)``: reopening amplitude ``A = a_0 + a_1 vbar`` (curl; ``vbar`` in
        m/s), thesis Fig. 2.11(a); "amplitude" model only.
    reopen_speed : (float, float)
        ``(s_0, s_1)``: peak reopening speed ``S = s_0 + s_1 A`` (curl/s), Fig. 2.11(b);
        "amplitude" model only.
    reopen_noise : (float, float)
        Sd of the trial-to-trial scatter of ``A`` and ``S`` around the lines.
    reaction_time : float
        Delay after a switch before the fingers react, s (> 0): "reset" keeps the plan
        for A that long, "amplitude" stops the closing fingers within it.
    hand_noise, finger_noise, orientation_noise : float
        Sensor noise sd: m, curl, rad.

    Returns
    -------
    ReachGraspDemoSet
        Hand in the frame of the (final) target, attractor 0, frame ``"object"``;
        channels ``"fingers"`` (T, n_fingers) and optionally ``"orientation"``;
        ``grasp_posture`` as given; ``perturbation_times`` set for switched demos.

    Raises
    ------
    ParameterError
        Out-of-range or wrongly shaped parameters (an unknown ``switch_fingers``, a
        non-positive reset rate range or ``resume_rate``, ...), a switch time outside
        ``(0, D)`` of its demo, or postures that do not open (``open_posture`` must be below
        ``rest_posture`` and ``grasp_posture``).
    """
    _check_counts(n_demos, hand_dim, n_fingers, n_subjects, orientation)
    start = _vector(_DEFAULT_START[hand_dim] if start_mean is None else start_mean,
                    hand_dim, "start_mean")
    offset = _vector(_DEFAULT_OFFSET[hand_dim] if switch_offset is None else switch_offset,
                     hand_dim, "switch_offset")
    postures = _postures(grasp_posture, rest_posture, open_posture, n_fingers)
    pre_grasp = _pre_grasp(approach, approach_distance, hand_dim)
    durations, lags, window = _time_ranges(duration, peak_lag, switch_window)
    finger_model = _finger_model(switch_fingers, reset_rate, reset_rate_noise, reset_rate_range,
                                 resume_rate, reopen_amplitude, reopen_speed, reopen_noise)
    schedule = _schedule(switch_probability, switch_times, window, switch_duration, sample_rate,
                         n_demos)
    spread = _Spread(_nonneg(start_spread, "start_spread"),
                     _nonneg(duration_jitter, "duration_jitter"),
                     _nonneg(aperture_spread, "aperture_spread"),
                     _nonneg(orientation_spread, "orientation_spread"))
    noise = _SensorNoise(_nonneg(hand_noise, "hand_noise"), _nonneg(finger_noise, "finger_noise"),
                         _nonneg(orientation_noise, "orientation_noise"))
    o_start = _vector(start_orientation, 3, "start_orientation")
    settings = _GeneratorSettings(
        n_demos=n_demos, hand_dim=hand_dim, n_subjects=n_subjects, start=start, offset=offset,
        pre_grasp=pre_grasp, postures=postures, duration=durations, peak_lag=lags,
        sample_rate=sample_rate, schedule=schedule, finger_model=finger_model,
        reaction=_reaction(reaction_time), orientation_channel=orientation,
        start_orientation=o_start, grasp_quat=grasp_quat, spread=spread, noise=noise)
    return _generate(settings, np.random.default_rng(random_state))


def _generate(settings: _GeneratorSettings, rng: np.random.Generator) -> ReachGraspDemoSet:
    """The demonstrations of validated ``settings``, every draw from ``rng`` (the stages of
    :func:`synthetic_reach_to_grasp`: subjects, then per demo its timing, start and switch,
    the noise-free movement and the sensor noise)."""
    subjects = _draw_subjects(rng, settings)
    demos, times = [], []
    for i in range(settings.n_demos):
        demo, t_p = _draw_demo(rng, settings, subjects[i % settings.n_subjects], i)
        demos.append(demo)
        times.append(t_p)
    demo_set = DemoSet(tuple(demos), np.zeros(settings.hand_dim), "object",
                       "synthetic_reach_to_grasp")
    return ReachGraspDemoSet(demo_set, settings.postures.grasp, settings.grasp_quat, tuple(times))


def _reach(start: float, total: float, displacement: np.ndarray,
           pre_grasp: np.ndarray | None) -> list[_Segment]:
    """Minimum-jerk segments of a reach by ``displacement`` that starts at ``start``.

    Through the pre-grasp point (relative to the target) when it is given, so the last
    part runs along the approach axis.
    """
    if pre_grasp is None:
        return [_Segment(start, total, displacement)]
    return [
        _Segment(start, APPROACH_FIRST_END * total, displacement + pre_grasp),
        _Segment(start + APPROACH_SECOND_START * total, (1 - APPROACH_SECOND_START) * total,
                 -pre_grasp),
    ]  # fmt: skip


def _demo(y0, total, subject, rest, grasp, pre_grasp, offset, rate, switch_duration, switch, o0):
    """Noise-free ``t (T,), x (T, d), fingers (T, d_f), orientation (T, 3) or None``."""
    segments = _reach(0.0, total, -y0, pre_grasp)
    first = np.zeros_like(y0) if switch is None else offset
    x0 = first + y0
    all_segments = list(segments)
    end = total
    if switch is not None:
        second = switch_duration * total
        all_segments += _reach(switch.t_p, second, -offset, pre_grasp)
        end = max(total, switch.t_p + second)
    n = int(np.ceil(end * rate - 1e-9)) + 1
    t = np.arange(n) / rate
    # Progress towards the first target (the reach as planned before any switch).
    plan_speed = np.linalg.norm(_hand(t, x0, segments, 1), axis=1)
    plan_length = _arc_length(t, plan_speed)
    phase = hand_phase(plan_length / plan_length[-1])
    t_peak = float(t[np.argmax(plan_speed)]) + subject.lag * total
    p_peak = float(np.interp(t_peak, t, phase))
    if p_peak > 0.95:
        raise ParameterError(
            f"peak aperture at {t_peak:.3g} s, {subject.lag:.3g} of the {total:.3g} s reach after "
            "its peak speed, leaves no time to close the fingers; use a smaller peak_lag"
        )
    fingers = _profile(phase, rest, subject.opened, grasp, p_peak)
    if switch is not None and isinstance(switch.model, _ResetModel):
        # distance to A along the planned reach, made non-increasing, against its phase
        plan_gap = np.minimum.accumulate(
            np.linalg.norm(_hand(t, x0, segments, 0) - offset, axis=1))
        vbar = float(np.interp(switch.t_p, t, plan_length)) / switch.t_p
        fingers = _reset_fingers(t, x0, all_segments, plan_gap, phase, fingers, subject, rest,
                                 grasp, p_peak, vbar, switch, rate)
        t = np.arange(fingers.shape[0]) / rate
    x = _hand(t, x0, all_segments, 0)
    length = _arc_length(t, np.linalg.norm(_hand(t, x0, all_segments, 1), axis=1))
    if switch is not None and isinstance(switch.model, _AmplitudeModel):
        fingers = _switched_fingers(t, x0, segments, phase, length, plan_length[-1], fingers,
                                    subject, rest, grasp, p_peak, end, switch)
    orient = None if o0 is None else o0 * (1.0 - length / length[-1])[:, None]
    return t, x, fingers, orient


def _lag(f0: float, target: np.ndarray, h: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Exact solution of ``df/dt = k (target(t) - f)`` for a target linear between steps.

    ``target`` (n + 1,) at the step ends (``f = f0`` at the first), steps ``h`` (n,) s
    with rates ``k`` (n,) 1/s, both piecewise constant; returns ``f`` at the n later
    ends. Over a step ``f <- a f + (1 - c) target_1 + (c - a) target_0``,
    ``a = exp(-k h)``, ``c = (1 - a) / (k h)``: a first-order IIR filter per run.
    """
    out = np.empty(h.shape[0])
    cuts = np.flatnonzero((np.diff(h) != 0) | (np.diff(k) != 0)) + 1
    f = f0
    for lo, hi in zip([0, *cuts], [*cuts, h.shape[0]]) if h.size else ():
        kh = k[lo] * h[lo]
        a, c = float(np.exp(-kh)), float(-np.expm1(-kh)) / kh
        drive = (1.0 - c) * target[lo + 1:hi + 1] + (c - a) * target[lo:hi]
        out[lo:hi] = lfilter([1.0], [1.0, -a], drive, zi=[a * f])[0]
        f = out[hi - 1]
    return out


def _reset_fingers(t, x0, all_segments, plan_gap, phase, fingers, subject, rest, grasp, p_peak,
                   vbar, switch, rate):
    """Fingers of a perturbed demo in the "reset" model (module docstring), held until done.

    Returns (T + n_hold, d_f): the profile for A until ``T_p + reaction_time``, the lag
    towards the expected posture for the distance to B at the reset rate until each
    joint meets it, then at the resume rate; then ``n_hold`` samples with the hand at
    the grasp until every joint is within :data:`RESET_END_TOL` of it.
    """
    model = switch.model
    k = float(np.clip(model.rate[0] + model.rate[1] * vbar + model.noise * switch.z[0],
                      *model.bounds))
    k_resume = k if model.resume is None else model.resume
    onset = switch.t_p + switch.reaction
    after = np.flatnonzero(t > onset)
    out = np.array(fingers)
    end_rate = np.full(out.shape[1], k)  # rate of each joint at the end
    if after.size:
        n_fine = (after.size - 1) * RESET_SUBSTEPS
        h = np.concatenate([np.full(RESET_SUBSTEPS, (t[after[0]] - onset) / RESET_SUBSTEPS),
                            np.full(n_fine, 1.0 / (rate * RESET_SUBSTEPS))])
        fine = onset + np.concatenate([[0.0], np.cumsum(h)])
        gap = np.linalg.norm(_hand(fine, x0, all_segments, 0), axis=1)
        target = _profile(np.interp(gap, plan_gap[::-1], phase[::-1]), rest, subject.opened,
                          grasp, p_peak)
        f0 = _profile(np.interp([onset], t, phase), rest, subject.opened, grasp, p_peak)[0]
        for j in range(out.shape[1]):
            f = _lag(f0[j], target[:, j], h, np.full(h.shape[0], k))
            # once the joint has met its expected posture the usual coupling resumes
            met = np.flatnonzero(np.sign(target[1:, j] - f) != np.sign(target[0, j] - f0[j]))
            if met.size:
                m = met[0]
                f[m + 1:] = _lag(f[m], target[m + 1:, j], h[m + 1:],
                                 np.full(h.shape[0] - m - 1, k_resume))
                end_rate[j] = k_resume
            out[after, j] = f[RESET_SUBSTEPS - 1::RESET_SUBSTEPS]
    gap_end = np.abs(out[-1] - grasp)
    if gap_end.max() <= RESET_END_TOL:
        return out
    n_hold = int(np.ceil(rate * np.max(np.log(np.maximum(gap_end, RESET_END_TOL) / RESET_END_TOL)
                                       / end_rate)))
    decay = np.exp(-end_rate[None, :] * np.arange(1, n_hold + 1)[:, None] / rate)
    return np.vstack([out, grasp + (out[-1] - grasp) * decay])


def _switched_fingers(t, x0, segments, phase, length, plan_total, fingers, subject, rest,
                      grasp, p_peak, end, switch):
    """Fingers of a perturbed demo in the "amplitude" model: the profile until ``T_p``,
    reopening, then closing."""
    t_p, reaction = switch.t_p, switch.reaction
    (a0, a1), (s0, s1) = switch.model.amplitude, switch.model.speed
    noise_a, noise_s = np.multiply(switch.model.noise, switch.z)
    vbar = float(np.interp(t_p, t, length)) / t_p
    p_tp = np.array([float(np.interp(t_p, t, phase))])
    # d phase / dt = (d progress / dt) / m'(phase), progress = arc length / plan_total
    dp = float(np.linalg.norm(_hand(np.array([t_p]), x0, segments, 1)[0])) / plan_total
    dp /= float(min_jerk(p_tp[0], 1))
    f0 = _profile(p_tp, rest, subject.opened, grasp, p_peak)[0]
    # The aperture that fits the new distance: the closing branch of g at the phase
    # of a reach of the same length that is ||x(T_p)|| from its target.
    gap = float(np.linalg.norm(_hand(np.array([t_p]), x0, segments, 0)[0]))
    phase_fit = max(float(hand_phase(1.0 - gap / plan_total)), p_peak)
    f_fit = _profile(np.array([phase_fit]), rest, subject.opened, grasp, p_peak)[0]
    v0 = _profile(p_tp, rest, subject.opened, grasp, p_peak, 1)[0] * dp
    closing = float(v0.mean()) > 0.0
    brake = reaction if closing else 0.0
    f_b = f0 + 0.5 * v0 * brake if closing else f0
    weights = (grasp - subject.opened) / np.mean(grasp - subject.opened)
    amplitude = min(a0 + a1 * vbar + noise_a, float(np.min((f_b - f_fit) / weights)))
    amplitude = min(max(amplitude, MIN_AMPLITUDE), float(np.min(f_b / weights)))
    peak_speed = max(s0 + s1 * amplitude + noise_s, 1e-6)
    f_min = f_b - amplitude * weights
    d_r = float(np.clip(MIN_JERK_PEAK * amplitude / peak_speed, MIN_REOPEN_DURATION,
                        0.5 * (end - t_p - brake)))
    t_b, t_r = t_p + brake, t_p + brake + d_r
    out = np.array(fingers)
    if closing:
        braking = (t > t_p) & (t < t_b)
        out[braking] = _quintic(f0, v0, f_b, brake, (t[braking] - t_p) / brake)
        reopening = (t >= t_b) & (t < t_r)
        out[reopening] = f_b + (f_min - f_b) * min_jerk((t[reopening] - t_b) / d_r)[:, None]
    else:
        reopening = (t > t_p) & (t < t_r)
        out[reopening] = _quintic(f0, v0, f_min, d_r, (t[reopening] - t_p) / d_r)
    post = t >= t_r
    l_r = float(np.interp(t_r, t, length))
    q = hand_phase((length[post] - l_r) / (length[-1] - l_r))
    out[post] = f_min + (grasp - f_min) * min_jerk(q)[:, None]
    return out
