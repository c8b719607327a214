"""PNGs of the robot CDS experiments (:mod:`.experiments`): finger traces with the
perturbation instants, distance to target, dT_adapt versus T_p and alpha, success bars.

Finger values are the policy's finger reference (the commanded curls, 0 open, 1 closed);
dashed lines are the posture the CDS inference model assigns to the current hand
position (``grasp_posture + E[f | Psi(x)]``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...sim.robots import FINGER_COMPONENTS  # noqa: E402
from .trials import CoupledRun, inferred_reference  # noqa: E402

INDEX_PROXIMAL = FINGER_COMPONENTS.index("index_proximal")
INDEX_DISTAL = FINGER_COMPONENTS.index("index_distal")


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _mark(ax, times, label: str | None = "perturbation") -> None:
    for k, t in enumerate(times):
        ax.axvline(t, color="tab:red", lw=1.0, ls=":", label=label if k == 0 else None)


def _status(run: CoupledRun) -> str:
    return "grasp succeeded" if run.success else "grasp failed"


def plot_switch_pair(path, cds_run: CoupledRun, gmm_run: CoupledRun, cds_m: dict,
                     gmm_m: dict, t_p: float) -> Path:
    """Fig. 2.13: index proximal curl, mean curl and distance to target for the CDS and
    the single GMM on the same two-ball switch."""
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for col, (name, run, m) in enumerate((("CDS", cds_run, cds_m),
                                          ("single GMM", gmm_run, gmm_m))):
        tr = run.trace
        ax = axes[0, col]
        ax.plot(tr.time, tr.fingers[:, INDEX_PROXIMAL], label="index proximal (commanded)")
        ax.plot(tr.time, m["reference"][:, INDEX_PROXIMAL], "--", color="gray",
                label="inferred for the hand position")
        _mark(ax, [t_p], "target switch")
        ax.set_ylabel("curl (0 open, 1 closed)")
        ax.set_title(f"{name}: {_status(run)}, dT_adapt = {m['dT_adapt']:.2f} s")
        ax.legend(fontsize=8, loc="upper left")
        ax = axes[1, col]
        ax.plot(tr.time, tr.fingers.mean(axis=1), color="tab:green", label="mean finger curl")
        ax.plot(tr.time, m["reference"].mean(axis=1), "--", color="gray", label="inferred")
        _mark(ax, [t_p], None)
        ax.set_ylabel("curl")
        ax.set_title(f"reopening amplitude {m['reopening']:.2f}")
        ax.legend(fontsize=8, loc="upper left")
        ax = axes[2, col]
        ax.plot(tr.time, np.linalg.norm(tr.x, axis=1), color="tab:purple")
        _mark(ax, [t_p], None)
        ax.set_ylabel("distance to target (m)")
        ax.set_xlabel("time (s)")
    fig.suptitle(f"Two-ball target switch at T_p = {t_p} s (same balls for both models)")
    return _save(fig, path)


def plot_switch_times(path, runs: list[CoupledRun], measures: list[dict], t_ps: list[float],
                      dt_by_tp: dict, all_measures: list[dict], all_tps: list[float]) -> Path:
    """Table 2.1: index proximal traces for each T_p, and dT_adapt per T_p."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(t_ps)))
    for run, m, t_p, c in zip(runs, measures, t_ps, colors):
        tr = run.trace
        ax.plot(tr.time, tr.fingers[:, INDEX_PROXIMAL], color=c, label=f"T_p = {t_p} s")
        ax.plot(tr.time, m["reference"][:, INDEX_PROXIMAL], "--", color=c, lw=0.8)
        ax.axvline(t_p, color=c, ls=":", lw=1.0)
        if np.isfinite(m["dT_adapt"]):
            ax.axvline(t_p + m["dT_adapt"], color=c, ls="-.", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("index proximal curl")
    ax.set_title("CDS: switch instants (dotted), recovery (dash-dot), inferred (dashed)")
    ax.legend(fontsize=8)
    dts = np.array([m["dT_adapt"] for m in all_measures])
    bx.scatter(np.asarray(all_tps) + 0.02 * np.random.default_rng(0).normal(size=len(all_tps)),
               dts, s=12, alpha=0.5, label="trials")
    keys = sorted(dt_by_tp, key=float)
    bx.plot([float(k) for k in keys], [dt_by_tp[k] for k in keys], "o-", color="black",
            label="mean")
    bx.set_xlabel("switch instant T_p (s)")
    bx.set_ylabel("dT_adapt (s): fingers in step, hand at the grasp")
    bx.set_ylim(bottom=0.0)
    bx.set_title("Recovery time per T_p (thesis Table 2.1)")
    bx.legend(fontsize=8)
    return _save(fig, path)


def plot_alpha(path, examples: dict, dt_by_alpha: dict, react_by_alpha: dict,
               fingers_by_alpha: dict) -> Path:
    """Fig. 2.14: index proximal traces for several alpha; dT_adapt, dT_fingers and
    dT_react versus alpha."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    colors = plt.cm.plasma(np.linspace(0.0, 0.8, len(examples)))
    t_p = None
    for (alpha, (run, m)), c in zip(examples.items(), colors):
        tr = run.trace
        t_p = float(tr.time[np.argmax(tr.key != tr.key[0])]) if len(set(tr.key)) > 1 else t_p
        ax.plot(tr.time, tr.fingers[:, INDEX_PROXIMAL], color=c, label=f"alpha = {alpha:.3g}")
        ax.plot(tr.time, m["reference"][:, INDEX_PROXIMAL], "--", color=c, lw=0.7)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("index proximal curl")
    ax.set_title("CDS, target switch: faster reaction with larger alpha")
    ax.legend(fontsize=8)
    alphas = [float(a) for a in dt_by_alpha]
    bx.plot(alphas, list(dt_by_alpha.values()), "o-",
            label="dT_adapt (recovered: fingers in step, hand at the grasp)")
    bx.plot(alphas, list(fingers_by_alpha.values()), "^-.", label="dT_fingers (back in step for good)")
    bx.plot(alphas, list(react_by_alpha.values()), "s--", label="dT_react (90 % of first error)")
    bx.set_xscale("log")
    bx.set_xlabel("alpha")
    bx.set_ylabel("mean time after the switch (s)")
    bx.legend(fontsize=8)
    bx.set_ylim(bottom=0.0)
    bx.set_title("Recovery time versus alpha (thesis Fig. 2.14(b))")
    return _save(fig, path)


def plot_push(path, cds_run: CoupledRun, gmm_run: CoupledRun, push_times: list[float],
              cds, gmm) -> Path:
    """Fig. 2.18: index joints and distance to target of a pushed reach, each method's
    fingers beside the posture its own model infers (``cds``, ``gmm``)."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for col, (name, run, model) in enumerate((("CDS", cds_run, cds),
                                              ("single GMM", gmm_run, gmm))):
        tr = run.trace
        ref = inferred_reference(tr, lambda key: model)
        ax = axes[0, col]
        for j, label in ((INDEX_PROXIMAL, "index proximal"), (INDEX_DISTAL, "index distal")):
            line, = ax.plot(tr.time, tr.fingers[:, j], label=label)
            ax.plot(tr.time, ref[:, j], "--", color=line.get_color(), lw=0.8)
        _mark(ax, push_times, "push")
        ax.set_ylabel("curl (dashed: inferred)")
        ax.set_title(f"{name}: {_status(run)}")
        ax.legend(fontsize=8, loc="upper left")
        ax = axes[1, col]
        ax.plot(tr.time, np.linalg.norm(tr.x, axis=1), color="tab:purple")
        _mark(ax, push_times, None)
        ax.set_ylabel("distance to target (m)")
        ax.set_xlabel("time (s)")
    fig.suptitle("Hand displaced during the reach (thesis Fig. 2.18)")
    return _save(fig, path)


def plot_success(path, bars: dict[str, tuple[float, float | None]]) -> Path:
    """Success rates per experiment (and ablation): ``bars[label] = (cds, gmm or None)``."""
    fig, ax = plt.subplots(figsize=(max(8.0, 1.4 * len(bars)), 4.8))
    x = np.arange(len(bars))
    cds = [v[0] for v in bars.values()]
    gmm = [np.nan if v[1] is None else v[1] for v in bars.values()]
    ax.bar(x - 0.2, cds, 0.4, label="CDS")
    ax.bar(x + 0.2, gmm, 0.4, label="single GMM")
    for xi, (c, g) in zip(x, zip(cds, gmm)):
        ax.text(xi - 0.2, c + 0.02, f"{c:.0%}", ha="center", fontsize=9)
        if np.isfinite(g):
            ax.text(xi + 0.2, g + 0.02, f"{g:.0%}", ha="center", fontsize=9)
    ax.axhline(0.98, color="gray", ls="--", lw=0.8, label="target 98 %")
    ax.set_xticks(x, list(bars), fontsize=8)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("grasp success (lift test)")
    ax.set_title("Simulated robot: grasp success per experiment and ablation")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
    return _save(fig, path)


def plot_grasp_switch(path, runs: list[CoupledRun], inferred: list[dict], t_ps: list[float]
                      ) -> Path:
    """Fig. 2.17: index proximal curl of the pinch -> power switch, with the posture each
    model infers for the hand position (dotted)."""
    n = len(runs)
    cols = min(n, 2)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.6 * rows), squeeze=False,
                             sharey=True)
    for ax in axes.flat[n:]:
        ax.axis("off")
    for ax, run, both, t_p in zip(axes.flat, runs, inferred, t_ps):
        tr = run.trace
        ax.plot(tr.time, tr.fingers[:, INDEX_PROXIMAL], color="black", label="index proximal")
        ax.plot(tr.time, both["tool"][:, INDEX_PROXIMAL], ":", color="tab:orange", lw=1.5,
                label="inferred by the pinch model (tool)")
        ax.plot(tr.time, both["ball"][:, INDEX_PROXIMAL], ":", color="tab:green", lw=1.5,
                label="inferred by the power model (ball)")
        _mark(ax, [t_p], "switch to the ball")
        ax.set_title(f"T_p = {t_p} s: {_status(run)}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("curl (0 open, 1 closed)")
    axes.flat[0].legend(fontsize=8, loc="upper left")
    fig.suptitle("Grasp-type switch pinch -> power (thesis Fig. 2.17)")
    return _save(fig, path)


def plot_falling(path, run: CoupledRun, which: str = "") -> Path:
    """Fig. 2.15 at real gravity: heights of hand and ball, distance to the catch point,
    fingers and the orientation error of one catch from the palm-up ready pose (the
    ball released at 0 s); ``which`` says which trial is shown (in the title)."""
    tr, ep = run.trace, run.episode
    n = len(tr.time)
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    ax = axes[0, 0]
    ax.plot(tr.time, ep.ee_position[:n, 2], label="hand (grasp frame)")
    ax.plot(tr.time, ep.objects["ball"][:n, 2], label="falling ball")
    _mark(ax, [0.0], "ball released")
    ax.set_ylabel("height (m)")
    ax.set_title(f"Falling ball (9.81 m/s^2) caught palm-up: {_status(run)}"
                 + (f"\n({which})" if which else ""), fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    ax.plot(tr.time, np.linalg.norm(tr.x, axis=1), color="tab:purple")
    ax.set_ylabel("distance to the catch point (m)")
    ax = axes[1, 0]
    ax.plot(tr.time, tr.fingers.mean(axis=1), color="tab:green", label="mean finger curl")
    ax.plot(tr.time, tr.fingers[:, INDEX_PROXIMAL], color="black", lw=0.8,
            label="index proximal")
    ax.set_ylabel("curl (0 open, 1 closed)")
    ax.set_xlabel("time since the release (s)")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    ax.plot(tr.time, np.linalg.norm(tr.orientation, axis=1), color="tab:brown")
    ax.set_ylabel("|o|: rotation to the grasp orientation (rad)")
    ax.set_xlabel("time since the release (s)")
    return _save(fig, path)


def plot_falling_times(path, times: np.ndarray, success: np.ndarray, reachable: np.ndarray,
                       table: list[dict]) -> Path:
    """Catch success against the time the arm had (the ball's flight time to the planned
    catch point): every throw (caught 1, missed 0; filled: reachable by the plan) and the
    success rate per time bin (``table``, :func:`graspds.bench.cds.falling.time_table`)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    jitter = np.random.default_rng(0).uniform(-0.04, 0.04, len(times))
    y = success.astype(float) + jitter
    ax.scatter(times[reachable], y[reachable], color="tab:blue", s=22,
               label=f"reachable ({int(reachable.sum())})")
    ax.scatter(times[~reachable], y[~reachable], facecolors="none", edgecolors="tab:red",
               s=22, label=f"not reachable ({int((~reachable).sum())})")
    mids = [0.5 * (b["time_from"] + b["time_to"]) for b in table]
    rates = [b["success_rate"] for b in table]
    ax.step([b["time_from"] for b in table] + [table[-1]["time_to"]], rates + rates[-1:],
            where="post", color="black", lw=1.2, label="success rate per bin")
    for m, b in zip(mids, table):
        if b["throws"]:
            ax.text(m, 1.1, f"{b['caught']}/{b['throws']}", ha="center", fontsize=8)
    ax.set_xlim(table[0]["time_from"], table[-1]["time_to"])
    ax.set_ylim(-0.1, 1.18)
    ax.set_xlabel("time the arm had: flight time to the catch point (s)")
    ax.set_ylabel("caught (1) / missed (0)")
    ax.set_title(f"Falling ball at real gravity: {int(success.sum())}/{len(success)} caught, "
                 f"{int(success[reachable].sum())}/{int(reachable.sum())} of the reachable")
    ax.legend(fontsize=8, loc="center left")
    return _save(fig, path)
