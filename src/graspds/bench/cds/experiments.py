"""Robot experiments of the CDS bench (thesis Sec. 2.5.3) on the simulated Panda + Inspire
hand, driven by :class:`graspds.sim.coupled_policy.CoupledPolicy`.

2. Two-ball target switch (Figs. 2.13, 2.14, Table 2.1): reach for ball A, the target
   switches to ball B at ``T_p`` in :data:`SWITCH_TIMES`; grasp success of the CDS and
   of the single-GMM baseline (lift test), finger reopening, ``dT_adapt`` per ``T_p``
   and versus ``alpha``.
3. Grasp-type switch (Figs. 2.16, 2.17): reach for a thin tool with the pinch model,
   switch to a ball and the power model (a keyed set of two CDS).
4. Pushes (Fig. 2.18): the hand is displaced once or twice during the reach (a reflex
   moving the arm away, then the model takes over from the new state).
5. Falling object (Fig. 2.15) at real gravity: a ball released above the catch zone is
   caught palm-up from the ready pose at the catch point predicted from its free
   fall; ``alpha`` is set from the time to intercept (:mod:`.falling`).

Models and demos: :mod:`.models`; one trial and its measures:
:mod:`.trials`; plots: :mod:`.robot_plots`.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...sim.grasp_trials import sample_ball_trials
from ...sim.coupled_policy import HeadingFrame
from ...sim.objects import Cylinder
from ...sim.perturbations import PushEndEffector, SwapTarget
from . import robot_plots as plots
from .falling import FALL_TRIALS, QUICK_FALL_TRIALS, experiment_falling
from .demos import HAND
from .models import (PINCH_POINT, RADIUS_RANGE, TOOL_HALF_HEIGHT, TOOL_RADIUS,
                             SimModels,
                             fit_sim_models, side_by_side_pair, tool_offset)
from .trials import (ADAPT_TOL, CoupledRun, adaptation_measures, ball_object, ball_postures,
                     failure_summary, hold_points, inferred_reference, mean_curl_reopening,
                     object_frame_positions, run_coupled, success_by_radius, success_rate,
                     with_alpha)

SWITCH_TIMES = (1.2, 1.5, 1.8, 2.1)  # s
SWITCH_POLICY_TIME = 7.5  # s before the lift test
SWITCH_TRIALS, QUICK_SWITCH_TRIALS = 52, 4
ALPHA_FACTORS = (0.1, 0.25, 0.5, 1.0, 2.0)  # times the robot's alpha
ALPHA_SWITCH_TIME = 1.5  # s
ALPHA_TRIALS, QUICK_ALPHA_TRIALS = 4, 1  # per alpha
PUSH_TRIALS, QUICK_PUSH_TRIALS = 50, 2
#: Placements of the pinch -> power switch (Table 2.1), each run at every T_p (quick: at
#: 1.5 s only): with 12, the standard error of each T_p's mean dT_adapt is 0.12-0.15 s
#: (5 % of it; the placements' spread, common to every T_p) and of the spread of the
#: means 2.8 % (seed 0), in about 3.5 min of the bench's time.
GRASP_SWITCH_PAIRS, QUICK_GRASP_SWITCH_PAIRS = 12, 1
PINCH_TRIALS, QUICK_PINCH_TRIALS = 4, 0  # pinch-only control trials
#: Policy time (s) of a push trial before the lift test: a push at up to 3 s leaves a
#: re-reach of about the switch's dT_reach and the closure (chosen by push trials that
#: ended short of the grasp with 6.5 s).
PUSH_POLICY_TIME = 8.0
PUSH_WINDOW = (0.5, 3.0)  # s: when pushes happen
PUSH_DISTANCE = (0.05, 0.12)  # m
TARGET_SUCCESS = 0.98
TARGET_DT_SPREAD = 0.05


def _nanmean(values: np.ndarray) -> float:
    return float(np.nanmean(values)) if np.any(np.isfinite(values)) else float("nan")


def _nanstd(values: np.ndarray) -> float:
    return float(np.nanstd(values)) if np.sum(np.isfinite(values)) > 1 else float("nan")


def _spread(values) -> float:
    """(max - min) / mean of the finite values (nan with fewer than two)."""
    v = np.array([x for x in values if np.isfinite(x)])
    return float((v.max() - v.min()) / v.mean()) if v.size > 1 and v.mean() > 0 else float("nan")


#: Bootstrap resamples (over placements) of the standard error of a dT_adapt spread.
SPREAD_BOOTSTRAP = 2000


def tp_statistics(dts: np.ndarray, rng: np.random.Generator) -> dict:
    """Table 2.1 statistics of recovery times ``dts`` (n_placements, n_T_p) s, every
    placement run at every ``T_p`` (nan: not recovered): per ``T_p`` the mean, its
    standard error ``sd / sqrt(n)`` and the count ``n`` of the finite values, the spread
    of the means (:func:`_spread`) and its standard error, the standard deviation of
    the spread over SPREAD_BOOTSTRAP resamples of the placements (paired: a resample
    keeps a placement's every ``T_p``)."""
    dts = np.asarray(dts, float)
    finite = np.isfinite(dts)
    n = finite.sum(axis=0)
    means = np.array([_nanmean(col) for col in dts.T])
    se = np.array([np.nanstd(col, ddof=1) / np.sqrt(k) if k > 1 else np.nan
                   for col, k in zip(dts.T, n)])
    boot = []
    for _ in range(SPREAD_BOOTSTRAP):
        pick = dts[rng.integers(0, len(dts), len(dts))]
        boot.append(_spread([_nanmean(col) for col in pick.T]))
    boot = np.array(boot)
    return {"mean": means, "se": se, "n": n, "spread": _spread(means),
            "spread_se": float(np.nanstd(boot)) if np.sum(np.isfinite(boot)) > 1
            else float("nan")}


def switch_measures(run: CoupledRun, model, t_p: float) -> dict:
    """Reopening amplitude, dT_fingers, dT_reach, dT_adapt and dT_react (:mod:`.trials`)
    of a trial run by ``model``, against its own inference reference: the CDS' inference
    model, or the single GMM's conditional ``E[f | x]``
    (:meth:`graspds.coupled.ImplicitCouplingDS.inferred_fingers`)."""
    ref = inferred_reference(run.trace, lambda key: model)
    return {**adaptation_measures(run, ref, t_p), "reference": ref}


def _switch_run(model, pair, t_p: float, *, object_posture: bool = True,
                **options) -> CoupledRun:
    """A two-ball switch at ``t_p``; each ball's final posture from its size unless
    ``object_posture`` is False; ``options`` go to run_coupled (e.g. ``min_speed``)."""
    balls = {"ball": pair[0], "ball2": pair[1]}
    return run_coupled(model, [ball_object(n, b) for n, b in balls.items()], hold_points(balls),
                       SWITCH_POLICY_TIME, [SwapTarget(t_p, "ball2")], target="ball",
                       grasp_postures=ball_postures(balls) if object_posture else None,
                       **options)


def _push_run(model, ball, pushes, *, object_posture: bool = True, **options) -> CoupledRun:
    """A reach for ``ball`` displaced by ``pushes``; options as :func:`_switch_run`."""
    balls = {"ball": ball}
    return run_coupled(model, [ball_object("ball", ball)], hold_points(balls), PUSH_POLICY_TIME,
                       pushes, grasp_postures=ball_postures(balls) if object_posture else None,
                       **options)


def experiment_switch(models: SimModels, n_trials: int, seed: int = 0, *,
                      alpha_trials: int = ALPHA_TRIALS,
                      plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 2: two-ball target switch, CDS vs single GMM, and dT_adapt vs alpha.

    ``n_trials`` (rounded up to a multiple of 4) trials per method: each random ball
    pair is run at every ``T_p`` of :data:`SWITCH_TIMES`, so that the per-``T_p``
    means compare the same placements.
    """
    rng = np.random.default_rng([seed, 2])
    n_pairs = -(-n_trials // len(SWITCH_TIMES))
    drawn = [side_by_side_pair(rng) for _ in range(n_pairs)]
    pairs = [p for p in drawn for _ in SWITCH_TIMES]
    t_ps = [t for _ in drawn for t in SWITCH_TIMES]
    n_trials = len(pairs)
    runs: dict[str, list] = {"cds": [], "gmm": []}
    measures: dict[str, list] = {"cds": [], "gmm": []}
    for pair, t_p in zip(pairs, t_ps):
        for method, model in (("cds", models.power), ("gmm", models.power_gmm)):
            run = _switch_run(model, pair, t_p)
            runs[method].append(run)
            measures[method].append(switch_measures(run, model, t_p))
    labels = [f"T_p={t_p}, A r={p[0].radius * 100:.1f} cm, B r={p[1].radius * 100:.1f} cm "
              f"at {np.round(p[1].centre[:2], 2).tolist()}" for p, t_p in zip(pairs, t_ps)]
    rows, summary = [], {}
    for method in ("cds", "gmm"):
        rate = success_rate(runs[method])
        by_radius = success_by_radius(runs[method], [p[1].radius for p in pairs])
        rows.append({"measure": f"{method}_success_switch", "value": rate, "unit": "fraction",
                     "trials": n_trials, "by_radius": by_radius,
                     "what": f"two-ball switch at T_p in {list(SWITCH_TIMES)} s, seed {seed}; "
                             f"failures: {failure_summary(runs[method], labels)}"})
        summary[f"{method}_success_rate_switch"] = rate
        summary[f"{method}_success_switch_by_radius"] = by_radius
        summary[f"{method}_reopening_switch"] = float(np.mean(
            [m["reopening"] for m in measures[method]]))
        by_tp, react_by_tp, reach_by_tp, fingers_by_tp = {}, {}, {}, {}
        for t_p in SWITCH_TIMES:
            sel = [m for m, tp in zip(measures[method], t_ps) if tp == t_p]
            ok = [r.success for r, tp in zip(runs[method], t_ps) if tp == t_p]
            dts = np.array([m["dT_adapt"] for m in sel])
            react = np.array([m["dT_react"] for m in sel])
            reach = np.array([m["dT_reach"] for m in sel])
            fingers = np.array([m["dT_fingers"] for m in sel])
            by_tp[t_p], react_by_tp[t_p] = _nanmean(dts), _nanmean(react)
            reach_by_tp[t_p], fingers_by_tp[t_p] = _nanmean(reach), _nanmean(fingers)
            rows.append({"measure": f"{method}_switch_Tp_{t_p}", "value": by_tp[t_p],
                         "unit": "s", "trials": len(sel),
                         "success_rate": float(np.mean(ok)) if ok else float("nan"),
                         "dT_adapt_sd": _nanstd(dts),
                         "not_recovered": int(np.sum(~np.isfinite(dts))),
                         "dT_react": react_by_tp[t_p], "dT_reach": reach_by_tp[t_p],
                         "dT_reach_sd": _nanstd(reach), "dT_fingers": fingers_by_tp[t_p],
                         "fingers_not_rejoined": int(np.sum(~np.isfinite(fingers))),
                         "reopening": float(np.mean([m["reopening"] for m in sel])),
                         "what": "mean dT_adapt (recovery: fingers back in step and hand "
                                 f"at the new grasp; not_recovered: never), dT_fingers "
                                 f"(fingers back within {ADAPT_TOL} curl of the inferred "
                                 "posture for good), dT_reach (hand within 2 cm of the new "
                                 "grasp point), dT_react (90 % of the first finger error "
                                 f"undone), reopening amplitude (curl) at T_p = {t_p} s"})
        prefix = "" if method == "cds" else "gmm_"
        stats = tp_statistics(np.array([m["dT_adapt"] for m in measures[method]]).reshape(
            n_pairs, len(SWITCH_TIMES)), np.random.default_rng([seed, 21]))
        for row, se in zip(rows[-len(SWITCH_TIMES):], stats["se"]):
            row["dT_adapt_se"] = float(se)
        summary[f"{prefix}dT_adapt_se_by_Tp"] = {str(t): float(v)
                                                 for t, v in zip(SWITCH_TIMES, stats["se"])}
        summary[f"{prefix}dT_adapt_spread_se"] = stats["spread_se"]
        summary[f"{prefix}dT_adapt_by_Tp"] = {str(t): v for t, v in by_tp.items()}
        summary[f"{prefix}dT_react_by_Tp"] = {str(t): v for t, v in react_by_tp.items()}
        summary[f"{prefix}dT_reach_by_Tp"] = {str(t): v for t, v in reach_by_tp.items()}
        summary[f"{prefix}dT_fingers_by_Tp"] = {str(t): v for t, v in fingers_by_tp.items()}
    spread = _spread(summary["dT_adapt_by_Tp"].values())
    summary["dT_adapt_spread"] = spread
    summary["dT_react_spread"] = _spread(summary["dT_react_by_Tp"].values())
    summary["dT_reach_spread"] = _spread(summary["dT_reach_by_Tp"].values())
    summary["dT_fingers_spread"] = _spread(summary["dT_fingers_by_Tp"].values())
    summary["dT_adapt_target_met"] = bool(spread < TARGET_DT_SPREAD)
    summary["switch_trials"] = n_trials
    alpha_rows, alpha_summary, alpha_runs = _alpha_sweep(models, alpha_trials, seed)
    rows += alpha_rows
    summary.update(alpha_summary)
    if plots_dir is not None:
        first = {t_p: i for i, t_p in reversed(list(enumerate(t_ps)))}
        k = first[SWITCH_TIMES[1]]
        plots.plot_switch_pair(plots_dir / "cds_sim_switch.png", runs["cds"][k],
                               runs["gmm"][k], measures["cds"][k], measures["gmm"][k],
                               t_ps[k])
        sel = [first[t] for t in SWITCH_TIMES]
        plots.plot_switch_times(plots_dir / "cds_sim_switch_Tp.png",
                                [runs["cds"][i] for i in sel],
                                [measures["cds"][i] for i in sel], list(SWITCH_TIMES),
                                summary["dT_adapt_by_Tp"], measures["cds"], t_ps)
        plots.plot_alpha(plots_dir / "cds_sim_alpha.png", alpha_runs,
                         alpha_summary["dT_adapt_by_alpha"], alpha_summary["dT_react_by_alpha"],
                         alpha_summary["dT_fingers_by_alpha"])
    return rows, summary


def _alpha_sweep(models: SimModels, n_per_alpha: int, seed: int):
    """dT_adapt versus alpha at T_p = ALPHA_SWITCH_TIME (CDS only)."""
    rng = np.random.default_rng([seed, 20])
    pairs = [side_by_side_pair(rng) for _ in range(n_per_alpha)]
    base = float(models.power.alpha)
    rows, by_alpha, react_by_alpha, fingers_by_alpha, examples = [], {}, {}, {}, {}
    for factor in ALPHA_FACTORS:
        alpha = base * factor
        cds = with_alpha(models.power, alpha)
        results = [(_switch_run(cds, pair, ALPHA_SWITCH_TIME)) for pair in pairs]
        ms = [switch_measures(r, cds, ALPHA_SWITCH_TIME) for r in results]
        dts = np.array([m["dT_adapt"] for m in ms])
        by_alpha[alpha] = _nanmean(dts)
        react_by_alpha[alpha] = _nanmean(np.array([m["dT_react"] for m in ms]))
        fingers_by_alpha[alpha] = _nanmean(np.array([m["dT_fingers"] for m in ms]))
        examples[alpha] = (results[0], ms[0])
        rows.append({"measure": f"cds_alpha_{alpha:.3g}", "value": by_alpha[alpha], "unit": "s",
                     "trials": len(pairs), "success_rate": success_rate(results),
                     "not_recovered": int(np.sum(~np.isfinite(dts))),
                     "dT_react": react_by_alpha[alpha], "dT_fingers": fingers_by_alpha[alpha],
                     "what": f"mean dT_adapt (recovery), dT_fingers and dT_react at T_p = "
                             f"{ALPHA_SWITCH_TIME} s with alpha = {factor} x the robot's"})
    summary = {"dT_adapt_by_alpha": {f"{a:.3g}": v for a, v in by_alpha.items()},
               "dT_react_by_alpha": {f"{a:.3g}": v for a, v in react_by_alpha.items()},
               "dT_fingers_by_alpha": {f"{a:.3g}": v for a, v in fingers_by_alpha.items()},
               "alpha_robot": base}
    return rows, summary, examples


def push_setups(n: int, rng: np.random.Generator):
    """``n`` (ball, pushes) pairs: one or two displacements of the hand of
    PUSH_DISTANCE m in random directions that do not point down, at least 0.8 s apart
    in PUSH_WINDOW."""
    out = []
    for ball in sample_ball_trials(n, rng, radius_range=RADIUS_RANGE):
        count = int(rng.integers(1, 3))
        times = np.sort(rng.uniform(*PUSH_WINDOW, size=count))
        if count == 2 and times[1] - times[0] < 0.8:
            times = times[:1]
        pushes = []
        for t in times:
            d = rng.normal(size=3)
            d[2] = abs(d[2])
            d *= rng.uniform(*PUSH_DISTANCE) / np.linalg.norm(d)
            pushes.append(PushEndEffector(float(t), displacement=tuple(float(v) for v in d)))
        out.append((ball, tuple(pushes)))
    return out


def experiment_push(models: SimModels, n_trials: int, seed: int = 0, *,
                    plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 4: the hand displaced during the reach, CDS vs single GMM."""
    rng = np.random.default_rng([seed, 4])
    setups = push_setups(n_trials, rng)
    runs: dict[str, list] = {"cds": [], "gmm": []}
    for ball, pushes in setups:
        for method, model in (("cds", models.power), ("gmm", models.power_gmm)):
            runs[method].append(_push_run(model, ball, pushes))
    labels = [f"r={b.radius * 100:.1f} cm, pushes at {[round(p.time, 2) for p in ps]} s"
              for b, ps in setups]
    rows, summary = [], {}
    for method in ("cds", "gmm"):
        rate = success_rate(runs[method])
        by_radius = success_by_radius(runs[method], [b.radius for b, _ in setups])
        reopen = [mean_curl_reopening(r, ps[0].time)
                  for r, (_, ps) in zip(runs[method], setups)]
        rows.append({"measure": f"{method}_success_push", "value": rate, "unit": "fraction",
                     "trials": n_trials, "reopening": float(np.mean(reopen)),
                     "by_radius": by_radius,
                     "what": f"1-2 displacements of {PUSH_DISTANCE} m during the reach, seed "
                             f"{seed}; failures: {failure_summary(runs[method], labels)}"})
        summary[f"{method}_success_rate_push"] = rate
        summary[f"{method}_success_push_by_radius"] = by_radius
        summary[f"{method}_reopening_push"] = float(np.mean(reopen))
    summary["push_trials"] = n_trials
    if plots_dir is not None:
        k = int(np.argmax([len(ps) for _, ps in setups]))
        plots.plot_push(plots_dir / "cds_sim_push.png", runs["cds"][k], runs["gmm"][k],
                        [p.time for p in setups[k][1]], models.power, models.power_gmm)
    return rows, summary


TOOL_FRAME = HeadingFrame(yaw_offset=HAND.top_grasp_yaw, offsets={"tool": tool_offset()})


def _grasp_switch_run(pinch, power, tool, ball, t_p: float | None) -> CoupledRun:
    """Reach for the thin tool with the ``pinch`` CDS; at ``t_p`` (None: never) the
    target becomes the ball and the ``power`` CDS takes over. The tool's enclosure is
    judged at its pinched point (``grasp_point``), not at its middle 4 cm lower, which no
    pinch encloses."""
    from ...coupled import CDSSet

    x, y, _ = tool.centre
    objects = [Cylinder("tool", position=(x, y, TOOL_HALF_HEIGHT), radius=TOOL_RADIUS,
                        half_height=TOOL_HALF_HEIGHT, mass=0.05, rgba=(0.95, 0.6, 0.1, 1.0),
                        grasp_point=tuple(tool_offset().tolist())),
               ball_object("ball", ball)]
    hold = {"tool": np.array(PINCH_POINT), **hold_points({"ball": ball})}
    models_by_target = CDSSet({"tool": pinch, "ball": power})
    events = [] if t_p is None else [SwapTarget(t_p, "ball")]
    return run_coupled(models_by_target, objects, hold, SWITCH_POLICY_TIME, events,
                       target="tool", grasp_type="pinch", select="target",
                       grasp_postures=ball_postures({"ball": ball}),
                       grasp_types={"tool": "pinch", "ball": "power"}, frame=TOOL_FRAME)


def experiment_grasp_switch(models: SimModels, n_pairs: int, seed: int = 0, *,
                            alpha: float | None = None, switch_times=SWITCH_TIMES,
                            pinch_trials: int = PINCH_TRIALS,
                            plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 3 and Table 2.1 as the thesis measured them: pinch (thin tool) ->
    power (ball) with a keyed set of two CDS, both at ``alpha`` (the one inferred from
    the human demonstrations, :func:`graspds.bench.cds.fitting.run_fitting`'s
    ``fit_alpha_human``; None: the robot's); each random placement at every switch
    time, dT_adapt per ``T_p`` with its standard error and the spread's
    (:func:`tp_statistics`); plus pinch-only control trials (the tool lifted by the
    pinch model)."""
    rng = np.random.default_rng([seed, 3])
    alpha = float(models.power.alpha) if alpha is None else float(alpha)
    pinch, power = with_alpha(models.pinch, alpha), with_alpha(models.power, alpha)
    placements = [side_by_side_pair(rng) for _ in range(n_pairs)]
    cds_of = {"tool": pinch, "ball": power}.get
    runs, ms, t_ps = [], [], []
    for tool, ball in placements:
        for t_p in switch_times:
            run = _grasp_switch_run(pinch, power, tool, ball, t_p)
            ref = inferred_reference(run.trace, cds_of)
            runs.append(run)
            t_ps.append(t_p)
            ms.append({"reference": ref, **adaptation_measures(run, ref, t_p)})
    control = [_grasp_switch_run(pinch, power, tool, ball, None)
               for tool, ball in (side_by_side_pair(rng) for _ in range(pinch_trials))]
    rate = success_rate(runs)
    labels = [f"T_p={t}" for t in t_ps]
    dts = np.array([m["dT_adapt"] for m in ms]).reshape(n_pairs, len(switch_times))
    stats = tp_statistics(dts, np.random.default_rng([seed, 30]))
    ok = np.array([r.success for r in runs]).reshape(n_pairs, len(switch_times))
    rows = [{"measure": "cds_success_grasp_switch", "value": rate, "unit": "fraction",
             "trials": len(runs), "alpha": alpha, "dT_adapt": _nanmean(dts.ravel()),
             "reopening": float(np.mean([m["reopening"] for m in ms])),
             "what": f"pinch of a {TOOL_RADIUS * 200:.1f} cm tool switched to a power grasp of "
                     f"a ball at T_p in {list(switch_times)} s, alpha {alpha:.3g}; failures: "
                     f"{failure_summary(runs, labels)}"}]
    for k, t_p in enumerate(switch_times):
        rows.append({"measure": f"table_2_1_Tp_{t_p}", "value": float(stats["mean"][k]),
                     "unit": "s", "dT_adapt_se": float(stats["se"][k]),
                     "trials": n_pairs, "recovered": int(stats["n"][k]),
                     "success_rate": float(ok[:, k].mean()), "alpha": alpha,
                     "what": f"Table 2.1: mean dT_adapt (s) of the pinch -> power switch at "
                             f"T_p = {t_p} s over {n_pairs} placements (the same at every "
                             f"T_p), standard error dT_adapt_se; alpha {alpha:.3g} inferred "
                             f"from the human demonstrations"})
    summary = {"grasp_switch_success_rate": rate, "grasp_switch_trials": len(runs),
               "grasp_switch_reopening": rows[0]["reopening"], "grasp_switch_alpha": alpha,
               "table_2_1_dT_adapt_by_Tp": {str(t): float(v)
                                            for t, v in zip(switch_times, stats["mean"])},
               "table_2_1_dT_adapt_se_by_Tp": {str(t): float(v)
                                               for t, v in zip(switch_times, stats["se"])},
               "table_2_1_not_recovered": int(dts.size - stats["n"].sum()),
               "table_2_1_dT_adapt_spread": stats["spread"],
               "table_2_1_dT_adapt_spread_se": stats["spread_se"],
               "table_2_1_placements": n_pairs}
    if control:
        summary["pinch_success_rate"] = success_rate(control)
        rows.append({"measure": "cds_success_pinch", "value": summary["pinch_success_rate"],
                     "unit": "fraction", "trials": len(control),
                     "what": "pinch model alone, tool lifted by the lift test; failures: "
                             f"{failure_summary(control, [''] * len(control))}"})
    if plots_dir is not None:
        pick = list(range(len(switch_times)))
        tool_ball = placements[0]
        others = {"tool": (pinch, np.array(PINCH_POINT), pinch.grasp_posture_),
                  "ball": (power, hold_points({"ball": tool_ball[1]})["ball"],
                           ball_postures({"ball": tool_ball[1]})["ball"])}
        inferred = []
        for i in pick:
            both = {}
            for name, (cds, hold, posture) in others.items():
                x = object_frame_positions(runs[i], name, cds.grasp_quat_, hold, TOOL_FRAME)
                both[name] = posture + cds.inferred_fingers(x)
            inferred.append(both)
        plots.plot_grasp_switch(plots_dir / "cds_sim_grasp_switch.png",
                                [runs[i] for i in pick], inferred, [t_ps[i] for i in pick])
    return rows, summary


def _ablations(models: SimModels, seed: int, quick: bool) -> tuple[list[dict], dict]:
    from .ablations import run_ablations

    return run_ablations(models, seed, quick=quick)


def sim_timings(models: SimModels, seed: int) -> dict:
    """In-run references of the robot experiments' timings: ``mj_step_us``, one
    physics step of the two-ball scene (Panda + Inspire hand at home, balls on the
    table; the reference of every ``sim_<experiment>_s``, as ``sim_<experiment>_s_vs_mj_step``,
    the wall time in physics steps); ``sim_cds_step_us`` and ``sim_gmm_step_us``, one
    step of the robot's power-grasp CDS and single GMM on a demo state, with their
    ratios to ``mj_step_us``; and ``sim_sklearn_gmm_fit_s``, scikit-learn's
    ``GaussianMixture.fit`` on the power grasp's joint demos with the power CDS hand's ``K``
    (the reference of ``sim_fit_s``)."""
    import mujoco
    from sklearn.mixture import GaussianMixture

    from ...sim.scene import build_scene
    from ..timing import median_seconds, per_call_us

    pair = side_by_side_pair(np.random.default_rng([seed, 9]))
    scene = build_scene("panda", "inspire",
                        objects=[ball_object(n, b) for n, b in zip(("ball", "ball2"), pair)])
    m, d = scene.model, scene.data
    step_us = per_call_us(lambda: mujoco.mj_step(m, d), calls=1000)
    joint = models.demos["power_top"].joint_demos()
    state = np.ascontiguousarray(joint[0].x[10])
    X = np.vstack([demo.x for demo in joint])
    k = int(models.power.hand_ds_.n_components_)
    out = {"mj_step_us": step_us,
           "sim_cds_step_us": per_call_us(lambda: models.power.step(state, 0.01)),
           "sim_gmm_step_us": per_call_us(lambda: models.power_gmm.step(state, 0.01)),
           "sim_sklearn_gmm_fit_s": median_seconds(
               lambda: GaussianMixture(k, random_state=seed).fit(X), repeats=3)}
    out["sim_cds_step_us_vs_mj_step"] = out["sim_cds_step_us"] / step_us
    out["sim_gmm_step_us_vs_mj_step"] = out["sim_gmm_step_us"] / step_us
    return out


def run_sim_experiments(plots_dir=None, quick: bool = False, trials: int | None = None,
                        seed: int = 0, human_alpha: float | None = None
                        ) -> tuple[list[dict], dict]:
    """Run experiments 2-5 and the ablations (:mod:`.ablations`); returns report rows and
    summary entries.

    Parameters
    ----------
    plots_dir : path, optional
        Directory for the PNGs.
    quick : bool
        Few demos and trials (CI); the numbers are then rough.
    trials : int, optional
        Randomized trials per method in experiments 2 and 4 (default 52 and 50, quick 4
        and 2); experiment 2 rounds up to a multiple of 4 (every placement at every
        T_p).
    seed : int
        Seed of demos, fits and trial draws.
    human_alpha : float, optional
        ``alpha`` inferred from the human demonstrations (``fit_alpha_human`` of
        :func:`graspds.bench.cds.fitting.run_fitting`), at which the pinch -> power switch
        (Table 2.1) runs; None: the robot's.
    """
    plots_path = None if plots_dir is None else Path(plots_dir)
    t0 = time.perf_counter()
    models = fit_sim_models(quick, seed)
    fit_s = time.perf_counter() - t0
    rows = [{"measure": "sim_fit_models", "value": fit_s, "unit": "s",
             "what": "demos + fits of the robot models: "
                     + ", ".join(f"{k} {v:.1f} s" for k, v in models.fit_seconds.items())
                     + f"; robot alpha {models.power.alpha:g}"}]
    summary: dict = {"sim_fit_s": fit_s, "sim_alpha": float(models.power.alpha),
                     "sim_demos": len(models.demos["power_top"]), **sim_timings(models, seed)}
    summary["sim_fit_s_vs_sklearn_gmm_fit"] = fit_s / summary["sim_sklearn_gmm_fit_s"]
    n_switch = trials or (QUICK_SWITCH_TRIALS if quick else SWITCH_TRIALS)
    n_push = trials or (QUICK_PUSH_TRIALS if quick else PUSH_TRIALS)
    steps = (
        ("switch", lambda: experiment_switch(
            models, n_switch, seed, plots_dir=plots_path,
            alpha_trials=QUICK_ALPHA_TRIALS if quick else ALPHA_TRIALS)),
        ("push", lambda: experiment_push(models, n_push, seed, plots_dir=plots_path)),
        ("grasp_switch", lambda: experiment_grasp_switch(
            models, QUICK_GRASP_SWITCH_PAIRS if quick else GRASP_SWITCH_PAIRS, seed,
            alpha=human_alpha,
            switch_times=(ALPHA_SWITCH_TIME,) if quick else SWITCH_TIMES,
            pinch_trials=QUICK_PINCH_TRIALS if quick else PINCH_TRIALS,
            plots_dir=plots_path)),
        ("ablations", lambda: _ablations(models, seed, quick)),
        ("falling", lambda: experiment_falling(
            models, QUICK_FALL_TRIALS if quick else FALL_TRIALS, seed,
            dt_react=summary["dT_react_by_alpha"].get(f"{models.power.alpha:.3g}",
                                                      float("nan")),
            plots_dir=plots_path)),
    )
    for name, fn in steps:
        t1 = time.perf_counter()
        r, s = fn()
        rows += r
        summary.update(s)
        summary[f"sim_{name}_s"] = time.perf_counter() - t1
        summary[f"sim_{name}_s_vs_mj_step"] = summary[f"sim_{name}_s"] / (
            1e-6 * summary["mj_step_us"])
    summary["cds_switch_target_met"] = summary["cds_success_rate_switch"] >= TARGET_SUCCESS
    summary["cds_push_target_met"] = summary["cds_success_rate_push"] >= TARGET_SUCCESS
    summary["sim_trials_per_method"] = {"switch": summary["switch_trials"],
                                        "push": summary["push_trials"]}
    if plots_path is not None:
        plots.plot_success(plots_path / "cds_sim_success.png", {
            "target switch": (summary["cds_success_rate_switch"],
                              summary["gmm_success_rate_switch"]),
            "pushes": (summary["cds_success_rate_push"], summary["gmm_success_rate_push"]),
            "pinch -> power": (summary["grasp_switch_success_rate"], None),
            "falling ball\nall throws": (summary["falling_success_rate"], None),
            "falling ball\nreachable throws": (summary["falling_success_reachable"], None),
            **{f"{kind}\n{name.replace('_', ' ')}": (
                summary[f"cds_success_rate_{kind}_{name}"],
                summary[f"gmm_success_rate_{kind}_{name}"])
               for name in summary["ablation_table"] for kind in ("switch", "push")}})
    return rows, summary
