"""Reach-to-grasp demonstrations: hand transport, finger motion and optional orientation.

A :class:`ReachGraspDemoSet` bundles the demonstrations a coupled dynamical system
(CDS, thesis Sec. 2.4) learns from. Every sub-system has its attractor at the origin
(thesis Sec. 2.4.3):

* the hand position ``x`` (T, d) (``d = 3`` for a robot, metres) is expressed in the
  frame of the target object with the grasp point at 0 (``Demo.x``, ``Demo.xdot``);
* the fingers are the channel ``"fingers"`` (T, d_f) holding *absolute* joint values
  (normalised curls, 0 open, 1 closed, as in :mod:`graspds.sim`); the models work on
  ``f = fingers - grasp_posture``, which is 0 at the grasp;
* the optional channel ``"orientation"`` (T, 3) is the rotation vector (axis-angle,
  rad) of ``R_grasp^T R_hand``, the hand rotation relative to the grasp orientation,
  0 at the grasp.

The joint state of a model is ``s = [x, o (if present), f]``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
from scipy.signal import savgol_filter

from ..errors import DemoError
from ..metrics import reopening
from .demo import Demo, finite_difference
from .demoset import DemoSet

FINGERS = "fingers"
"""Channel name of the absolute finger joints, shape (T, d_f)."""

ORIENTATION = "orientation"
"""Channel name of the hand orientation rotation vector, shape (T, 3), rad."""

IDENTITY_QUAT = (1.0, 0.0, 0.0, 0.0)
"""Default grasp orientation (wxyz): the object frame itself."""


def _label(i: int) -> str:
    return f"demo {i} (0-based index)"


def _part_name(name: str, part: str) -> str:
    return f"{name}:{part}" if name else part


@dataclass(frozen=True, eq=False, repr=False)
class ReachGraspDemoSet:
    """Reach-to-grasp demonstrations of one object and grasp type.

    Parameters
    ----------
    demos : DemoSet
        ``Demo.x`` is the hand position (T, d), object frame, attractor at the origin;
        every demo carries the channel ``"fingers"`` (T, d_f), absolute joint values,
        and optionally ``"orientation"`` (T, 3), rad (see the module docstring).
        Other channels are kept and ignored.
    grasp_posture : array_like, shape (d_f,), optional
        Absolute finger posture at the grasp. Default: the mean of the demos' final
        finger samples.
    grasp_quat : array_like, shape (4,), optional
        Grasp orientation in the object frame, unit quaternion ``(w, x, y, z)``
        (informational, for robot adapters). Default: identity.
    perturbation_times : sequence of (float or None), optional
        Per demo, the time (s, on the demo's own clock) at which its target switched,
        or ``None`` for an unperturbed demo. Default: all ``None``.
    finger_tol : float, default 0.05
        Allowed ``max_j |fingers[-1, j] - grasp_posture[j]|`` of every demo (curl
        units).
    orientation_tol : float, default 0.1
        Allowed ``max_j |orientation[-1, j]|`` of every demo (rad).

    Raises
    ------
    DemoError
        ``demos`` not a DemoSet; hand attractor not at the origin; no ``"fingers"``
        channel; an ``"orientation"`` channel that is not 3 wide; a grasp posture of
        the wrong shape or non-finite; a demo whose fingers (or orientation) do not
        end at the posture (at 0) within the tolerance; a grasp quaternion that is not
        a finite unit 4-vector; ``perturbation_times`` of the wrong length, or a time
        outside its demo's time span. Messages name the demo by its 0-based index.
        Nothing is dropped or repaired.

    Notes
    -----
    Indexing with an int returns a :class:`Demo`; with a slice or a list of ints a new
    set with the same posture, orientation and tolerances (the posture is *not*
    re-estimated from the subset).
    """

    demos: DemoSet
    grasp_posture: np.ndarray | None = None
    grasp_quat: np.ndarray | None = None
    perturbation_times: tuple[float | None, ...] | None = None
    finger_tol: float = 0.05
    orientation_tol: float = 0.1

    def __post_init__(self) -> None:
        demos = self.demos
        if not isinstance(demos, DemoSet):
            raise DemoError(
                f"reach-grasp set: demos is a {type(demos).__name__}, not a DemoSet; "
                "wrap the demos with DemoSet(tuple(demos), attractor=np.zeros(d))"
            )
        if np.any(demos.attractor != 0.0):
            raise DemoError(
                f"reach-grasp set: the hand attractor is {demos.attractor}, not the origin; "
                "express the hand in the object frame with the grasp point at 0 and build "
                "the DemoSet with attractor=np.zeros(d)"
            )
        if FINGERS not in demos.channel_names:
            raise DemoError(
                f"reach-grasp set: the demos have no {FINGERS!r} channel (channels: "
                f"{list(demos.channel_names)}); pass the finger joints as "
                f"Demo(..., channels={{{FINGERS!r}: fingers (T, d_f)}})"
            )
        if ORIENTATION in demos.channel_names:
            width = demos[0].channels[ORIENTATION].shape[1]
            if width != 3:
                raise DemoError(
                    f"reach-grasp set: channel {ORIENTATION!r} has {width} columns, expected 3 "
                    "(rotation vector of R_grasp^T R_hand, rad)"
                )
        tols = (("finger_tol", self.finger_tol), ("orientation_tol", self.orientation_tol))
        for what, tol in tols:
            if not (isinstance(tol, (int, float, np.floating)) and tol >= 0):
                raise DemoError(f"reach-grasp set: {what} must be a number >= 0, got {tol!r}")
        object.__setattr__(self, "grasp_posture", self._posture())
        object.__setattr__(self, "grasp_quat", self._quat())
        object.__setattr__(self, "perturbation_times", self._times())
        self._check_ends()

    def _posture(self) -> np.ndarray:
        d_f = self.demos[0].channels[FINGERS].shape[1]
        if self.grasp_posture is None:
            posture = np.mean([d.channels[FINGERS][-1] for d in self.demos], axis=0)
        else:
            posture = np.array(self.grasp_posture, dtype=np.float64, copy=True)
            if posture.shape != (d_f,):
                raise DemoError(
                    f"reach-grasp set: grasp_posture has shape {posture.shape} but the "
                    f"{FINGERS!r} channel has d_f = {d_f} columns; give one value per finger joint"
                )
            if not np.all(np.isfinite(posture)):
                raise DemoError(f"reach-grasp set: grasp_posture {posture} is not finite")
        posture.flags.writeable = False
        return posture

    def _quat(self) -> np.ndarray:
        given = IDENTITY_QUAT if self.grasp_quat is None else self.grasp_quat
        quat = np.array(given, dtype=np.float64, copy=True)
        if quat.shape != (4,) or not np.all(np.isfinite(quat)):
            raise DemoError(
                f"reach-grasp set: grasp_quat must be a finite (4,) quaternion (w, x, y, z), "
                f"got {np.asarray(given)!r}"
            )
        if abs(np.linalg.norm(quat) - 1.0) > 1e-6:
            raise DemoError(
                f"reach-grasp set: grasp_quat {quat} has norm {np.linalg.norm(quat):.6g}, "
                "not 1; normalise it before passing it"
            )
        quat.flags.writeable = False
        return quat

    def _times(self) -> tuple[float | None, ...]:
        n = len(self.demos)
        if self.perturbation_times is None:
            return (None,) * n
        times = tuple(self.perturbation_times)
        if len(times) != n:
            raise DemoError(
                f"reach-grasp set: perturbation_times has {len(times)} entries for {n} demos; "
                "give one per demo (None for an unperturbed one)"
            )
        out: list[float | None] = []
        for i, (tp, demo) in enumerate(zip(times, self.demos)):
            if tp is None:
                out.append(None)
                continue
            if not isinstance(tp, (int, float, np.integer, np.floating)) or not np.isfinite(tp):
                raise DemoError(
                    f"reach-grasp set: {_label(i)} has perturbation time {tp!r}; "
                    "give a finite time in seconds or None"
                )
            if not demo.t[0] <= tp <= demo.t[-1]:
                raise DemoError(
                    f"reach-grasp set: {_label(i)} has perturbation time {float(tp):g} s "
                    f"outside its time span [{demo.t[0]:g}, {demo.t[-1]:g}] s"
                )
            out.append(float(tp))
        return tuple(out)

    def _check_ends(self) -> None:
        for i, demo in enumerate(self.demos):
            gap = float(np.max(np.abs(demo.channels[FINGERS][-1] - self.grasp_posture)))
            if gap > self.finger_tol:
                raise DemoError(
                    f"reach-grasp set: {_label(i)} ends with fingers "
                    f"{np.array2string(demo.channels[FINGERS][-1], precision=3)}, {gap:.3g} "
                    f"from the grasp posture {np.array2string(self.grasp_posture, precision=3)} "
                    f"(allowed: finger_tol = {self.finger_tol:g}); check that the demos end "
                    "in the same grasp, or pass a larger finger_tol"
                )
            if self.has_orientation:
                gap = float(np.max(np.abs(demo.channels[ORIENTATION][-1])))
                if gap > self.orientation_tol:
                    raise DemoError(
                        f"reach-grasp set: {_label(i)} ends with orientation "
                        f"{np.array2string(demo.channels[ORIENTATION][-1], precision=3)} rad, "
                        f"{gap:.3g} from 0 (allowed: orientation_tol = {self.orientation_tol:g}); "
                        "express it relative to the grasp orientation, or pass a larger "
                        "orientation_tol"
                    )

    @property
    def n_fingers(self) -> int:
        """Number of finger joints ``d_f``."""
        return int(self.grasp_posture.shape[0])

    @property
    def hand_dim(self) -> int:
        """Dimension ``d`` of the hand position (3 for a robot)."""
        return self.demos.dim

    @property
    def has_orientation(self) -> bool:
        """Whether the demos carry the ``"orientation"`` channel."""
        return ORIENTATION in self.demos.channel_names

    @property
    def joint_dim(self) -> int:
        """Dimension of the joint state ``s = [x, o?, f]``."""
        return self.hand_dim + (3 if self.has_orientation else 0) + self.n_fingers

    def _hand_tol(self) -> float:
        """The hand end-point tolerance of :attr:`demos`, in metres."""
        if self.demos.end_atol is not None:
            return float(self.demos.end_atol)
        lo, hi = self.demos.bounding_box()
        return float(self.demos.end_tol) * float(np.linalg.norm(hi - lo))

    def _slave_set(self, parts: Sequence[np.ndarray], atol: float, what: str) -> DemoSet:
        demos = tuple(Demo(d.t, x, finite_difference(d.t, x)) for d, x in zip(self.demos, parts))
        dim = parts[0].shape[1]
        return DemoSet(demos, np.zeros(dim), self.demos.frame, _part_name(self.demos.name, what),
                       end_atol=atol)

    def hand_demos(self) -> DemoSet:
        """Hand transport demos: ``x`` (T, d) and ``xdot`` as stored, attractor 0, no channels."""
        demos = tuple(Demo(d.t, d.x, d.xdot) for d in self.demos)
        return DemoSet(demos, self.demos.attractor, self.demos.frame, self.demos.name,
                       self.demos.end_tol, self.demos.end_atol)

    def finger_demos(self) -> DemoSet:
        """Finger demos relative to the grasp posture.

        Returns
        -------
        DemoSet
            ``x = fingers - grasp_posture`` (T, d_f), ``xdot`` its finite difference
            (:func:`graspds.data.finite_difference`), attractor 0, end tolerance
            ``finger_tol * sqrt(d_f)`` (Euclidean).
        """
        parts = [d.channels[FINGERS] - self.grasp_posture for d in self.demos]
        return self._slave_set(parts, self.finger_tol * np.sqrt(self.n_fingers), FINGERS)

    def orientation_demos(self) -> DemoSet | None:
        """Orientation demos ``o`` (T, 3) rad with finite-difference ``xdot``, attractor 0.

        ``None`` when the demos carry no ``"orientation"`` channel.
        """
        if not self.has_orientation:
            return None
        parts = [d.channels[ORIENTATION] for d in self.demos]
        return self._slave_set(parts, self.orientation_tol * np.sqrt(3), ORIENTATION)

    def joint_demos(self) -> DemoSet:
        """Demos of the joint state ``s = [x, o (if present), f]``, attractor 0.

        Returns
        -------
        DemoSet
            ``x = s`` (T, :attr:`joint_dim`); ``xdot`` is the stored hand velocity
            followed by the finite differences of ``o`` and ``f`` (for demos built with
            :meth:`Demo.from_positions` this is the finite difference of ``s``). The
            end tolerance combines those of the parts (Euclidean).
        """
        demos = []
        for d in self.demos:
            parts = [d.x]
            if self.has_orientation:
                parts.append(d.channels[ORIENTATION])
            parts.append(d.channels[FINGERS] - self.grasp_posture)
            slaves = np.hstack(parts[1:])
            s = np.hstack(parts)
            sdot = np.hstack([d.xdot, finite_difference(d.t, slaves)])
            demos.append(Demo(d.t, s, sdot))
        atol = np.sqrt(self._hand_tol() ** 2 + self.n_fingers * self.finger_tol**2
                       + (3 * self.orientation_tol**2 if self.has_orientation else 0.0))
        return DemoSet(tuple(demos), np.zeros(self.joint_dim), self.demos.frame,
                       _part_name(self.demos.name, "joint"), end_atol=float(atol))

    def _subset(self, idx: Sequence[int]) -> ReachGraspDemoSet:
        if not len(idx):
            raise DemoError("reach-grasp set: the selection holds no demos")
        return ReachGraspDemoSet(
            self.demos[list(idx)], self.grasp_posture, self.grasp_quat,
            tuple(self.perturbation_times[i] for i in idx), self.finger_tol,
            self.orientation_tol,
        )  # fmt: skip

    def unperturbed(self) -> ReachGraspDemoSet:
        """The demos without a target switch (same posture and orientation).

        Raises
        ------
        DemoError
            If every demo is perturbed.
        """
        idx = [i for i, tp in enumerate(self.perturbation_times) if tp is None]
        if not idx:
            raise DemoError(
                "reach-grasp set: every demo is perturbed; there are no unperturbed ones"
            )
        return self._subset(idx)

    def perturbed(self) -> ReachGraspDemoSet:
        """The demos with a target switch (same posture and orientation).

        Raises
        ------
        DemoError
            If no demo is perturbed.
        """
        idx = [i for i, tp in enumerate(self.perturbation_times) if tp is not None]
        if not idx:
            raise DemoError("reach-grasp set: no demo has a perturbation time; none is perturbed")
        return self._subset(idx)

    def __len__(self) -> int:
        return len(self.demos)

    def __iter__(self) -> Iterator[Demo]:
        return iter(self.demos)

    @overload
    def __getitem__(self, index: int) -> Demo: ...

    @overload
    def __getitem__(self, index: slice | Sequence[int] | np.ndarray) -> ReachGraspDemoSet: ...

    def __getitem__(self, index):
        if isinstance(index, (int, np.integer)):
            return self.demos[index]
        if isinstance(index, slice):
            return self._subset(range(len(self))[index])
        idx = np.asarray(index)
        if idx.ndim != 1 or idx.dtype.kind not in "iu":
            raise TypeError(
                "ReachGraspDemoSet indices must be an int, a slice or a 1-D sequence of ints, "
                f"got {index!r}"
            )
        return self._subset([int(i) for i in idx])

    def __reduce__(self) -> tuple:
        return (type(self), (self.demos, self.grasp_posture, self.grasp_quat,
                             self.perturbation_times, self.finger_tol, self.orientation_tol))

    def __repr__(self) -> str:
        n_pert = sum(tp is not None for tp in self.perturbation_times)
        return (
            f"ReachGraspDemoSet(n_demos={len(self)}, hand_dim={self.hand_dim}, "
            f"n_fingers={self.n_fingers}, orientation={self.has_orientation}, "
            f"perturbed={n_pert})"
        )


def pre_perturbation_speed(demo: Demo, t_p: float) -> float:
    """Mean hand speed ``vbar`` (m/s) of ``demo`` over ``[t_0, T_p]`` (thesis Fig. 2.11(a)):
    the path length (trapezoid integral of ``|xdot|``) divided by ``T_p - t_0``; 0 when
    ``T_p = t_0``."""
    speed = np.linalg.norm(demo.xdot, axis=1)
    path = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(demo.t))])
    span = t_p - float(demo.t[0])
    return float(np.interp(t_p, demo.t, path)) / span if span > 0 else 0.0


@dataclass(frozen=True)
class ReopeningStats:
    """How the fingers reopened after each target switch (thesis Fig. 2.11).

    All arrays have one entry per perturbed demo, in set order.

    Attributes
    ----------
    index : ndarray of int, shape (n,)
        0-based index of the demo in the set.
    perturbation_time : ndarray, shape (n,)
        ``T_p``, s.
    mean_hand_speed : ndarray, shape (n,)
        ``vbar`` (:func:`pre_perturbation_speed`), m/s.
    amplitude : ndarray, shape (n,)
        The largest drop of the mean finger curl ``fbar`` after ``T_p``:
        ``max_{T_p <= t1 <= t2} fbar(t1) - fbar(t2)``, curl units
        (:func:`graspds.metrics.reopening`).
    peak_speed : ndarray, shape (n,)
        Largest ``-dfbar/dt`` (finite differences) over ``[t1, t2]``, curl/s.
    time_of_minimum : ndarray, shape (n,)
        ``t2``, the end of the drop, s.
    """

    index: np.ndarray
    perturbation_time: np.ndarray
    mean_hand_speed: np.ndarray
    amplitude: np.ndarray
    peak_speed: np.ndarray
    time_of_minimum: np.ndarray


def reopening_stats(demos: ReachGraspDemoSet, smooth_window: int | None = None) -> ReopeningStats:
    """Measure the pre-switch hand speed and the fingers' reopening of perturbed demos.

    These are the quantities of thesis Fig. 2.11: (a) reopening amplitude against the
    mean hand speed before the perturbation, (b) reopening speed against amplitude.

    Parameters
    ----------
    demos : ReachGraspDemoSet
        Demos with ``perturbation_times``; unperturbed demos are skipped.
    smooth_window : int, optional
        Odd window length (samples) of a cubic Savitzky-Golay filter applied to the
        mean curl before measuring (for noisy recordings); ``None``: raw samples.

    Returns
    -------
    ReopeningStats

    Raises
    ------
    DemoError
        If no demo is perturbed, or a demo has fewer than 3 samples after its ``T_p``.
    """
    rows = []
    for i, (demo, t_p) in enumerate(zip(demos.demos, demos.perturbation_times)):
        if t_p is None:
            continue
        t = demo.t
        fbar = demo.channels[FINGERS].mean(axis=1)
        if smooth_window is not None:
            fbar = savgol_filter(fbar, smooth_window, 3)
        after = np.flatnonzero(t >= t_p)
        if after.size < 3:
            raise DemoError(
                f"reopening_stats: {_label(i)} has {after.size} samples after its "
                f"perturbation time {t_p:g} s; at least 3 are needed"
            )
        vbar = pre_perturbation_speed(demo, t_p)
        drop = reopening(t, fbar, t_p)
        rate = -finite_difference(t, fbar[:, None])[:, 0]
        rows.append((i, t_p, vbar, drop.amplitude,
                     float(np.max(rate[drop.start:drop.end + 1])), t[drop.end]))
    if not rows:
        raise DemoError("reopening_stats: no demo has a perturbation time")
    cols = list(zip(*rows))
    return ReopeningStats(np.array(cols[0], dtype=np.int64),
                          *(np.array(c, dtype=np.float64) for c in cols[1:]))
