"""Ablations of the robot experiments, run beside them (DESIGN.md "Honest benchmarks"):
each removes one helper the reported figures rely on, for the CDS and the single-GMM
baseline alike, on the same draws for every ablation and method:

``no_speed_floor``
    the policy's hand speed floor off (``min_speed = 0`` instead of
    :data:`.trials.MIN_SPEED`);
``fixed_k``
    the hand SEDS of the CDS and the joint SEDS of the baseline with
    :data:`.models.FIXED_K` Gaussians, no choice among candidates
    (:func:`.models.fit_fixed_k_models`);
``one_posture``
    the demos' final finger posture (the model's ``grasp_posture_``) for every ball
    instead of each ball's own (:func:`.models.ball_posture`), over the same 3-4.5 cm
    balls.

Each is measured on :data:`ABLATION_SWITCH_TRIALS` two-ball switches (``T_p`` cycling
through :data:`.experiments.SWITCH_TIMES`) and :data:`ABLATION_PUSH_TRIALS` push trials
per method, drawn as the main experiments' (fewer, so the figures are rougher; compare
them with ``cds_success_rate_switch`` and ``cds_success_rate_push``).
"""

from __future__ import annotations

import numpy as np

from .experiments import SWITCH_TIMES, _push_run, _switch_run, push_setups
from .models import SimModels, fit_fixed_k_models, side_by_side_pair
from .trials import failure_summary, success_by_radius, success_rate

ABLATIONS = ("no_speed_floor", "fixed_k", "one_posture")
ABLATION_SWITCH_TRIALS, QUICK_ABLATION_SWITCH_TRIALS = 12, 1
ABLATION_PUSH_TRIALS, QUICK_ABLATION_PUSH_TRIALS = 12, 1


def _variant(name: str, models: SimModels, quick: bool, seed: int):
    """Models by method and run options of ablation ``name``."""
    by_method = {"cds": models.power, "gmm": models.power_gmm}
    if name == "no_speed_floor":
        return by_method, {"min_speed": 0.0}
    if name == "fixed_k":
        cds, gmm = fit_fixed_k_models(quick, seed)
        return {"cds": cds, "gmm": gmm}, {}
    return by_method, {"object_posture": False}


def run_ablations(models: SimModels, seed: int = 0, *, quick: bool = False,
                  switch_trials: int | None = None, push_trials: int | None = None
                  ) -> tuple[list[dict], dict]:
    """Run every ablation of :data:`ABLATIONS` (module docstring).

    Parameters
    ----------
    models : SimModels
        The experiments' fitted models.
    seed : int
        Seed of the draws (child streams ``[seed, 30]`` and ``[seed, 31]``) and of the
        fixed-K fits.
    quick : bool
        One switch and one push per method and ablation.
    switch_trials, push_trials : int, optional
        Trials per method and ablation (defaults :data:`ABLATION_SWITCH_TRIALS`,
        :data:`ABLATION_PUSH_TRIALS`).

    Returns
    -------
    rows : list of dict
        ``{method}_success_{switch|push}_{ablation}`` (fraction, with ``by_radius``).
    summary : dict
        ``{method}_success_rate_{switch|push}_{ablation}`` and ``ablation_table``
        (ablation -> those four rates).
    """
    n_switch = switch_trials or (QUICK_ABLATION_SWITCH_TRIALS if quick
                                 else ABLATION_SWITCH_TRIALS)
    n_push = push_trials or (QUICK_ABLATION_PUSH_TRIALS if quick else ABLATION_PUSH_TRIALS)
    rng = np.random.default_rng([seed, 30])
    pairs = [side_by_side_pair(rng) for _ in range(n_switch)]
    t_ps = [SWITCH_TIMES[k % len(SWITCH_TIMES)] for k in range(n_switch)]
    pushes = push_setups(n_push, np.random.default_rng([seed, 31]))
    switch_labels = [f"T_p={t}, B r={p[1].radius * 100:.1f} cm" for p, t in zip(pairs, t_ps)]
    push_labels = [f"r={b.radius * 100:.1f} cm" for b, _ in pushes]
    rows, summary, table = [], {}, {}
    for name in ABLATIONS:
        by_method, options = _variant(name, models, quick, seed)
        table[name] = {}
        for method, model in by_method.items():
            for kind, runs, radii, labels in (
                    ("switch", [_switch_run(model, p, t, **options) for p, t in zip(pairs, t_ps)],
                     [p[1].radius for p in pairs], switch_labels),
                    ("push", [_push_run(model, b, ps, **options) for b, ps in pushes],
                     [b.radius for b, _ in pushes], push_labels)):
                rate = success_rate(runs)
                rows.append({"measure": f"{method}_success_{kind}_{name}", "value": rate,
                             "unit": "fraction", "trials": len(runs),
                             "by_radius": success_by_radius(runs, radii),
                             "what": f"ablation {name} of the {kind} experiment, seed {seed}; "
                                     f"failures: {failure_summary(runs, labels)}"})
                summary[f"{method}_success_rate_{kind}_{name}"] = rate
                table[name][f"{method}_{kind}"] = rate
    summary["ablation_table"] = table
    summary["ablation_trials"] = {"switch": n_switch, "push": n_push}
    return rows, summary
