"""``graspds demo``: the main job on the bundled LASA data.

Fits SEDS on a handful of LASA shapes with the dsopt split (see
:mod:`graspds.bench.lasa`), saves and reloads each model, prints a results table, and
writes streamline plots and a Markdown report; with the ``sim`` extra installed it also
renders a simulated reach-and-grasp episode and one perturbed CDS grasp (the target
switches to the other ball mid-reach, :mod:`graspds.bench.cds.demo`).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from ..io import load, save
from .lasa import load_lasa, plot_overview, run_shape, split_dsopt

DEMO_SHAPES = ("Angle", "CShape", "GShape", "Sshape", "WShape", "Worm")


def _sim_available() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in ("mujoco", "robosuite"))


def run_demo(out: Path, console: Console) -> Path:
    """Run the demo, writing everything into ``out``; returns the report path."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "models").mkdir(exist_ok=True)
    rows = []
    with console.status("fitting SEDS on LASA shapes...") as status:
        for name in DEMO_SHAPES:
            status.update(f"fitting SEDS on {name}...")
            row = run_shape(name, "seds", repeats=1, plots_dir=out)
            path = save(row["_model"], out / "models" / f"{name}_seds.npz")
            reloaded = load(path)
            train, test = split_dsopt(load_lasa(name))
            X = test.positions()
            row["reload_max_diff"] = float(np.abs(reloaded.velocity(X) - row["_model"].velocity(X)).max())
            rows.append(row)
    plot_overview(out / "overview_seds.png", rows, "seds")

    table = Table(title="SEDS on LASA (dsopt split: train demos 1-4, test demos 5-7)")
    for col in ("shape", "K", "fit [s]", "test vRMSE [mm/s]", "e-dot", "DTWD", "converged", "query [us]"):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(r["shape"], str(r["n_components"]), f"{r['train_s']:.2f}", f"{r['vrmse_test']:.2f}",
                      f"{r['edot_test']:.3f}", f"{r['dtwd_test']:.0f}", f"{r['converged_test']:.0%}",
                      f"{r['query_us']:.2f}")
    console.print(table)

    lines = [
        "# graspds demo",
        "",
        "SEDS (stable estimator of dynamical systems) fitted on LASA Handwriting shapes with the",
        "dsopt split: demos 1-4 (sub-sampled x2) for training, demos 5-7 for testing; rollouts",
        "from each test demo's 20th sample, dt = 0.01 s, Euler, at most 3000 steps.",
        "",
        "| shape | K | fit [s] | test vRMSE [mm/s] | e-dot | DTWD | converged | query [us] | reload diff |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['shape']} | {r['n_components']} | {r['train_s']:.2f} | {r['vrmse_test']:.2f} | "
                     f"{r['edot_test']:.3f} | {r['dtwd_test']:.0f} | {r['converged_test']:.0%} | "
                     f"{r['query_us']:.2f} | {r['reload_max_diff']:.1e} |")
    lines += ["", "![overview](overview_seds.png)", ""]
    lines += [f"- `{r['shape']}_seds.png`: streamlines, demos and reproductions" for r in rows]
    lines += [f"- `models/{r['shape']}_seds.npz`: the fitted model (`graspds.load`)" for r in rows]

    from .multi.four_attractors import render_demo

    with console.status("fitting a multi-attractor DS (ASVM) on four spirals..."):
        multi = render_demo(out / "multi_attractor.png")
    lines += ["", "## Multi-attractor DS (Augmented-SVM)", "",
              f"Four spirals, one attractor each; {multi['n_sv']} support vectors. From a 20 x 20 grid of "
              f"starts {100 * multi['crossing_rate_naive']:.1f} % of the flows of naive SVM switching cross a "
              f"region boundary, {100 * multi['crossing_rate_asvm']:.1f} % of the ASVM's.", "",
              "![multi-attractor](multi_attractor.png)"]
    console.print(f"multi-attractor DS: naive switching crosses {100 * multi['crossing_rate_naive']:.1f} %, "
                  f"ASVM {100 * multi['crossing_rate_asvm']:.1f} % ({out / 'multi_attractor.png'})")

    if _sim_available():
        from .sim import render_demo_episode

        with console.status("simulating a reach-and-grasp episode (MuJoCo)..."):
            media = render_demo_episode(out / "sim")
        lines += ["", "## Simulated reach-and-grasp", ""]
        lines += [f"- `{p.relative_to(out)}`" for p in media]
        console.print(f"simulated reach-and-grasp: {', '.join(str(p) for p in media)}")

        from .cds.demo import SWITCH_TIME, render_cds_demo_episode

        with console.status("fitting a CDS and simulating a grasp with a target switch..."):
            cds_media, success = render_cds_demo_episode(out / "cds")
        outcome = "succeeded" if success else "FAILED"
        lines += ["", "## Coupled dynamical system: target switch mid-reach", "",
                  f"A CDS fitted on synthetic human-like demos reaches for one ball; at {SWITCH_TIME} s "
                  "the target switches to the other, the fingers reopen and close again with the hand; "
                  f"the grasp {outcome} (10 cm lift test).", ""]
        lines += [f"- `{p.relative_to(out)}`" for p in cds_media]
        console.print(f"CDS grasp with a target switch ({outcome}): {', '.join(str(p) for p in cds_media)}")
        from .constrained.demo import render_constrained_demo

        with console.status("recording tool-use demos and running the constraint-aware DS (bolt channel)..."):
            c_media, c_success, facts = render_constrained_demo(out / "constrained")
        c_outcome = "got through the channel" if c_success else f"did NOT get through ({facts['reason']})"
        lines += ["", "## Constraint-aware DS: a tool along a bolt-lined channel", "",
                  "Three successful and one fail demonstration recorded by scripted kinesthetic teaching in "
                  "MuJoCo (Panda + gripper, tool tracked with a biased, noisy tracker); the constraint-aware DS "
                  "learns the grasp point, the via point and the GP motion constraints from them and drives the "
                  f"arm through the paper's variable-impedance joint controller: the tool {c_outcome} in "
                  f"{facts['duration_s']:.1f} s (largest tool contact force {facts['max_contact_force']:.1f} N).", ""]
        lines += [f"- `{p.relative_to(out)}`" for p in c_media]
        console.print(f"constraint-aware DS: the tool {c_outcome} ({', '.join(str(p) for p in c_media)})")
    else:
        lines += ["", "(Install the `sim` extra to also render a simulated reach-and-grasp episode.)"]

    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n")
    console.print(f"wrote plots, models and {report}")
    return report
