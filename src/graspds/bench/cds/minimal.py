"""Experiment 1 of ``graspds bench cds``: the thesis' 2-D minimal example (Figs. 2.3-2.8).

A 1-D hand position ``xi_x`` (m from the grasp point) and one finger ``xi_f`` (curl
relative to the grasp posture), from :func:`graspds.data.synthetic_reach_to_grasp`
with ``hand_dim=1, n_fingers=1``. Fitted on the same demonstrations:

* the CDS (:class:`graspds.coupled.CDS`) for two values of ``alpha``;
* the single mixture over ``(xi_x, xi_f)`` (:class:`graspds.coupled.ImplicitCouplingDS`,
  Gribovskaya & Billard 2009), whose coupling is only implicit.

From a grid of initial states both are rolled out and a rollout counts as a
*premature closure* (:func:`graspds.metrics.premature_closure`) when, after a reaction
time of ``REACTION_TIME``, its hand is open less than the least open demonstration at
the same hand distance, by more than ``MARGIN_FRACTION`` of the largest demonstrated
opening: it converges "from the top of the demonstration envelope" (Fig. 2.8).
A push of the hand away from the target during a reproduction (Figs. 2.4/2.5) shows
the reopening of the CDS finger, faster with larger ``alpha`` and larger with larger
``beta``, and none for the single mixture.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np

from ...coupled import CDS, ImplicitCouplingDS
from ...data import ReachGraspDemoSet, synthetic_reach_to_grasp
from ...metrics import premature_closure, reopening

ALPHAS = (1.0, 4.0)  # the two streamline plots (Fig. 2.6)
BETAS = (1.0, 3.0)  # the amplitude comparison (Fig. 2.5, right)
MARGIN_FRACTION = 0.1  # tolerated shortfall of the opening, of the largest demonstrated one
REACTION_TIME = 0.3  # s of a rollout not judged for premature closure
GRID = (9, 7)  # initial hand positions x initial fingers
DT = 0.01  # s
MAX_STEPS = 2000
PUSH_AT = 0.1  # push when the hand is this fraction of the reach from the target ...
PUSH_FRACTION = 0.2  # ... by this fraction of the reach, away from the target


def minimal_demos(random_state: np.random.Generator | int, n_demos: int = 8) -> ReachGraspDemoSet:
    """Demonstrations of the minimal example: 1-D hand, one finger, no orientation."""
    return synthetic_reach_to_grasp(n_demos, hand_dim=1, n_fingers=1, orientation=False,
                                    random_state=random_state)


def opening_envelope(demos: ReachGraspDemoSet, n_points: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """The smallest finger opening ``||f||`` any demonstration had at each hand distance:
    ``(distances (n_points,) m, opening (n_points,))`` on ``[0, the demos' shortest
    reach]``, each demo interpolated along its own (noisy, hence sorted) distances."""
    hands, fingers = demos.hand_demos(), demos.finger_demos()
    reach = min(float(np.linalg.norm(d.x[0])) for d in hands)
    grid = np.linspace(0.0, reach, n_points)
    curves = []
    for hand, finger in zip(hands, fingers, strict=True):
        dist, opening = np.linalg.norm(hand.x, axis=1), np.linalg.norm(finger.x, axis=1)
        order = np.argsort(dist)
        curves.append(np.interp(grid, dist[order], opening[order]))
    return grid, np.min(curves, axis=0)


def initial_grid(demos: ReachGraspDemoSet) -> np.ndarray:
    """Grid of initial states ``(n, 2)``: hand from 0.2 to 1.5 times the longest reach,
    finger from 1.2 times the most open demonstrated value to 15 % of it."""
    reach = max(float(np.abs(d.x[0]).max()) for d in demos.hand_demos())
    most_open = min(float(d.x.min()) for d in demos.finger_demos())
    xs = np.linspace(0.2 * reach, 1.5 * reach, GRID[0])
    fs = np.linspace(1.2 * most_open, 0.15 * most_open, GRID[1])
    gx, gf = np.meshgrid(xs, fs)
    return np.column_stack([gx.ravel(), gf.ravel()])


def premature_fraction(model, X0: np.ndarray, envelope: tuple[np.ndarray, np.ndarray],
                       margin: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Roll ``model`` out from every row of ``X0``; return the premature-closure fraction
    (after ``REACTION_TIME``), the per-start flags and the paths ``(steps + 1, n, 2)``."""
    batch = model.rollout_batch(X0, dt=DT, max_steps=MAX_STEPS, tol=1e-3, keep_paths=True)
    paths = batch.paths
    skip = int(round(REACTION_TIME / DT))
    flags = np.array([premature_closure(np.abs(paths[:, i, 0]), paths[:, i, 1], *envelope,
                                        margin=margin, skip=skip)
                      for i in range(X0.shape[0])])
    return float(flags.mean()), flags, paths


def pushed_reproduction(model, s0: np.ndarray, reach: float) -> tuple[Any, float]:
    """Reproduction from ``s0`` with the hand pushed ``PUSH_FRACTION * reach`` away from
    the target the first time it comes within ``PUSH_AT * reach`` of it (the fingers
    are then closing, as in Fig. 2.5); returns the trajectory and the push time (s)."""
    pushed_at = [np.nan]

    def perturb(t: float, s: np.ndarray) -> np.ndarray | None:
        if np.isnan(pushed_at[0]) and abs(s[0]) <= PUSH_AT * reach:
            pushed_at[0] = t
            out = s.copy()
            out[0] += np.sign(s[0]) * PUSH_FRACTION * reach
            return out
        return None

    trajectory = model.rollout(s0, dt=DT, max_steps=MAX_STEPS, tol=1e-3, perturb=perturb)
    return trajectory, float(pushed_at[0])


def push_reopening(trajectory: Any, push_time: float) -> float:
    """How far the finger reopened after the push (curl units,
    :func:`graspds.metrics.reopening`; 0 if it was never pushed)."""
    if not np.isfinite(push_time):
        return 0.0
    return reopening(trajectory.t, trajectory.x[:, 1], push_time).amplitude


def run_minimal(random_state: np.random.Generator, plots_dir: Path | None = None,
                quick: bool = False) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Fit the minimal example and measure premature closure and reopening.

    Returns rows (one per model) and summary entries ``premature_closure_cds``,
    ``premature_closure_gmm`` (fractions of the grid, CDS at ``alpha = ALPHAS[0]``) and
    ``minimal_reopening_*``.
    """
    demos = minimal_demos(random_state, n_demos=6 if quick else 8)
    seed = int(random_state.integers(2**31))
    envelope = opening_envelope(demos)
    margin = MARGIN_FRACTION * max(float(np.abs(d.x).max()) for d in demos.finger_demos())
    reach = max(float(np.abs(d.x[0]).max()) for d in demos.hand_demos())
    X0 = initial_grid(demos)
    s0 = demos.joint_demos()[0].x[0]

    # alpha and beta act at reproduction time only (Algorithm 2.1): fit once, vary them.
    fitted = CDS(orientation=False, random_state=seed).fit(demos)
    models: dict[str, Any] = {}
    for alpha, beta in [(a, BETAS[0]) for a in ALPHAS] + [(ALPHAS[0], BETAS[1])]:
        name = f"cds_alpha{alpha:g}" + (f"_beta{beta:g}" if beta != BETAS[0] else "")
        models[name] = copy.deepcopy(fitted).set_params(alpha=alpha, beta=beta)
    models["gmm"] = ImplicitCouplingDS(orientation=False, random_state=seed).fit(demos)

    rows, results = [], {}
    for name, model in models.items():
        fraction, flags, paths = premature_fraction(model, X0, envelope, margin)
        pushed, push_time = pushed_reproduction(model, s0, reach)
        results[name] = (flags, paths, pushed, push_time)
        rows.append({"experiment": "minimal", "model": name, "premature_closure": fraction,
                     "n_starts": int(X0.shape[0]), "reopening_after_push": push_reopening(pushed, push_time),
                     "push_time_s": push_time,
                     "pushed_converged": bool(pushed.converged)})
    by = {r["model"]: r for r in rows}
    cds_key = f"cds_alpha{ALPHAS[0]:g}"
    summary = {
        "premature_closure_cds": by[cds_key]["premature_closure"],
        "premature_closure_gmm": by["gmm"]["premature_closure"],
        "minimal_reopening_cds": by[cds_key]["reopening_after_push"],
        "minimal_reopening_cds_high_beta": by[f"cds_alpha{ALPHAS[0]:g}_beta{BETAS[1]:g}"]["reopening_after_push"],
        "minimal_reopening_gmm": by["gmm"]["reopening_after_push"],
        "minimal_premature_margin": margin,
    }
    if plots_dir is not None:
        from .plots import plot_minimal

        plot_minimal(Path(plots_dir), demos, models, results, X0, envelope)
    return rows, summary
