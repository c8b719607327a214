"""Multi-class modulation of a base velocity (thesis Eqs. 3.1-3.2), NumPy reference.

With ``n = grad h~(x)`` (h~ = max_m h_m, Sec. 3.4) and the base velocity ``v``
(the DS of the active class), the modulated velocity is::

    lambda = max(epsilon |n|^2, n^T v)          (multi-class form of Eq. 3.1)
    xdot   = lambda n / |n|^2 + v_perp,  v_perp = v - (n^T v / |n|^2) n    (Eq. 3.2)

Eq. (3.2) is written here with the component along ``n`` in the basis ``n / |n|^2``
(the text's ``lambda grad h`` taken literally rescales the base DS by ``|grad h|^2``
wherever it already climbs h, which contradicts "deflect selective components" and
the < 1 % errors of Sec. 3.5.2): where the base DS climbs h~ at rate
``>= epsilon |n|^2`` it is left unchanged; elsewhere its climbing component is
replaced by the gradient ascent ``epsilon n``, so ``dh~/dt >= epsilon |grad h~|^2``
along every flow line and h~ is a Lyapunov function (Chiang and Chu, 1996). At a
stationary point of h~ (``n = 0``) the base velocity is returned.
Boundary guard (beyond the thesis). Climbing h~ alone does not keep a flow in its
region where two one-vs-all functions are both high (between the classes the
hard-margin h_m are unconstrained): a flow can creep along an iso-line of h_m while
the runner-up h_k overtakes it. Within ``margin`` of the boundary
(``h_m - h_k < margin``, k the runner-up) the direction ``n`` is therefore
``grad (h_m - h_k)``, so the margin to the neighbour never decreases there and the
boundary ``h_m = h_k`` is never reached: every region is forward invariant. Training
points have ``h_m - h_k >= 2`` (hard margins), so a margin below 2 leaves the
modulation at the data unchanged.

The compiled counterpart is :func:`graspds.multi._kernels.modulate_one`.
"""

from __future__ import annotations

import numpy as np


def modulate(v: np.ndarray, grad: np.ndarray, epsilon: float) -> np.ndarray:
    """Modulated velocities (Eqs. 3.1-3.2) for base velocities ``v`` (n, d) and
    gradients ``grad`` (n, d) of the active h_m -> (n, d)."""
    gg = np.einsum("nd,nd->n", grad, grad)
    gv = np.einsum("nd,nd->n", grad, v)
    deflect = (gg > 0.0) & (gv < epsilon * gg)
    out = v.copy()
    c = epsilon - gv[deflect] / gg[deflect]
    out[deflect] += c[:, None] * grad[deflect]
    return out
