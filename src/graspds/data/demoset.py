"""A set of demonstrations that share an attractor and a reference frame."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DemoError
from .demo import Demo, check_demo_arrays

DEFAULT_END_TOL = 0.05
"""Default end-point tolerance: 5 % of the diagonal of the demonstrations' bounding box."""


@dataclass(frozen=True, eq=False, repr=False)
class DemoSet:
    """Demonstrations of one task that end at a common attractor.

    Parameters
    ----------
    demos : sequence of Demo
        At least one demonstration; all of the same dimension ``d`` and with the same
        channel names and widths.
    attractor : array_like, shape (d,), optional
        The target every demonstration ends at. Default: the mean of the end points.
    frame : str, default ``"world"``
        Name of the reference frame the positions are expressed in.
    name : str, default ``""``
        A label (e.g. the LASA shape name).
    end_tol : float, default 0.05
        Allowed distance of each end point from the attractor, as a fraction of the
        diagonal of the demonstrations' bounding box (``||hi - lo||``, see
        :meth:`bounding_box`). Ignored when ``end_atol`` is given.
    end_atol : float, optional
        Allowed distance in position units, replacing the relative ``end_tol``.

    Raises
    ------
    DemoError
        An empty set, a demo whose dimension or channels differ from demo 0, a
        non-finite or wrongly shaped attractor, or a demo whose end point is farther
        from the attractor than the tolerance. Messages name the demo by its 0-based
        index. Nothing is dropped or repaired.

    Notes
    -----
    Indexing with an int returns a :class:`Demo`; with a slice or a list of ints it
    returns a new ``DemoSet`` holding the same attractor, frame, name and tolerances
    (the attractor is *not* re-estimated from the subset).
    """

    demos: tuple[Demo, ...]
    attractor: np.ndarray | None = None
    frame: str = "world"
    name: str = ""
    end_tol: float = DEFAULT_END_TOL
    end_atol: float | None = None

    def __post_init__(self) -> None:
        demos = tuple(self.demos)
        if not demos:
            raise DemoError("demo set is empty: at least one demonstration is needed")
        for i, demo in enumerate(demos):
            if not isinstance(demo, Demo):
                raise DemoError(
                    f"demo {i} (0-based index) is a {type(demo).__name__}, not a Demo; "
                    "build it with Demo(t, x, xdot) or Demo.from_positions(t, x)"
                )
        ref = demos[0]
        ref_channels = {k: v.shape[1] for k, v in ref.channels.items()}
        for i, demo in enumerate(demos[1:], start=1):
            if demo.dim != ref.dim:
                raise DemoError(
                    f"demo {i} (0-based index) has dimension {demo.dim} but demo 0 has "
                    f"{ref.dim}; all demos of a set must have the same dimension"
                )
            chans = {k: v.shape[1] for k, v in demo.channels.items()}
            if chans != ref_channels:
                raise DemoError(
                    f"demo {i} (0-based index) has channels {chans} but demo 0 has "
                    f"{ref_channels}; all demos of a set need the same channel names and widths"
                )
        if not isinstance(self.frame, str) or not isinstance(self.name, str):
            raise DemoError("demo set: frame and name must be strings")
        if self.attractor is None:
            attractor = np.mean([d.end for d in demos], axis=0)
        else:
            attractor = np.array(self.attractor, dtype=np.float64, copy=True)
            if attractor.shape != (ref.dim,):
                raise DemoError(
                    f"demo set: attractor has shape {attractor.shape}, expected ({ref.dim},) "
                    "to match the demos' dimension"
                )
            if not np.all(np.isfinite(attractor)):
                raise DemoError(f"demo set: attractor {attractor} is not finite")
        attractor.flags.writeable = False
        object.__setattr__(self, "demos", demos)
        object.__setattr__(self, "attractor", attractor)
        self._check_end_points()

    def _check_end_points(self) -> None:
        lo, hi = self.bounding_box()
        if self.end_atol is not None:
            if not self.end_atol >= 0:
                raise DemoError(f"demo set: end_atol must be >= 0, got {self.end_atol}")
            tol = float(self.end_atol)
            rule = f"end_atol = {tol:g}"
        else:
            if not self.end_tol >= 0:
                raise DemoError(f"demo set: end_tol must be >= 0, got {self.end_tol}")
            diag = float(np.linalg.norm(hi - lo))
            tol = float(self.end_tol) * diag
            rule = f"end_tol = {self.end_tol:g} x bounding-box diagonal {diag:.4g} = {tol:.4g}"
        for i, demo in enumerate(self.demos):
            gap = float(np.linalg.norm(demo.end - self.attractor))
            if gap > tol:
                raise DemoError(
                    f"demo {i} (0-based index) ends at {np.array2string(demo.end, precision=4)}, "
                    f"{gap:.4g} from the attractor {np.array2string(self.attractor, precision=4)} "
                    f"(allowed: {rule}); check that the demos reach the same target, "
                    "or pass a larger end_tol / end_atol"
                )

    @classmethod
    def from_arrays(
        cls,
        trajectories: Sequence[tuple[ArrayLike, ArrayLike]],
        attractor: ArrayLike | None = None,
        frame: str = "world",
        name: str = "",
        end_tol: float = DEFAULT_END_TOL,
        end_atol: float | None = None,
    ) -> DemoSet:
        """Build a set from ``(t, x)`` pairs, with finite-difference velocities.

        Parameters
        ----------
        trajectories : sequence of (t (T_i,), x (T_i, d)) pairs
        attractor, frame, name, end_tol, end_atol
            As for :class:`DemoSet`.

        Raises
        ------
        DemoError
            As :class:`Demo` and :class:`DemoSet`; messages name the demo index.
        """
        demos = []
        for i, (t, x) in enumerate(trajectories):
            t_arr, x_arr, _, _ = check_demo_arrays(t, x, None, None, f"demo {i} (0-based index)")
            demos.append(Demo.from_positions(t_arr, x_arr))
        return cls(tuple(demos), attractor, frame, name, end_tol, end_atol)

    def __len__(self) -> int:
        return len(self.demos)

    def __reduce__(self) -> tuple:
        # Rebuild through __init__ so that unpickled arrays are read-only again.
        return (type(self), (self.demos, self.attractor, self.frame, self.name,
                             self.end_tol, self.end_atol))

    def __iter__(self) -> Iterator[Demo]:
        return iter(self.demos)

    @overload
    def __getitem__(self, index: int) -> Demo: ...

    @overload
    def __getitem__(self, index: slice | Sequence[int] | np.ndarray) -> DemoSet: ...

    def __getitem__(self, index):
        if isinstance(index, (int, np.integer)):
            return self.demos[index]
        if isinstance(index, slice):
            chosen = self.demos[index]
        else:
            idx = np.asarray(index)
            if idx.ndim != 1 or idx.dtype.kind not in "iu":
                raise TypeError(
                    "DemoSet indices must be an int, a slice or a 1-D sequence of ints, "
                    f"got {index!r}"
                )
            chosen = tuple(self.demos[int(i)] for i in idx)
        return self.with_demos(chosen)

    def with_demos(self, demos: Sequence[Demo]) -> DemoSet:
        """A new set with other demos but the same attractor, frame, name and tolerances."""
        return DemoSet(tuple(demos), self.attractor, self.frame, self.name, self.end_tol, self.end_atol)

    @property
    def dim(self) -> int:
        """Position dimension ``d``."""
        return self.demos[0].dim

    @property
    def n_samples(self) -> int:
        """Total number of samples ``N`` over all demos."""
        return sum(d.n_samples for d in self.demos)

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Names of the extra channels every demo carries."""
        return tuple(self.demos[0].channels)

    def positions(self) -> np.ndarray:
        """All positions, demo after demo, shape (N, d)."""
        return np.concatenate([d.x for d in self.demos], axis=0)

    def velocities(self) -> np.ndarray:
        """All velocities, demo after demo, shape (N, d), aligned with :meth:`positions`."""
        return np.concatenate([d.xdot for d in self.demos], axis=0)

    def times(self) -> np.ndarray:
        """All time stamps, demo after demo, shape (N,)."""
        return np.concatenate([d.t for d in self.demos], axis=0)

    def channel(self, name: str) -> np.ndarray:
        """One extra channel of all demos, demo after demo, shape (N, k)."""
        if name not in self.demos[0].channels:
            raise KeyError(f"no channel {name!r}; this set has {list(self.channel_names)}")
        return np.concatenate([d.channels[name] for d in self.demos], axis=0)

    def demo_ids(self) -> np.ndarray:
        """0-based demo index of each row of :meth:`positions`, shape (N,), int64."""
        return np.repeat(np.arange(len(self.demos)), [d.n_samples for d in self.demos])

    def starts(self) -> np.ndarray:
        """First position of each demo, shape (n_demos, d)."""
        return np.array([d.start for d in self.demos])

    def ends(self) -> np.ndarray:
        """Last position of each demo, shape (n_demos, d)."""
        return np.array([d.end for d in self.demos])

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box around all positions: ``(lo (d,), hi (d,))``."""
        x = self.positions()
        return x.min(axis=0), x.max(axis=0)

    def __repr__(self) -> str:
        return (
            f"DemoSet(name={self.name!r}, frame={self.frame!r}, n_demos={len(self)}, "
            f"dim={self.dim}, attractor={np.array2string(self.attractor, precision=4)})"
        )

