"""The cds bench: the coupled dynamical system of thesis Ch. 2 against the single-GMM
baseline.

``graspds bench cds --json PATH [--plots DIR] [--trials N] [--seed S]`` runs :func:`run`:

1. the 2-D minimal example (Figs. 2.3-2.8): streamlines for two ``alpha``, premature
   finger closure of CDS and single GMM from a grid of initial states
   (:mod:`.minimal`);
2. alpha/beta from perturbed demonstrations (Sec. 2.5.2, Figs. 2.11-2.12) and the
   per-step cost of the full 3-D position + orientation + 6-finger model
   (:mod:`.fitting`);
3. the robot experiments in simulation, when the ``sim`` extra is installed: two-ball
   target switch, pinch -> power grasp switch, random pushes, falling object
   (:mod:`.experiments`), each power grasp of a ball ending at that ball's own final
   finger posture (``models.ball_posture``) over the 3-4.5 cm balls the simulation's
   grasps support, with success by radius (``*_by_radius``);
4. the ablations beside them (:mod:`.ablations`): without the hand speed floor, with K
   fixed, and with one final posture for every ball, for the CDS and the baseline.

Seeds (DESIGN.md "Honest benchmarks"): constants were chosen on the development seed
:data:`DEV_SEED` (0) only; the CLI's default is the first report seed of
:data:`REPORT_SEEDS` (2027, 2028, 2029), which no constant was chosen on. Pass
``--seed 0`` for the development figures.

Constants chosen from bench outcomes on seed 0 (each states its outcome where it is
defined): ``trials.MIN_SPEED``/``MIN_SPEED_RADIUS`` (push success; ablation
``no_speed_floor``), ``models.PRESS`` (unperturbed grasp success), ``models.SQUEEZE``
(the final posture's squeeze beyond first contact: grasp success at 3-4.5 cm; ablation
``one_posture``), ``models.DEMO_RADIUS_RANGE`` (switch and push success),
``models.CDS_COMPONENTS`` and ``GMM_COMPONENTS``, candidates instead of BIC (the reach
from home; ablation ``fixed_k``), ``models.SEDS_OPTIONS`` (reach time, finger SEDS
eigenvalues), ``demos.PINCH_TOP`` (pinch success), ``experiments.PUSH_POLICY_TIME`` (push success),
``falling.CATCH_CURL`` (catch success, chosen at the former slowed gravity), and
:mod:`graspds.sim.contact`'s contact parameters (ball penetration).

Every random draw comes from one ``numpy.random.Generator`` seeded with ``seed``; each
part gets its own child generator so its results do not depend on which others ran.
"""

from __future__ import annotations

import importlib.util
import os
from typing import Any

import numpy as np

from ..report import write_report

DEV_SEED = 0  # the seed every constant was chosen on
REPORT_SEEDS = (2027, 2028, 2029)  # the report's seeds: never used to choose a constant
STEP_US_TARGET = 50.0  # us per CDS step, 3-D position + orientation + 6 fingers
SUCCESS_TARGET = 0.98  # CDS grasp success in the switch and push experiments
DT_ADAPT_SPREAD_TARGET = 0.05  # relative spread of dT_adapt across T_p


def sim_available() -> bool:
    """Whether MuJoCo and the robosuite model files (the ``sim`` extra) are installed."""
    return all(importlib.util.find_spec(m) is not None for m in ("mujoco", "robosuite"))


def target_checks(summary: dict[str, Any]) -> dict[str, Any]:
    """The issue's targets as booleans (None where the figure is missing)."""
    def ok(key: str, test) -> bool | None:
        value = summary.get(key)
        return None if value is None else bool(test(value))

    return {
        "target_step_us_met": ok("step_us_p50", lambda v: v <= STEP_US_TARGET),
        "target_success_switch_met": ok("cds_success_rate_switch", lambda v: v >= SUCCESS_TARGET),
        "target_success_push_met": ok("cds_success_rate_push", lambda v: v >= SUCCESS_TARGET),
        "target_dT_adapt_spread_met": ok("dT_adapt_spread", lambda v: v < DT_ADAPT_SPREAD_TARGET),
    }


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None,
        quick: bool = False, trials: int | None = None,
        seed: int = REPORT_SEEDS[0]) -> dict[str, Any]:
    """Run the cds experiments and write the report.

    Parameters
    ----------
    json_path : path
        Report to write (``suite = "cds"``).
    plots_dir : path, optional
        Folder for the PNGs.
    quick : bool
        Fewer demonstrations, a coarser alpha/beta grid and few simulated trials (the
        CI test); the figures are then rough.
    trials : int, optional
        Randomized simulated trials per experiment and method (default: the sim
        module's, >= 50 for the switch and push experiments).
    seed : int
        Seed of every random draw (default the first report seed; :data:`DEV_SEED` for
        the development figures).

    Returns
    -------
    dict
        The report written to ``json_path``.
    """
    from pathlib import Path

    from .fitting import run_fitting
    from .minimal import run_minimal

    plots = None if plots_dir is None else Path(plots_dir)
    minimal_rng, fitting_rng = np.random.default_rng(seed).spawn(2)
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"seed": seed, "quick": quick}
    for part in (lambda: run_minimal(minimal_rng, plots, quick),
                 lambda: run_fitting(fitting_rng, plots, quick)):
        part_rows, part_summary = part()
        rows += part_rows
        summary.update(part_summary)
    if sim_available():
        from .experiments import run_sim_experiments

        sim_rows, sim_summary = run_sim_experiments(plots, quick=quick, trials=trials, seed=seed,
                                                    human_alpha=summary["fit_alpha_human"])
        rows += sim_rows
        summary.update(sim_summary)
        summary["step_us_p50_vs_mj_step"] = summary["step_us_p50"] / summary["mj_step_us"]
    else:
        summary["sim_skipped"] = "the sim extra (mujoco + robosuite model files) is not installed"
    summary.update(target_checks(summary))
    return write_report("cds", rows, summary, json_path)
