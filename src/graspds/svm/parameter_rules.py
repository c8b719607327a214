"""Data-driven hyper-parameters of an epsilon-SVR tube (Cherkassky & Ma 2004).

For targets ``y`` (n,) with mean ``m``, standard deviation ``s`` and noise standard
deviation ``sigma_n``:

    C = max(|m + 3 s|, |m - 3 s|),     epsilon = 3 sigma_n sqrt(ln(n) / n)

(Cherkassky & Ma, "Practical selection of SVM parameters and noise estimation for SVM
regression", Neural Networks 17, 2004). The gsvm bench applies them to the value and
the gradient tubes of the noisy sine cases of thesis Sec. 4.4.1, for which the thesis
gives no ``C`` or ``epsilon``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError


def cherkassky_ma(targets: ArrayLike, noise_std: float) -> tuple[float, float]:
    """``(C, epsilon)`` of an SVR tube on ``targets`` (n,) with noise std ``noise_std``
    (same unit as the targets); see the module docstring.

    Raises
    ------
    ParameterError
        Fewer than two finite targets or a negative ``noise_std``.
    """
    y = np.asarray(targets, dtype=np.float64).ravel()
    if y.size < 2 or not np.all(np.isfinite(y)):
        raise ParameterError(f"cherkassky_ma needs at least 2 finite targets, got {y.size}")
    if not noise_std >= 0:
        raise ParameterError(f"cherkassky_ma: noise_std={noise_std!r} must be >= 0")
    n = y.size
    m, s = float(np.mean(y)), float(np.std(y))
    return max(abs(m + 3 * s), abs(m - 3 * s)), 3.0 * noise_std * np.sqrt(np.log(n) / n)
