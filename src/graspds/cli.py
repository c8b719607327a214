"""The ``graspds`` command line: demo, fit, rollout, plot, info, the benches, sweep and report.

User errors (bad files, unknown names, invalid numbers) print one line and exit with
status 2; no traceback.
"""

from __future__ import annotations

import sys
from enum import Enum
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape

from .cli_sweep import add_sweep_commands
from .errors import GraspdsError, ParameterError

app = typer.Typer(
    help="graspds: robot motions learned from demonstrations as time-invariant dynamical systems.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
bench_app = typer.Typer(help="Benchmarks: write JSON reports (and PNGs with --plots).", no_args_is_help=True)
app.add_typer(bench_app, name="bench")
console = Console()
errors = Console(stderr=True, soft_wrap=True)


class FitMethod(str, Enum):
    seds = "seds"
    gmr = "gmr"
    lpvds = "lpvds"
    mt = "mt"
    cds = "cds"
    implicit_coupling = "implicit-coupling"


REACH_GRASP_METHODS = (FitMethod.cds, FitMethod.implicit_coupling)
"""Methods fitted on reach-to-grasp recordings (hand, fingers, optional orientation)."""


def _load_demos(spec: str):
    """Demonstrations from ``lasa:NAME``, a ``.npz``/``.csv`` file or a folder of them."""
    from .data import load_csv, load_lasa, load_npz

    if spec.startswith("lasa:"):
        return load_lasa(spec[len("lasa:"):])
    path = Path(spec)
    if path.is_dir():
        kinds = {p.suffix.lower() for p in path.iterdir()} & {".npz", ".csv"}
        if len(kinds) != 1:
            raise ParameterError(f"--data {spec}: a folder must hold .npz files or .csv files (found {sorted(kinds) or 'neither'})")
        return load_npz(path) if kinds == {".npz"} else load_csv(path)
    if not path.exists():
        raise ParameterError(f"--data {spec}: no such file (use a .npz/.csv file, a folder of them, or lasa:NAME)")
    if path.suffix.lower() == ".npz":
        return load_npz(path)
    if path.suffix.lower() == ".csv":
        return load_csv(path)
    raise ParameterError(f"--data {spec}: unsupported file type {path.suffix!r} (use .npz or .csv)")


def _parse_point(text: str, dim: int) -> np.ndarray:
    try:
        x = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ParameterError(f"--from {text!r}: expected {dim} comma-separated numbers") from None
    if x.shape != (dim,):
        raise ParameterError(f"--from {text!r}: the model is {dim}-D, got {x.size} numbers")
    return x


@app.command()
def demo(out: Annotated[Path, typer.Option(help="Folder for the plots and the report.")] = Path("demo-out")) -> None:
    """Fit SEDS on a handful of LASA shapes, print a results table, write plots and a report."""
    from .bench.demo import run_demo

    run_demo(out, console)


@app.command()
def fit(
    data: Annotated[str, typer.Option(help="Demonstrations: a .npz/.csv file, a folder of them, or lasa:NAME "
                                           "(cds, implicit-coupling: reach-to-grasp recordings, see graspds.data.reach_grasp_files).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Model file to write (.npz).")],
    method: Annotated[FitMethod, typer.Option(help="Model to fit (lpvds: LPV-DS, mt: mean-trajectory DS).")] = FitMethod.seds,
    n_components: Annotated[int | None, typer.Option(help="Gaussians K (default: chosen by BIC; cds: of every sub-model).")] = None,
    alpha: Annotated[float, typer.Option(help="cds: reaction speed of the coupled slaves (> 0).")] = 1.0,
    beta: Annotated[float, typer.Option(help="cds: reaction amplitude of the coupled slaves (> 0).")] = 1.0,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
) -> None:
    """Fit a dynamical system to demonstrations and save it."""
    import time

    from .io import save

    if method in REACH_GRASP_METHODS:
        from .coupled import CDS, ImplicitCouplingDS
        from .data import load_reach_grasp

        if data.startswith("lasa:"):
            raise ParameterError(f"--data {data}: {method.value} needs reach-to-grasp recordings (hand + fingers), "
                                 "not LASA shapes")
        demos = load_reach_grasp(data)
        orientation = demos.has_orientation
        if method is FitMethod.cds:
            model = CDS(n_components, n_components, n_components, n_components_orientation=n_components,
                        alpha=alpha, beta=beta, orientation=orientation, random_state=seed)
        else:
            model = ImplicitCouplingDS(n_components, orientation=orientation, random_state=seed)
    else:
        from .ds import GMRDS, LPVDS, SEDS, MeanTrajectoryDS

        demos = _load_demos(data)
        if method is FitMethod.mt:
            model = MeanTrajectoryDS()
        else:
            model = {FitMethod.seds: SEDS, FitMethod.gmr: GMRDS, FitMethod.lpvds: LPVDS}[method](
                n_components=n_components, random_state=seed)
    t0 = time.perf_counter()
    with console.status(f"fitting {method.value} on {len(demos)} demos..."):
        model.fit(demos)
    save(model, output)
    console.print(f"fitted {type(model).__name__} ({model.dim}-D) on {data} "
                  f"in {time.perf_counter() - t0:.2f} s -> {output}")


@app.command()
def rollout(
    model_path: Annotated[Path, typer.Argument(metavar="MODEL", help="Model file.")],
    start: Annotated[str, typer.Option("--from", help="Initial state, comma-separated (e.g. -100,50).")],
    dt: Annotated[float, typer.Option(help="Integration step [s].")] = 0.01,
    max_steps: Annotated[int, typer.Option(help="Step limit.")] = 3000,
    tol: Annotated[float, typer.Option(help="Stop within this distance of the attractor.")] = 0.1,
    method: Annotated[str, typer.Option(help="euler or rk4.")] = "euler",
    plot: Annotated[Path | None, typer.Option(help="Write a PNG of the rollout on the field (2-D).")] = None,
    csv: Annotated[Path | None, typer.Option(help="Write the rollout as CSV (t, x..., xdot...).")] = None,
) -> None:
    """Integrate a saved model from a start state."""
    from .io import load

    model = load(model_path)
    tr = model.rollout(_parse_point(start, model.dim), dt=dt, max_steps=max_steps, tol=tol, method=method)
    end = ", ".join(f"{v:.4g}" for v in tr.x[-1])
    state = "converged" if tr.converged else "did NOT converge"
    console.print(f"{state} after {tr.n_steps} steps ({tr.t[-1]:.2f} s); final state ({end})")
    if csv is not None:
        header = ["t"] + [f"x{i}" for i in range(model.dim)] + [f"xdot{i}" for i in range(model.dim)]
        np.savetxt(csv, np.column_stack([tr.t, tr.x, tr.xdot]), delimiter=",", header=",".join(header), comments="")
        console.print(f"wrote {csv}")
    if plot is not None:
        _require_2d(model)
        from .bench.plots import plot_field

        plot_field(plot, model, title=f"{model_path.name}: rollout", rollouts=[tr.x])
        console.print(f"wrote {plot}")


def _require_2d(model) -> None:
    if model.dim != 2:
        raise ParameterError(f"plots show 2-D systems; this model is {model.dim}-D")


@app.command()
def plot(
    model_path: Annotated[Path, typer.Argument(metavar="MODEL", help="Model file.")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="PNG to write (default MODEL.png).")] = None,
    data: Annotated[str | None, typer.Option(help="Also draw these demonstrations (.npz/.csv or lasa:NAME).")] = None,
) -> None:
    """Streamlines of a saved 2-D model over its training region (optionally with demonstrations)."""
    from .bench.plots import default_region, plot_field
    from .io import load

    model = load(model_path)
    _require_2d(model)
    demos = [d.x for d in _load_demos(data)] if data else []
    corners = [] if demos else [default_region(model)]
    out = output or model_path.with_suffix(".png")
    title = model_path.name + (f" with {data}" if data else "")
    plot_field(out, model, title=title, train=demos, frame=corners)
    console.print(f"wrote {out}")


@app.command()
def info(model_path: Annotated[Path, typer.Argument(metavar="MODEL", help="Model file.")]) -> None:
    """Show what a model file holds (class, parameters, array shapes, version, writer)
    without building the model: safe on an untrusted file."""
    from .io import describe

    d = describe(model_path)
    dim = "" if d.dim is None else f", {d.dim}-D"
    _plain(f"{d.path}: graspds model file{dim}, schema version {d.schema_version}, written by {d.created_by!r}")
    for line in _model_lines(d.model, "  "):
        _plain(line)
    total = sum(1 for _ in d.arrays)
    _plain(f"  {total} array member(s): " + ", ".join(f"{k} {v}" for k, v in list(d.arrays.items())[:50])
           + (" ..." if total > 50 else ""))


def _plain(text: str) -> None:
    """Print text read from a file verbatim (no rich markup or highlighting)."""
    console.print(text, markup=False, highlight=False, soft_wrap=True)


def _model_lines(node, indent: str, depth: int = 0) -> list[str]:
    """Indented lines of a :func:`graspds.io.describe` model summary."""
    if not isinstance(node, dict) or "class" not in node or depth > 8:
        return [f"{indent}{_clipped(node)}"]
    known = "" if node.get("known") else " (not a graspds model class: cannot be loaded)"
    lines = [f"{indent}model {_name(node['class'])}{known}"]
    for part in ("params", "state"):
        entries = node.get(part)
        lines.append(f"{indent}  {part}:")
        if not isinstance(entries, dict):
            lines.append(f"{indent}    {_clipped(entries)}")
            continue
        for k, v in entries.items():
            if isinstance(v, dict) and "class" in v:
                lines.append(f"{indent}    {_name(k)}:")
                lines.extend(_model_lines(v, indent + "      ", depth + 1))
            else:
                lines.append(f"{indent}    {_name(k)} = {_clipped(v)}")
    return lines


def _name(v) -> str:
    """A class or parameter name as is when it is an identifier, else quoted."""
    return v if isinstance(v, str) and v.isidentifier() else _clipped(v)


def _clipped(v) -> str:
    text = repr(v)
    return text if len(text) <= 100 else text[:97] + "..."


@bench_app.command("lasa")
def bench_lasa(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    methods: Annotated[str, typer.Option(help="Comma-separated: gmr, seds, seds-mse, seds-likelihood, seds-lodo, seds-select, lpvds (all lpvds-* options), lpvds-gmm-qlf, lpvds-gmm-pqlf, lpvds-directional-qlf, lpvds-directional-pqlf, lpvds-directional-pqlf-lodo, mt.")] = "gmr,seds",
    shapes: Annotated[str, typer.Option(help="'all' or comma-separated LASA shape names.")] = "all",
    protocol: Annotated[str, typer.Option(help="Evaluation protocol.")] = "dsopt",
    repeats: Annotated[int, typer.Option(help="Fits per shape and method (seeds 0..N-1).")] = 1,
    quick: Annotated[bool, typer.Option(help="Four shapes only (when --shapes is 'all').")] = False,
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    jobs: Annotated[int, typer.Option(help="Worker processes sharing the (shape, method) pairs.")] = 1,
) -> None:
    """LASA Handwriting benchmark (dsopt protocol)."""
    from .bench import lasa

    shape_list = None if shapes == "all" else [s.strip() for s in shapes.split(",") if s.strip()]
    report = lasa.run(json_path, plots, methods=[m.strip() for m in methods.split(",")],
                      shapes=shape_list, protocol=protocol, repeats=repeats, quick=quick, jobs=jobs)
    _print_summary(report, json_path)


@bench_app.command("lasa-select")
def bench_lasa_select(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    shapes: Annotated[str, typer.Option(help="'default' (every third shape), 'all' or comma-separated names.")] = "default",
    jobs: Annotated[int, typer.Option(help="Worker processes.")] = 1,
) -> None:
    """SEDS constants (iteration budget, stability margin) chosen by leave-one-demo-out on training demos."""
    from .bench import lasa_selection

    from .data import LASA_SINGLE_SHAPES

    shape_list = {"default": None, "all": list(LASA_SINGLE_SHAPES)}.get(
        shapes, [s.strip() for s in shapes.split(",") if s.strip()])
    report = lasa_selection.run(json_path, shapes=shape_list, jobs=jobs, progress=console.print)
    console.print(report["summary"])


@bench_app.command("sim")
def bench_sim(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    quick: Annotated[bool, typer.Option(help="Shorter runs.")] = False,
) -> None:
    """Simulation layer: model load, mj_step, IK, collision checks, real-time factor."""
    from .bench import sim

    with console.status("sim bench: load, step, IK, collision checks, closed loop, grasp trials (~2 min)..."):
        report = sim.run(json_path, plots, quick=quick)
    _print_summary(report, json_path)


@bench_app.command("gsvm")
def bench_gsvm(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    quick: Annotated[bool, typer.Option(help="Smaller problems.")] = False,
    seed: Annotated[int | None, typer.Option(
        help="Seed of every draw (default: the report seed 17; constants were chosen on seed 0).")] = None,
) -> None:
    """Gradient-constrained SVM: sine, implicit cup surface, two basins, scaling."""
    from .bench import gsvm

    with console.status("gsvm bench: sine, cup surface, two basins, scaling (~10 min)..."):
        report = gsvm.run(json_path, plots, quick=quick,
                          seed=gsvm.REPORT_SEED if seed is None else seed)
    _print_summary(report, json_path)


@bench_app.command("multi")
def bench_multi(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    seed: Annotated[int, typer.Option(help="Report seed (0); constants were tuned on seeds 100-102.")] = 0,
    catch_trials: Annotated[int, typer.Option(help="Randomized throws of the catching experiment.")] = 50,
) -> None:
    """Multi-attractor DS with the Augmented-SVM: four spirals, eight LASA shapes, 3-D grasp points, catching."""
    from .bench import multi

    if catch_trials < 1:
        raise typer.BadParameter(f"--catch-trials {catch_trials}: give at least 1")
    with console.status("multi bench: four attractors, eight LASA shapes, pitcher and glass, catching (~15 min)..."):
        report = multi.run(json_path, plots, seed=seed, catch_trials=catch_trials)
    _print_summary(report, json_path)


@bench_app.command("cds")
def bench_cds(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    trials: Annotated[int | None, typer.Option(help="Randomized simulated trials per experiment and method.")] = None,
    quick: Annotated[bool, typer.Option(help="Fewer demos, coarse grids, few trials.")] = False,
    seed: Annotated[int | None, typer.Option(
        help="Seed of every draw (default: the report seed 2027; constants were chosen on seed 0).")] = None,
) -> None:
    """Coupled dynamical system (thesis Ch. 2): minimal example, alpha/beta fit, robot experiments."""
    from .bench import cds

    if trials is not None and trials < 1:
        raise typer.BadParameter(f"--trials {trials}: give at least 1")
    with console.status("cds bench: minimal example, alpha/beta fit, simulated grasps..."):
        report = cds.run(json_path, plots, quick=quick, trials=trials,
                         seed=cds.REPORT_SEEDS[0] if seed is None else seed)
    _print_summary(report, json_path)


@bench_app.command("errt")
def bench_errt(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    seeds: Annotated[int, typer.Option(help="Start states (and planner seeds) per problem.")] = 10,
    seed: Annotated[int, typer.Option(help="Seed of every random draw (default: the report seed).")] = 2026,
    quick: Annotated[bool, typer.Option(help="Two starts, 2 s limit, no sweep.")] = False,
    kinds: Annotated[str | None, typer.Option(
        help="Comma-separated parts: simple, wavy, localmin, corridors, replan, patches, window "
             "(default: all; quick: the 2-D ones).")] = None,
    window_time_limit: Annotated[float | None, typer.Option(
        help="Limit per run of the 7-DoF window problem (s; default 180, quick 5).")] = None,
) -> None:
    """Energy maps and Energy-RRT against RRT, hRRT, T-RRT, GRRT and OMPL (thesis Ch. 5)."""
    from .bench import errt

    if seeds < 1:
        raise typer.BadParameter(f"--seeds {seeds}: give at least 1")
    parts = None if kinds is None else tuple(k.strip() for k in kinds.split(",") if k.strip())
    with console.status("errt bench: 2-D problems, variance sweep, bar robot, goal regions, replanning, window..."):
        report = errt.run(json_path, plots, quick=quick, n_seeds=seeds, seed=seed, kinds=parts,
                          window_time_limit=window_time_limit)
    _print_summary(report, json_path)


@bench_app.command("constrained")
def bench_constrained(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs (and the recorded demos).")] = None,
    seed: Annotated[int, typer.Option(help="Seed of every random draw (default: the report seed).")] = 2027,
    trials: Annotated[int, typer.Option(help="Table III trials per method.")] = 20,
    perturbed: Annotated[int, typer.Option(help="Perturbed trials with unseen targets (proposed method).")] = 100,
    reversed_trials: Annotated[int, typer.Option("--reversed", help="Reversed-task trials.")] = 10,
    second_trials: Annotated[int, typer.Option("--second", help="Second-task (plate rack) trials per method.")] = 10,
    quick: Annotated[bool, typer.Option(help="3 + 1 demos, 2 trials per method, 2 perturbed, 1 reversed, "
                                             "1 second-task.")] = False,
) -> None:
    """Constraint-aware DS against SEDS, LPV-DS and MT on the simulated bolt channel (Table III),
    and the proposed method against MT on a plate rack (the second task)."""
    from .bench import constrained

    for name, value in (("--trials", trials), ("--perturbed", perturbed + 1), ("--reversed", reversed_trials + 1),
                        ("--second", second_trials + 1)):
        if value < 1:
            raise typer.BadParameter(f"{name}: give at least {1 if name == '--trials' else 0}")
    if quick:
        trials, perturbed, reversed_trials, second_trials = 2, 2, 1, 1
    with console.status("constrained bench: demonstrations, fits, simulated trials..."):
        report = constrained.run(json_path, plots, seed=seed, trials=trials, perturbed=perturbed,
                                 reversed_trials=reversed_trials, second_trials=second_trials, quick=quick)
    _print_summary(report, json_path)


def _print_summary(report: dict, json_path: Path) -> None:
    from rich.table import Table

    summary = report["summary"]
    nested = {k: v for k, v in summary.items() if isinstance(v, dict) and k != "protocol"}
    if nested and all(isinstance(v, dict) for v in summary.values()):
        keys = list(dict.fromkeys(k for v in nested.values() for k in v))
        table = Table(title=f"{report['suite']} summary")
        table.add_column("metric")
        for name in nested:
            table.add_column(name, justify="right")
        for k in keys:
            table.add_row(k, *[_fmt(nested[m].get(k)) for m in nested])
    else:
        table = Table(title=f"{report['suite']} summary")
        table.add_column("metric")
        table.add_column("value", justify="right")
        for k, v in summary.items():
            table.add_row(k, _fmt(v))
    console.print(table)
    console.print(f"wrote {json_path}")


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    if isinstance(v, list):
        return ", ".join(_fmt(x) for x in v)
    return "" if v is None else str(v)


add_sweep_commands(app, bench_app)


def main() -> None:
    """Console-script entry point: run the app, turning user errors into one line.

    Usage errors are reported by typer itself (exit status 2); graspds' own errors
    and missing files print ``error: ...`` on stderr and exit with status 2.
    """
    try:
        app()
    except (GraspdsError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        errors.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False)
        sys.exit(2)
