"""Leading-axis batching shared by the public geometry functions.

Every public function takes one element (``(3,)``, ``(4,)``, ``(3, 3)``) or a stack of
them with any leading shape; the compiled kernels see a C-contiguous float64 array of
rows, so each kernel is compiled once.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def _array(a, tail: tuple[int, ...], name: str) -> np.ndarray:
    arr = a if type(a) is np.ndarray and a.dtype == np.float64 else np.asarray(a, np.float64)
    k = len(tail)
    if arr.shape[arr.ndim - k:] != tail or arr.ndim < k:
        raise ParameterError(f"{name} must have shape (..., {', '.join(map(str, tail))}), "
                             f"got {arr.shape}")
    return arr


def _rows(arr: np.ndarray, tail: tuple[int, ...]) -> np.ndarray:
    rows = arr.reshape((-1,) + tail)
    return rows if rows.flags.c_contiguous else np.ascontiguousarray(rows)


def as_rows(a, tail: tuple[int, ...], name: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """``a`` as a C-contiguous float64 array of shape ``(n, *tail)`` and its leading shape.

    Raises
    ------
    ParameterError
        ``a`` does not end in ``tail``.
    """
    arr = _array(a, tail, name)
    return _rows(arr, tail), arr.shape[:arr.ndim - len(tail)]


def broadcast_rows(a, a_tail: tuple[int, ...], a_name: str, b, b_tail: tuple[int, ...],
                   b_name: str) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Two operands broadcast over their leading axes, each as rows (see :func:`as_rows`)."""
    A, B = _array(a, a_tail, a_name), _array(b, b_tail, b_name)
    lead_a, lead_b = A.shape[:A.ndim - len(a_tail)], B.shape[:B.ndim - len(b_tail)]
    lead = lead_a
    if lead_a != lead_b:
        try:
            lead = np.broadcast_shapes(lead_a, lead_b)
        except ValueError:
            raise ParameterError(f"{a_name} {A.shape} and {b_name} {B.shape} do not broadcast "
                                 "over their leading axes") from None
        A, B = np.broadcast_to(A, lead + a_tail), np.broadcast_to(B, lead + b_tail)
    return _rows(A, a_tail), _rows(B, b_tail), lead


def map_rows(one, rows_kernel, a, tail: tuple[int, ...], out_tail: tuple[int, ...],
             name: str) -> np.ndarray:
    """``out[i] = f(a[i])`` over the leading axes of ``a`` (..., *tail).

    ``one(x, out)`` is the compiled kernel of one element, called directly for a single
    element (the per-step path); ``rows_kernel(X, out)`` loops it over rows.
    """
    arr = _array(a, tail, name)
    if arr.ndim == len(tail):
        out = np.empty(out_tail)
        one(arr if arr.flags.c_contiguous else np.ascontiguousarray(arr), out)
        return out
    rows = _rows(arr, tail)
    out = np.empty((rows.shape[0],) + out_tail)
    rows_kernel(rows, out)
    return out.reshape(arr.shape[:arr.ndim - len(tail)] + out_tail)


def map_row_pairs(one, rows_kernel, a, a_tail: tuple[int, ...], a_name: str, b,
                  b_tail: tuple[int, ...], b_name: str, out_tail: tuple[int, ...]) -> np.ndarray:
    """``out[i] = f(a[i], b[i])`` over the broadcast leading axes (see :func:`map_rows`)."""
    A, B = _array(a, a_tail, a_name), _array(b, b_tail, b_name)
    if A.ndim == len(a_tail) and B.ndim == len(b_tail):
        out = np.empty(out_tail)
        one(A if A.flags.c_contiguous else np.ascontiguousarray(A),
            B if B.flags.c_contiguous else np.ascontiguousarray(B), out)
        return out
    A, B, lead = broadcast_rows(A, a_tail, a_name, B, b_tail, b_name)
    out = np.empty((A.shape[0],) + out_tail)
    rows_kernel(A, B, out)
    return out.reshape(lead + out_tail)
