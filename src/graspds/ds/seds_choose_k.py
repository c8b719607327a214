"""Choosing the number of SEDS Gaussians among candidates by reproduction error.

BIC scores the initial mixture's density, not the dynamics SEDS ends with.
:func:`fit_seds_choosing_k` fits one SEDS per candidate ``K`` and keeps the one of
lowest :func:`graspds.ds.reproduction.reproduction_error` on the training
demonstrations.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..data import DemoSet
from ..params import POSITIVE_INT, IntSequence, validate_parameters
from .seds import SEDS
from .reproduction import reproduction_error


K_CANDIDATES = [None, *POSITIVE_INT, IntSequence(1)]
"""Constraint (:mod:`graspds.params`) of a number of SEDS Gaussians: None (BIC), one
``K`` or a sequence of distinct candidates for :func:`fit_seds_choosing_k`."""


def check_candidates(owner: str, name: str, value: Any) -> None:
    """ParameterError naming ``name`` unless ``value`` satisfies :data:`K_CANDIDATES`."""
    validate_parameters(owner, {name: K_CANDIDATES}, {name: value})


def fit_seds_choosing_k(n_components: int | Sequence[int] | None, demos: DemoSet,
                        **seds_kwargs: Any) -> SEDS:
    """A SEDS fitted on ``demos``, with ``K`` chosen among candidates.

    Parameters
    ----------
    n_components : int, None or sequence of int
        One ``K`` (or None: BIC) fits a single SEDS; a sequence fits one SEDS per
        candidate (same ``random_state``) and keeps the one whose rollouts from the
        demos' starts reproduce them best (mean DTW distance, position units; ties go
        to the first candidate).
    demos : DemoSet
    **seds_kwargs
        Further :class:`SEDS` hyper-parameters.

    Returns
    -------
    SEDS
        Fitted; a sequence's winner has ``n_components`` set to its ``K``.
    """
    if not isinstance(n_components, (list, tuple)):
        return SEDS(n_components, **seds_kwargs).fit(demos)
    best = None
    for k in n_components:
        model = SEDS(int(k), **seds_kwargs).fit(demos)
        error = reproduction_error(model, demos)
        if best is None or error < best[0]:
            best = (error, model)
    return best[1]
