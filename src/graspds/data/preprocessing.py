"""Preprocessing of demonstrations: pure functions on a :class:`Demo` or a :class:`DemoSet`.

Every function takes a ``Demo`` (returns a ``Demo``) or a ``DemoSet`` (applies itself
to each demo and returns a ``DemoSet`` with the same attractor, frame, name and
end-point tolerances unless stated otherwise). Inputs are never modified. Errors name
the demo by its 0-based index.

Typical chain for raw recordings::

    demos = trim_still(demos, speed_threshold=0.02)        # drop rest at both ends
    demos = resample(demos, n_samples=500)                  # uniform time grid
    demos = savgol_smooth(demos, window_length=21)          # smooth x, xdot from the filter
    demos = shift_to_attractor(demos)                       # attractor at the origin
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike
from scipy.signal import savgol_filter

from ..errors import DemoError, ParameterError
from .demo import MIN_SAMPLES, Demo, finite_difference
from .demoset import DemoSet

__all__ = [
    "finite_difference_velocities",
    "resample",
    "savgol_smooth",
    "shift_to_attractor",
    "subsample",
    "trim_still",
]

D = TypeVar("D", Demo, DemoSet)

UNIFORM_RTOL = 1e-6
"""Relative spread of time steps below which a demo counts as uniformly sampled."""


def _apply(data: D, fn: Callable[[Demo, str], Demo]) -> D:
    if isinstance(data, Demo):
        return fn(data, "demo")
    if isinstance(data, DemoSet):
        return data.with_demos([fn(d, f"demo {i} (0-based index)") for i, d in enumerate(data)])
    raise TypeError(f"expected a Demo or a DemoSet, got {type(data).__name__}")


def _positive_int(value: object, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ParameterError(f"{name} must be an int >= {minimum}, got {value!r}")
    return int(value)


def _rows(demo: Demo, idx: np.ndarray) -> Demo:
    return Demo(
        demo.t[idx], demo.x[idx], demo.xdot[idx], {k: v[idx] for k, v in demo.channels.items()}
    )


def _interp_rows(s: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation of rows ``values (T, k)`` given at non-decreasing ``s``.

    Repeated ``s`` (a stationary stretch when ``s`` is arc length) are allowed: a grid
    point on such a plateau takes the plateau's last sample.
    """
    idx = np.clip(np.searchsorted(s, grid, side="right") - 1, 0, len(s) - 2)
    step = s[idx + 1] - s[idx]
    frac = np.clip((grid - s[idx]) / np.where(step > 0, step, 1.0), 0.0, 1.0)[:, None]
    return values[idx] * (1.0 - frac) + values[idx + 1] * frac


def finite_difference_velocities(data: D) -> D:
    """Replace the velocities by finite differences of the positions.

    Uses :func:`graspds.data.finite_difference` (second-order central differences,
    second-order one-sided at both ends, uneven time steps allowed).

    Parameters
    ----------
    data : Demo or DemoSet

    Returns
    -------
    Demo or DemoSet
        Same ``t``, ``x`` and channels; ``xdot = dx/dt`` (units of ``x`` per second).
    """

    def op(demo: Demo, label: str) -> Demo:
        return Demo(demo.t, demo.x, finite_difference(demo.t, demo.x), demo.channels)

    return _apply(data, op)


def savgol_smooth(data: D, window_length: int, polyorder: int = 3) -> D:
    """Savitzky-Golay smoothing of the positions; velocities from the same filter.

    Fits a polynomial of degree ``polyorder`` over a sliding window of
    ``window_length`` samples (:func:`scipy.signal.savgol_filter`, ``mode="interp"``
    so the ends are fitted, not padded). ``x`` becomes the fitted value and ``xdot``
    its analytic derivative (``deriv=1``, ``delta`` = the time step). Channels are
    kept as they are.

    Parameters
    ----------
    data : Demo or DemoSet
        Demos must be uniformly sampled (time steps equal within a relative
        :data:`UNIFORM_RTOL`); resample unevenly sampled ones with
        ``resample(data, by="time")`` first.
    window_length : int
        Odd number of samples, ``polyorder < window_length <= T``.
    polyorder : int, default 3
        Degree of the local polynomial, ``>= 1``.

    Returns
    -------
    Demo or DemoSet
        Same ``t`` and channels, smoothed ``x`` and its derivative as ``xdot``.

    Raises
    ------
    ParameterError
        ``window_length`` even or not above ``polyorder``.
    DemoError
        A demo is unevenly sampled or shorter than ``window_length``.
    """
    window_length = _positive_int(window_length, "window_length", 3)
    polyorder = _positive_int(polyorder, "polyorder", 1)
    if window_length % 2 == 0 or polyorder >= window_length:
        raise ParameterError(
            f"window_length must be odd and larger than polyorder, got "
            f"window_length={window_length}, polyorder={polyorder}"
        )

    def op(demo: Demo, label: str) -> Demo:
        if demo.n_samples < window_length:
            raise DemoError(
                f"{label}: {demo.n_samples} samples, fewer than window_length={window_length}; "
                "use a shorter window"
            )
        steps = np.diff(demo.t)
        dt = float(np.mean(steps))
        if np.ptp(steps) > UNIFORM_RTOL * dt:
            raise DemoError(
                f"{label}: time steps range from {steps.min():.6g} to {steps.max():.6g} s; "
                "Savitzky-Golay filtering needs uniform sampling: call "
                "resample(data, by='time') first"
            )
        x = savgol_filter(demo.x, window_length, polyorder, axis=0, mode="interp")
        xdot = savgol_filter(
            demo.x, window_length, polyorder, deriv=1, delta=dt, axis=0, mode="interp"
        )
        return Demo(demo.t, x, xdot, demo.channels)

    return _apply(data, op)


def shift_to_attractor(data: D, attractor: ArrayLike | None = None, frame: str = "attractor") -> D:
    """Express positions relative to the attractor, so that it sits at the origin.

    Parameters
    ----------
    data : Demo or DemoSet
    attractor : array_like, shape (d,), optional
        Point to subtract. Default: ``data.attractor`` for a ``DemoSet``, the last
        position for a ``Demo``.
    frame : str, default ``"attractor"``
        Frame name of the returned ``DemoSet`` (ignored for a ``Demo``).

    Returns
    -------
    Demo or DemoSet
        ``x - attractor``; velocities and channels unchanged. A ``DemoSet`` gets the
        new frame name and its attractor shifted likewise (to the origin by default).
    """
    if not isinstance(data, (Demo, DemoSet)):
        raise TypeError(f"expected a Demo or a DemoSet, got {type(data).__name__}")
    if attractor is None:
        target = data.attractor if isinstance(data, DemoSet) else data.end
    else:
        target = np.asarray(attractor, dtype=np.float64)
        if target.shape != (data.dim,) or not np.all(np.isfinite(target)):
            raise ParameterError(
                f"attractor must be a finite array of shape ({data.dim},), got {attractor!r}"
            )

    def shifted(demo: Demo) -> Demo:
        return Demo(demo.t, demo.x - target, demo.xdot, demo.channels)

    if isinstance(data, Demo):
        return shifted(data)
    demos = tuple(shifted(d) for d in data)
    return DemoSet(
        demos, data.attractor - target, frame, data.name, data.end_tol, data.end_atol
    )


def trim_still(data: D, speed_threshold: float = 0.01, relative: bool = True) -> D:
    """Cut the still segments at the start and the end of each demo.

    With ``v_k = ||xdot_k||`` and threshold ``c``, let ``i`` be the first and ``j``
    the last sample with ``v >= c``. The demo keeps samples ``max(i-1, 0)`` to
    ``min(j+1, T-1)``: the moving part plus one still sample on each side, so it still
    starts at the rest position and ends at the resting point (the attractor). Time
    stamps are kept as recorded (not shifted to start at 0).

    Parameters
    ----------
    data : Demo or DemoSet
    speed_threshold : float, default 0.01
        ``c`` as a fraction of each demo's peak speed (``relative=True``) or in units of
        ``x`` per second (``relative=False``); ``> 0``.
    relative : bool, default True

    Returns
    -------
    Demo or DemoSet

    Raises
    ------
    DemoError
        A demo never reaches the threshold, or fewer than 3 samples would remain.
    """
    if not speed_threshold > 0:
        raise ParameterError(f"speed_threshold must be > 0, got {speed_threshold!r}")

    def op(demo: Demo, label: str) -> Demo:
        speed = np.linalg.norm(demo.xdot, axis=1)
        c = speed_threshold * speed.max() if relative else speed_threshold
        moving = np.flatnonzero(speed >= c) if c > 0 else np.array([], dtype=int)
        if moving.size == 0:
            raise DemoError(
                f"{label}: never moves (peak speed {speed.max():.4g}); "
                "it cannot be trimmed, remove it from the set"
            )
        first = max(int(moving[0]) - 1, 0)
        last = min(int(moving[-1]) + 1, demo.n_samples - 1)
        if last - first + 1 < MIN_SAMPLES:
            raise DemoError(
                f"{label}: only {last - first + 1} samples would remain after trimming, "
                f"at least {MIN_SAMPLES} are needed; lower speed_threshold"
            )
        return _rows(demo, np.arange(first, last + 1))

    return _apply(data, op)


def resample(
    data: D,
    n_samples: int | None = None,
    *,
    dt: float | None = None,
    by: str = "time",
) -> D:
    """Resample each demo on a uniform grid in time or in arc length.

    All fields (``t``, ``x``, ``xdot``, channels) are linearly interpolated onto the new
    grid; velocities are *not* recomputed (call :func:`finite_difference_velocities`
    afterwards if wanted). Both end samples are kept, except with ``dt`` (see below).

    Parameters
    ----------
    data : Demo or DemoSet
    n_samples : int, optional
        Number of samples of each resampled demo, ``>= 3``. Default: each demo's own
        ``T`` (when ``dt`` is not given).
    dt : float, optional
        Time step in seconds (only with ``by="time"``, exclusive with ``n_samples``):
        the grid is ``t[0] + k dt`` for every ``k`` with ``k dt <= t[-1] - t[0]``
        (to a relative 1e-9), so the last recorded sample is dropped when the duration
        is not a multiple of ``dt``.
    by : {"time", "arc_length"}, default "time"
        ``"time"``: equal time steps. ``"arc_length"``: equal path-length steps along
        ``x`` (the time stamps follow the motion, so they become uneven; a stretch
        where the demo stands still has zero length and collapses to one sample).

    Returns
    -------
    Demo or DemoSet

    Raises
    ------
    ParameterError
        Bad ``by``, ``n_samples`` or ``dt``, or both of the latter given.
    DemoError
        A demo has zero path length (``by="arc_length"``) or would keep fewer than 3
        samples.
    """
    if by not in ("time", "arc_length"):
        raise ParameterError(f"by must be 'time' or 'arc_length', got {by!r}")
    if n_samples is not None:
        n_samples = _positive_int(n_samples, "n_samples", MIN_SAMPLES)
    if dt is not None:
        if n_samples is not None or by != "time":
            raise ParameterError("dt works only with by='time' and without n_samples")
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be a finite number > 0, got {dt!r}")

    def op(demo: Demo, label: str) -> Demo:
        t = demo.t
        fields = [demo.x, demo.xdot, *demo.channels.values()]
        if by == "time":
            if dt is not None:
                n = int(np.floor((t[-1] - t[0]) / dt * (1 + 1e-9))) + 1
                if n < MIN_SAMPLES:
                    raise DemoError(
                        f"{label}: lasts {demo.duration:.4g} s, only {n} samples of "
                        f"dt={dt:g} s fit; at least {MIN_SAMPLES} are needed"
                    )
                grid = t[0] + dt * np.arange(n)
            else:
                grid = np.linspace(t[0], t[-1], n_samples or demo.n_samples)
            s, new_t = t, grid
        else:
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(demo.x, axis=0), axis=1))])
            if s[-1] <= 0:
                raise DemoError(f"{label}: has zero path length; it cannot be resampled by arc length")
            grid = np.linspace(0.0, s[-1], n_samples or demo.n_samples)
            new_t = _interp_rows(s, t[:, None], grid)[:, 0]
        x, xdot, *chans = (_interp_rows(s, f, grid) for f in fields)
        return Demo(new_t, x, xdot, dict(zip(demo.channels, chans)))

    return _apply(data, op)


def subsample(data: D, factor: int, offset: int = 0) -> D:
    """Keep every ``factor``-th sample, starting at sample ``offset``.

    Equivalent to slicing every field with ``[offset::factor]`` (MATLAB
    ``X(:, offset+1:factor:end)``); the last sample is kept only when
    ``(T - 1 - offset)`` is a multiple of ``factor``.

    Parameters
    ----------
    data : Demo or DemoSet
    factor : int
        ``>= 1``; 1 returns an equal copy.
    offset : int, default 0
        ``0 <= offset < factor``.

    Returns
    -------
    Demo or DemoSet

    Raises
    ------
    DemoError
        Fewer than 3 samples would remain.
    """
    factor = _positive_int(factor, "factor")
    if isinstance(offset, bool) or not isinstance(offset, (int, np.integer)) or not 0 <= offset < factor:
        raise ParameterError(f"offset must be an int with 0 <= offset < factor, got {offset!r}")

    def op(demo: Demo, label: str) -> Demo:
        idx = np.arange(offset, demo.n_samples, factor)
        if idx.size < MIN_SAMPLES:
            raise DemoError(
                f"{label}: only {idx.size} of its {demo.n_samples} samples would remain "
                f"after subsampling by {factor}; at least {MIN_SAMPLES} are needed"
            )
        return _rows(demo, idx)

    return _apply(data, op)
