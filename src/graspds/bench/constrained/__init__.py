"""``graspds bench constrained``: the constraint-aware DS against SEDS, LPV-DS and MT on
the simulated bolt-channel task (constraint paper, seed 001, Sec. III, Table III, Fig. 6).

``graspds bench constrained --json PATH [--plots DIR] [--seed S] [--trials N]
[--perturbed M] [--quick]`` runs :func:`run`:

1. **Demonstrations** recorded the way the paper recorded them, by scripted kinesthetic
   teaching in simulation (:func:`graspds.sim.record_tool_path_demos`): 6 full
   demonstrations (approach, grasp, path) and 3 fail demonstrations, with the tool pose
   as a biased, noisy tracker reports it; written to ``demos.npz`` and read back with
   :func:`graspds.data.load_tool_use_demos`.
2. **Methods** (:mod:`.methods`), all fitted on that one file.
3. **Table III**: ``N`` (default 20) trials per method, post-grasp, holding the tool,
   from the same initial configurations: the proposed method's estimated via point
   first, then random poses around it (:data:`.experiments.START_POSITION_SD`,
   :data:`.experiments.START_YAW_SD`); success / total, success rate and smoothness
   ``1 / (1 + S)`` (:func:`graspds.metrics.acceleration_smoothness` of the measured
   grasp-frame path).
4. **Perturbed**: ``M`` (default 100) trials of the proposed method
   (:data:`PERTURBED_METHODS`), each with an unseen slot placement, a random start
   and a mid-path push (:mod:`.experiments`).
5. **Reversed**: leave the channel through its entry from the target, with Eq. (7) as
   written (``success_reversed``) and with the route run backwards
   (``success_retrace``, :mod:`graspds.constraints.retrace`).
6. **Second task** (Sec. III-C): a plate lowered into a rack with leaning pins
   (:class:`graspds.sim.PlateRackConfig`), its own 6 + 3 demonstrations recorded the same
   way (``second_task_demos.npz``), the proposed method and MT on ``K`` (default 10)
   trials from its estimated via point and random starts around it
   (``success_second_task_proposed``, ``success_second_task_mt``).

Execution is the paper's: task twist -> Jacobian inverse -> integrated joint targets ->
variable-impedance joint PD (Eqs. (15)-(16)), real gravity, joint limits and contact
(:func:`graspds.sim.run_tool_path_trial`). A jam is a tool contact force over 20 N, a
penetration over 3 mm, or no progress for 2 s.

Seeds: ``--seed`` (default :data:`REPORT_SEED`) seeds the demonstrations, the starts,
the unseen targets and the pushes. Development happened on seeds
:data:`DEVELOPMENT_SEEDS`; the report seed was not run before the constants below were
fixed.

Constants and what chose them:

- The trial constants of :mod:`.experiments` (start spread 2 cm / 5 deg, unseen targets
  within +-3 cm / +-0.2 rad, a 10 N push for 0.3 s, 20 s budget) were set before any
  learned method ran; the scene's own checks (the scripted demonstrator passes with
  6 deg of heading error and jams from 10 deg; a 40 N push mid-channel jams even the
  scripted demonstrator, 10-20 N do not) bounded the push and the target range.
- The proposed method's options in :data:`.methods.PROPOSED` (see its docstring) were
  chosen on development seed 0 from kinematic rollouts and trials; the paper's own
  settings are run beside it as ``proposed-paper`` so that the effect is visible.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ...constraints import TargetFrameDS
from ..report import write_report
from ..timing import per_call_us
from .experiments import (SECOND_TASK_METHODS, draw_starts, run_perturbed, run_reversed, run_second_task,
                          run_table3, success_rate)
from .methods import METHODS, fit_methods

REPORT_SEED = 2027
"""Default seed of the report runs (never used while choosing constants)."""
DEVELOPMENT_SEEDS = (0, 1)
"""Seeds the constants were chosen on."""
PERTURBED_METHODS = ("proposed", "proposed-world-frame")
"""Methods run on the perturbed trials (each costs about as much as Table III)."""


def step_timings(policy_model, tps) -> dict[str, float]:
    """Median one-state cost (us) of the proposed method's step as the robot runs it
    (``step_us_p50``: :class:`graspds.constraints.TargetFrameDS` around the compiled law)
    and of the compiled law alone, with the in-run references: the same law in NumPy,
    scikit-learn's ``GaussianProcessRegressor.predict`` of the six GPs on one input (what
    a direct port would pay per step), and one ``mj_step`` of the scene."""
    import mujoco
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    model = policy_model.model if isinstance(policy_model, TargetFrameDS) else policy_model
    r_tar, R_tar = tps.target_pose()
    r, R = policy_model.via_pose(r_tar, R_tar)
    r, R = np.ascontiguousarray(r), np.ascontiguousarray(R)
    step = per_call_us(lambda: policy_model.step_pose(r, R, r_tar, R_tar))
    law_us = per_call_us(lambda: model.step_pose(r, R, r_tar, R_tar))
    numpy_us = per_call_us(lambda: model.desired_velocity(r[None], R[None], r_tar, R_tar), calls=200)
    gps = []
    for d in range(6):
        kernel = (ConstantKernel(model.gp_signal_variance_[d], "fixed")
                  * RBF(model.gp_length_scale_[d], "fixed") + WhiteKernel(model.gp_noise_[d], "fixed"))
        gps.append(GaussianProcessRegressor(kernel, optimizer=None).fit(model.gp_X_, model.gp_Y_[:, d]))
    x = model.gp_X_[:1]
    sklearn_us = per_call_us(lambda: [gp.predict(x) for gp in gps], calls=50)
    m, d = tps.scene.model, tps.scene.data
    mj_us = per_call_us(lambda: mujoco.mj_step(m, d), calls=500)
    return {"step_us_p50": step, "step_law_us": law_us, "step_numpy_us": numpy_us, "step_vs_numpy": step / numpy_us,
            "sklearn_gp_predict_us": sklearn_us, "step_vs_sklearn_gp_predict": step / sklearn_us,
            "mj_step_us": mj_us, "step_vs_mj_step": step / mj_us}


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None, *,
        seed: int = REPORT_SEED, trials: int = 20, perturbed: int = 100, reversed_trials: int = 10,
        second_trials: int = 10, quick: bool = False, methods: tuple[str, ...] = METHODS) -> dict[str, Any]:
    """Run the suite (module docstring) and write the report; ``quick``: 3 + 1 demos
    (for both tasks)."""
    from ...data import load_tool_use_demos
    from ...sim import PlateRackConfig, ToolPathConfig, ToolPathScene, record_tool_path_demos

    plots = Path(plots_dir) if plots_dir is not None else None
    out = plots if plots is not None else Path(json_path).parent
    out.mkdir(parents=True, exist_ok=True)
    r_demo, r_start, r_pert, r_rev, r_second = (np.random.default_rng(s)
                                                for s in np.random.SeedSequence(seed).spawn(5))
    config = ToolPathConfig()
    t0 = time.perf_counter()
    n_success, n_fail = (3, 1) if quick else (6, 3)
    record_tool_path_demos(int(r_demo.integers(2**31)), n_success=n_success, n_fail=n_fail,
                           path=out / "demos.npz", config=config)
    record_s = time.perf_counter() - t0
    demos = load_tool_use_demos(out / "demos.npz")

    fitted = fit_methods(demos, seed, methods)
    proposed = fitted["proposed"]
    tps = ToolPathScene(config)
    target = tps.target_pose()
    starts = draw_starts(r_start, proposed.model.via_pose(*target), trials)
    rows, results = run_table3(fitted, tps, starts)
    summary: dict[str, Any] = {"seed": seed, "n_demos_success": len(demos.successes),
                               "n_demos_fail": len(demos.failures), "record_demos_s": record_s,
                               "fit_s": proposed.fit_s}
    for name, method in fitted.items():
        key = name.replace("-", "_")
        ok, n = success_rate(rows, experiment="table3", method=name)
        smooth = [r["smoothness"] for r in rows if r["method"] == name and r["experiment"] == "table3"]
        summary[f"success_{key}_{trials}"] = ok
        summary[f"success_rate_{key}"] = ok / n
        summary[f"smoothness_{key}"] = float(np.nanmean(smooth))
        summary[f"smoothness_{key}_std"] = float(np.nanstd(smooth))
        summary[f"fit_s_{key}"] = method.fit_s
        for k, v in method.info.items():
            summary[f"{key}_{k}"] = v
    # the key names
    summary[f"success_lpvds_{trials}"] = summary.get(f"success_lpvds_2d_{trials}")
    summary.update(step_timings(proposed.model, tps))

    pert_results = {}
    for name in PERTURBED_METHODS:
        if name in fitted and perturbed > 0:
            more, pert_results[name] = run_perturbed(fitted[name], config, np.random.default_rng(r_pert.integers(2**31)),
                                                     perturbed)
            rows += more
            ok, n = success_rate(more)
            summary[f"success_{name.replace('-', '_')}_{perturbed}_perturbed"] = ok
            summary[f"success_rate_{name.replace('-', '_')}_perturbed"] = ok / n
    if reversed_trials > 0:
        more, rev_results = run_reversed(proposed, config, reversed_trials, r_rev)
        rows += more
        for kind, key in (("eq7", "reversed"), ("retrace", "retrace")):
            ok, n = success_rate(more, reversal=kind)
            summary[f"success_{key}"] = ok
            summary[f"success_rate_{key}"] = ok / n
    summary["n_trials_table3"] = trials
    second = None
    if second_trials > 0:
        second_config = PlateRackConfig()
        second_demo_seed = int(r_second.integers(2**31))
        second = run_second_task(second_config, out / "second_task_demos.npz", seed, second_demo_seed,
                                 r_second, second_trials, n_success, n_fail,
                                 tuple(m for m in SECOND_TASK_METHODS if m in methods))
        rows += second.rows
        summary["second_task"] = second_config.name
        summary["second_task_demo_seed"] = second_demo_seed
        summary["record_second_task_demos_s"] = second.record_s
        summary["n_trials_second_task"] = second_trials
        for name, method in second.methods.items():
            key = name.replace("-", "_")
            ok, n = success_rate(second.rows, method=name)
            summary[f"success_second_task_{key}"] = ok
            summary[f"success_rate_second_task_{key}"] = ok / n
            summary[f"fit_s_second_task_{key}"] = method.fit_s
        summary.update({f"second_task_{k}": v for k, v in second.scene.clearances().items()})
    if plots is not None:
        from .plots import plot_plate_rack_trials, plot_table3, save_tool_path_figure

        save_tool_path_figure(config, demos, plots / "constrained_demos.png",
                              f"{len(demos.successes)} success + {len(demos.failures)} fail demos, seed {seed}")
        plot_table3(tps, results, proposed.model, plots / "constrained_table3.png")
        if second is not None:
            plot_plate_rack_trials(second.scene, second.results, second.methods["proposed"].model,
                                   plots / "constrained_second_task.png")
    return write_report("constrained", rows, summary, json_path)


__all__ = ["DEVELOPMENT_SEEDS", "PERTURBED_METHODS", "REPORT_SEED", "run", "step_timings"]
