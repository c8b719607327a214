"""One demonstration: sampled times, positions, velocities and optional extra channels.

A :class:`Demo` is immutable: its arrays are read-only float64 copies of what was
passed in, checked once at construction. Every operation that changes a demo
(:mod:`graspds.data.preprocessing`) returns a new one.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DemoError

MIN_SAMPLES = 3
"""Fewest samples a demonstration may have (a velocity needs neighbours on both sides)."""

CHANNEL_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
"""Allowed channel names: identifier-like, so they survive the NPZ and CSV schemas."""


def _as_float_array(value: Any, what: str, label: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise DemoError(
            f"{label}: {what} must hold real numbers, got dtype {arr.dtype}; "
            "convert it to a float array first"
        )
    return np.array(arr, dtype=np.float64, copy=True)


def _check_finite(arr: np.ndarray, what: str, label: str) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        idx = np.argwhere(bad)[0]
        kind = "NaN" if np.isnan(arr[tuple(idx)]) else "inf"
        where = f"sample {idx[0]}" + (f", column {idx[1]}" if arr.ndim == 2 else "")
        raise DemoError(
            f"{label}: {what} contains {kind} at {where} ({int(bad.sum())} non-finite "
            "values in total); remove or fill these samples before building the demo"
        )


def _check_2d(arr: np.ndarray, what: str, n_samples: int, label: str) -> None:
    if arr.ndim != 2:
        raise DemoError(
            f"{label}: {what} must be 2-D with shape (T, k), got shape {arr.shape}"
            + ("; use a[:, None] for a single column" if arr.ndim == 1 else "")
        )
    if arr.shape[0] != n_samples:
        raise DemoError(
            f"{label}: {what} has {arr.shape[0]} samples but t has {n_samples}; "
            "every array of a demo needs one row per time stamp"
        )
    if arr.shape[1] < 1:
        raise DemoError(f"{label}: {what} has no columns (shape {arr.shape})")


def check_demo_arrays(
    t: ArrayLike,
    x: ArrayLike,
    xdot: ArrayLike | None,
    channels: Mapping[str, ArrayLike] | None,
    label: str = "demo",
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, dict[str, np.ndarray]]:
    """Validate the arrays of one demonstration and return read-only float64 copies.

    Parameters
    ----------
    t : array_like, shape (T,)
        Time stamps in seconds, finite and strictly increasing, ``T >= 3``.
    x : array_like, shape (T, d)
        Positions.
    xdot : array_like, shape (T, d), or None
        Velocities (units of ``x`` per second); ``None`` skips their check.
    channels : mapping of str to array_like of shape (T, k), or None
        Extra per-sample channels (finger joints, orientation, ...).
    label : str
        How errors name the demonstration, e.g. ``"demo 3 (0-based index)"``.

    Returns
    -------
    t, x, xdot, channels
        Validated read-only float64 copies (``xdot`` stays ``None`` if given so).

    Raises
    ------
    DemoError
        Non-numeric or non-finite values, fewer than :data:`MIN_SAMPLES` samples,
        wrong number of dimensions, mismatched lengths or widths, non-increasing time,
        or a channel name that is not identifier-like.
    """
    t_arr = _as_float_array(t, "t", label)
    if t_arr.ndim != 1:
        raise DemoError(f"{label}: t must be 1-D with shape (T,), got shape {t_arr.shape}")
    n = t_arr.shape[0]
    if n < MIN_SAMPLES:
        raise DemoError(
            f"{label}: only {n} samples, at least {MIN_SAMPLES} are needed"
        )
    _check_finite(t_arr, "t", label)
    steps = np.diff(t_arr)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0)) + 1
        raise DemoError(
            f"{label}: t is not strictly increasing at sample {k} "
            f"(t[{k - 1}] = {float(t_arr[k - 1])!r}, t[{k}] = {float(t_arr[k])!r}); "
            "sort the samples or remove duplicated time stamps"
        )
    x_arr = _as_float_array(x, "x", label)
    _check_2d(x_arr, "x", n, label)
    _check_finite(x_arr, "x", label)
    xdot_arr = None
    if xdot is not None:
        xdot_arr = _as_float_array(xdot, "xdot", label)
        _check_2d(xdot_arr, "xdot", n, label)
        if xdot_arr.shape != x_arr.shape:
            raise DemoError(
                f"{label}: xdot has shape {xdot_arr.shape} but x has shape {x_arr.shape}; "
                "velocities need one column per position dimension"
            )
        _check_finite(xdot_arr, "xdot", label)
    chans: dict[str, np.ndarray] = {}
    for name, value in (channels or {}).items():
        if not isinstance(name, str) or not CHANNEL_NAME.match(name):
            raise DemoError(
                f"{label}: channel name {name!r} is not allowed; use letters, digits and "
                "underscores, not starting with a digit"
            )
        what = f"channel {name!r}"
        arr = _as_float_array(value, what, label)
        _check_2d(arr, what, n, label)
        _check_finite(arr, what, label)
        chans[name] = arr
    for arr in (t_arr, x_arr, xdot_arr, *chans.values()):
        if arr is not None:
            arr.flags.writeable = False
    return t_arr, x_arr, xdot_arr, chans


def finite_difference(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Second-order finite-difference derivative of samples on a (possibly uneven) grid.

    Central differences inside, one-sided second-order differences at both ends
    (:func:`numpy.gradient` with ``edge_order=2``).

    Parameters
    ----------
    t : ndarray, shape (T,)
        Strictly increasing time stamps in seconds, ``T >= 3``.
    x : ndarray, shape (T, d)
        Samples.

    Returns
    -------
    ndarray, shape (T, d)
        ``dx/dt`` in units of ``x`` per second.
    """
    return np.gradient(x, t, axis=0, edge_order=2)


@dataclass(frozen=True, eq=False, repr=False)
class Demo:
    """One demonstrated motion.

    Parameters
    ----------
    t : array_like, shape (T,)
        Time stamps in seconds, finite and strictly increasing, ``T >= 3``.
    x : array_like, shape (T, d)
        Positions (any unit; LASA data are in mm).
    xdot : array_like, shape (T, d)
        Velocities in units of ``x`` per second. To compute them from the positions
        by finite differences use :meth:`from_positions`.
    channels : mapping of str to array_like of shape (T, k), optional
        Extra per-sample channels, e.g. ``{"fingers": (T, 4) joint angles}``.
        Names must be identifier-like (letters, digits, underscores).

    Raises
    ------
    DemoError
        If any array is non-finite, of the wrong shape, has fewer than 3 samples, or
        ``t`` is not strictly increasing. Nothing is dropped or repaired.

    Notes
    -----
    All arrays are stored as read-only float64 copies; ``channels`` is a read-only
    mapping. Two demos compare equal only if they are the same object; compare
    arrays with :func:`numpy.array_equal` when needed.
    """

    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    channels: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.xdot is None:
            raise DemoError(
                "demo: xdot is None; pass velocities or build the demo with "
                "Demo.from_positions(t, x) to compute them by finite differences"
            )
        t, x, xdot, channels = check_demo_arrays(self.t, self.x, self.xdot, self.channels)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "xdot", xdot)
        object.__setattr__(self, "channels", MappingProxyType(channels))

    @classmethod
    def from_positions(
        cls,
        t: ArrayLike,
        x: ArrayLike,
        channels: Mapping[str, ArrayLike] | None = None,
    ) -> Demo:
        """Build a demo whose velocities are finite differences of the positions.

        Velocities use :func:`finite_difference` (second-order central differences,
        second-order one-sided at the two ends; uneven time steps are supported).
        For noisy recordings, smooth first with
        :func:`graspds.data.preprocessing.savgol_smooth`.

        Parameters
        ----------
        t : array_like, shape (T,)
            Time stamps in seconds, strictly increasing, ``T >= 3``.
        x : array_like, shape (T, d)
            Positions.
        channels : mapping of str to array_like of shape (T, k), optional
            Extra per-sample channels.

        Returns
        -------
        Demo
        """
        t_arr, x_arr, _, chans = check_demo_arrays(t, x, None, channels)
        return cls(t_arr, x_arr, finite_difference(t_arr, x_arr), chans)

    @property
    def n_samples(self) -> int:
        """Number of samples ``T``."""
        return int(self.t.shape[0])

    @property
    def T(self) -> int:  # noqa: N802 - the conventional symbol for the sample count
        """Number of samples (alias of :attr:`n_samples`)."""
        return self.n_samples

    @property
    def dim(self) -> int:
        """Position dimension ``d``."""
        return int(self.x.shape[1])

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` in seconds."""
        return float(self.t[-1] - self.t[0])

    @property
    def start(self) -> np.ndarray:
        """First position, shape (d,)."""
        return self.x[0]

    @property
    def end(self) -> np.ndarray:
        """Last position, shape (d,)."""
        return self.x[-1]

    def __len__(self) -> int:
        return self.n_samples

    def __reduce__(self) -> tuple:
        # The read-only channel mapping cannot be pickled; rebuild through __init__.
        return (type(self), (self.t, self.x, self.xdot, dict(self.channels)))

    def __repr__(self) -> str:
        chans = ", ".join(f"{k}: {v.shape[1]}" for k, v in self.channels.items())
        return (
            f"Demo(T={self.n_samples}, dim={self.dim}, duration={self.duration:.4g} s"
            + (f", channels={{{chans}}}" if chans else "")
            + ")"
        )
