"""Problem 3 of the errt bench: the 7-DoF arm reaching through a window (thesis
Figs. 5.10-5.12), hybrid eRRT against J+RRT (pGoal 0.4, 0.8) and OMPL's RRTConnect and RRT.

Scene: the simulation's Panda with its own gripper on the table (base at the origin),
a wall (:class:`graspds.sim.WallWithWindow`) of :data:`WALL_SIZE` whose centre plane is
at x = :data:`WALL_X` with a square window of side s in :data:`WINDOW_SIDES` centred at
height :data:`WINDOW_Z`, and the target :data:`TARGET` behind it. Collision checks are
:class:`graspds.sim.collision.PlannerRobot`'s (self, table, wall; joint limits).

Demonstrations (:func:`window_demos`): hand (grasp-site) paths drawn as a human would
show them, not recorded: each starts at :data:`NOMINAL_HAND` plus N(0, DEMO_START_SD^2)
per axis, blends (smoothstep) onto the window axis within :data:`APPROACH_SHARE` of
the path and then runs straight to :data:`TARGET`. They live in task space only (3-D hand position). Whether the
arm can follow them is certified per window by :func:`ik_certificate`: position and
orientation IK (the hand pitched :data:`HAND_PITCH_DEG` down from horizontal, the pose
the thesis' Fig. 5.12 shows) along the mean path from the nominal pose, every waypoint
and every joint-space segment checked free; the summary reports it
(``window<s>_certificate_free``). Its last configuration is OMPL's goal (an IK goal, as
OMPL needs a configuration).

Energy map (Eqs. 5.1-5.3) on the 3-D hand position, kernel width :data:`KERNEL_SIGMA`,
margin :data:`ENERGY_MARGIN` (per metre), the target's gradient set to zero. Planners
(:data:`WINDOW_PLANNERS`) plan in joint space on one :class:`graspds.planning.PlanningProblem`
per start: same bounds (joint limits), validity checker (``is_free``, ``motion_is_free`` at
:data:`CHECK_RESOLUTION` rad per joint; OMPL at the same spacing in its own metric), joint
step :data:`JOINT_STEP`, time limit and node limit. Goal: hand within :data:`GOAL_TOL`
of the target (hybrid eRRT, J+RRT); OMPL: within :data:`OMPL_GOAL_TOL` rad of the IK goal
configuration (its hand then lies within :data:`GOAL_TOL`: tested). Starts: the nominal
pose (IK of :data:`NOMINAL_HAND`) plus N(0, (20 deg)^2) per joint, redrawn while in
collision or outside the joint limits (the redraws are counted per window).

Time (DESIGN.md "Honest benchmarks"): every run has the same limit (default 180 s, the
thesis'; ``window_time_limit``). Limit-bound rule, fixed before any report run: once a
planner has hit the limit :data:`LIMIT_BOUND_RUNS` times at one window, its remaining
seeds there and at the smaller windows are not run (a smaller window's wall contains the
larger one's, so its free space is a subset), except at the smallest window, the
headline, where every planner starts afresh under the same rule. Rows not run say
``"reason": "not run (limit-bound)"``; ``<label>_success_<p>`` counts the runs made
(``<label>_runs_<p>``), ``<label>_success_<p>_of_seeds`` counts the runs not made as
failures at the limit. The rule was fixed on development runs to keep the full run
within about 40 minutes on a shared 2-core machine (without it: 3 limit-bound planners x
4 windows x 10 seeds x 180 s = 6 h).

Constants chosen from outcomes (development runs: ``--seed 1``, ``--seed 3`` and start
streams ``default_rng([99, k])``, k < 4; never the report seed):

* scene geometry (:data:`WALL_X`, :data:`WINDOW_Z`, :data:`TARGET`, :data:`HAND_PITCH_DEG`):
  chosen so that the IK certificate is free at the 0.25 m window, by tracking straight
  hand lines through it over pitches -20 to 60 deg and heights -6 to +3 cm from the
  window centre, wall at 0.5 m, then 0.45 m: pitch 40 deg 3 cm below the centre got
  deepest (7.5 cm behind the wall plane; the target is 6 cm behind it).
* :data:`NOMINAL_HAND`: with the nominal hand on the window axis in front of it,
  (0.25, 0, 0.47) m, every planner but OMPL-RRT solved every window in < 0.1 s at
  ``--seed 1`` (4 starts), mostly along the straight joint-space segment; 0.3 m aside and
  0.27 m lower (off the window axis, like the thesis' Fig. 5.10 start) that segment
  collides at the 0.25 m window for the development starts. The bench reports the
  share of starts whose straight segment to the IK goal is free
  (``<label>_straight_free_share``), the difficulty this choice sets.

Not tuned (first values, unchanged): :data:`KERNEL_SIGMA`, :data:`ENERGY_MARGIN`,
:data:`TASK_STEP`, :data:`JOINT_STEP`, :data:`GOAL_TOL`, :data:`OMPL_GOAL_TOL` and every
planner's defaults.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...data import Demo, DemoSet
from ...energy import EnergyMap
from ...metrics import path_length
from ...planning import HybridERRT, JPlusRRT, PlanningProblem, PointGoal, TaskSpaceGoal
from ...planning.ompl_adapter import OMPLPlanner
from .runs import check_time_s, oneclass_fit_s

WINDOW_SIDES = (0.6, 0.45, 0.35, 0.25)
"""Window sides (m), easiest first (thesis Fig. 5.11)."""
WALL_X = 0.45
"""x of the wall's centre plane (m)."""
WALL_SIZE = (1.4, 1.1, 0.04)
"""Wall width, height above the table and thickness (m): the arm cannot reach around it."""
WINDOW_Z = 0.5
"""Height of the window centre above the table (m)."""
TARGET = (0.51, 0.0, 0.47)
"""Hand target behind the wall (m): 6 cm behind the centre plane, 4 cm behind the back face."""
NOMINAL_HAND = (0.3, 0.3, 0.2)
"""Hand position of the nominal start pose (m): low and to the side of the window, so that
the straight joint-space path to the goal collides (see the module docstring)."""
APPROACH_SHARE = 0.6
"""Demonstrations are on the window axis (y = 0, z = TARGET z) after this share of the path."""
HAND_PITCH_DEG = 40.0
"""Hand orientation of the nominal pose and the IK certificate: pointing +x, pitched down."""
DEMO_START_SD = 0.03
"""Spread of the demonstrations' starts around the nominal hand position (m per axis)."""
N_DEMOS = 5
START_SD_DEG = 20.0
"""Per-joint standard deviation of the start configurations (deg, thesis Sec. 5.7.2)."""
TIME_LIMIT = 180.0
"""Planning time limit per run (s, the thesis' 3 minutes)."""
LIMIT_BOUND_RUNS = 2
"""Runs at the limit (at one window) after which a planner is not run further (module doc)."""
KERNEL_SIGMA = 0.05
"""RBF width of the energy map (m)."""
ENERGY_MARGIN = 3.0
"""Slope of h along the demonstrations (per m): the 2-D problems' 1 per unit length on paths
about a third as long."""
ENERGY_C = 10.0
TASK_STEP = 0.02
"""Task-space step of hybrid eRRT's gradient steps and J+RRT's goal steps (m)."""
JOINT_STEP = 0.15
"""Joint-space extension length of every planner (rad, Euclidean)."""
CHECK_RESOLUTION = 0.02
"""Motion checks: states at most this far apart per joint (rad)."""
GOAL_TOL = 0.02
"""Hand distance to the target that counts as reached (m)."""
OMPL_GOAL_TOL = 0.02
"""OMPL's goal: within this joint-space distance (rad) of the IK goal configuration."""
WINDOW_PLANNERS = ("hybrid eRRT", "J+RRT0.4", "J+RRT0.8", "OMPL-RRTConnect", "OMPL-RRT")
QUICK_SIDES = (0.6,)
"""The quick (smoke) run's window."""
QUICK_WINDOW_PLANNERS = ("hybrid eRRT", "J+RRT0.8", "OMPL-RRTConnect")
SUMMARY_NAMES = {"hybrid eRRT": "hybrid_errt", "J+RRT0.4": "jrrt04", "J+RRT0.8": "jrrt08",
                 "OMPL-RRTConnect": "ompl_rrtconnect", "OMPL-RRT": "ompl_rrt"}
_SEED_Q = np.array([0.0, -0.35, 0.0, -2.3, 0.0, 3.52, np.pi / 4])
"""IK seed of the nominal pose: the Panda's home with the wrist turned to point the hand +x."""


@dataclass
class ArmTask:
    """The robot protocol object the planners take: task map (hand position and its
    Jacobian) and validity checker of one scene's arm.

    Parameters
    ----------
    robot : PlannerRobot
    resolution : float
        Motion-check spacing (rad per joint); OMPL's adapter reads it too.
    """

    robot: object
    resolution: float = CHECK_RESOLUTION

    def position(self, q: np.ndarray) -> np.ndarray:
        """Hand (grasp-site) position (3,) m."""
        return self.robot.fk(q)[0]

    def position_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Linear rows (3, 7) of the grasp site's Jacobian (m/rad)."""
        return self.robot.jacobian(q)[:3]

    def is_free(self, q: np.ndarray) -> bool:
        return self.robot.is_free(np.asarray(q, dtype=float))

    def motion_is_free(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        return self.robot.motion_is_free(q0, q1, resolution=self.resolution)

    @property
    def lower(self) -> np.ndarray:
        return self.robot.lower

    @property
    def upper(self) -> np.ndarray:
        return self.robot.upper


def window_scene(side: float):
    """The Panda, table and wall with a square window of ``side`` (m); the scene and its
    :class:`ArmTask`."""
    from ...sim import WallWithWindow, build_scene
    from ...sim.collision import PlannerRobot

    width, height, thickness = WALL_SIZE
    wall = WallWithWindow("wall", position=(WALL_X, 0.0, 0.0), width=width, height=height,
                          thickness=thickness, window_center=(0.0, WINDOW_Z), window_size=(side, side))
    scene = build_scene("panda", "panda_gripper", objects=[wall])
    return scene, ArmTask(PlannerRobot(scene))


def hand_orientation(arm: ArmTask) -> np.ndarray:
    """Quaternion (w, x, y, z) of the hand pointing +x, pitched :data:`HAND_PITCH_DEG` down."""
    from ...geometry import matrix_to_quat, quat_to_matrix

    level = quat_to_matrix(arm.robot.fk(_SEED_Q)[1])
    a = np.deg2rad(HAND_PITCH_DEG)
    pitch = np.array([[np.cos(a), 0.0, np.sin(a)], [0.0, 1.0, 0.0], [-np.sin(a), 0.0, np.cos(a)]])
    return matrix_to_quat(pitch @ level)


def nominal_pose(arm: ArmTask) -> np.ndarray:
    """The mean start configuration (7,): IK of :data:`NOMINAL_HAND` at :func:`hand_orientation`."""
    from ...sim.kinematics import solve_ik

    res = solve_ik(arm.robot.kinematics, np.asarray(NOMINAL_HAND), hand_orientation(arm), q0=_SEED_Q, restarts=0)
    if not res.success:
        raise RuntimeError("window bench: no IK solution for the nominal hand position")
    return res.q


def mean_hand_path(n: int = 60, start: np.ndarray | None = None) -> np.ndarray:
    """The demonstrations' path shape from ``start`` (3,; default :data:`NOMINAL_HAND`) to
    :data:`TARGET`: x linear in the path parameter u in [0, 1], the (y, z) offset from the
    window axis fading out (smoothstep) by u = :data:`APPROACH_SHARE`. (n, 3) m."""
    start = np.asarray(NOMINAL_HAND if start is None else start, dtype=float)
    target = np.asarray(TARGET, dtype=float)
    u = np.linspace(0.0, 1.0, n)
    v = np.clip(u / APPROACH_SHARE, 0.0, 1.0)
    fade = 1.0 - v * v * (3.0 - 2.0 * v)
    x = start[0] + u * (target[0] - start[0])
    yz = target[1:] + fade[:, None] * (start[1:] - target[1:])
    return np.column_stack([x, yz])


def window_demos(rng: np.random.Generator, n_demos: int = N_DEMOS, n_samples: int = 30,
                 duration: float = 2.0) -> DemoSet:
    """Synthetic hand demonstrations through the window (see the module docstring)."""
    demos = []
    for _ in range(n_demos):
        start = np.asarray(NOMINAL_HAND) + rng.normal(0.0, DEMO_START_SD, 3)
        x = mean_hand_path(n_samples, start=start)
        demos.append(Demo.from_positions(np.linspace(0.0, duration, len(x)), x))
    return DemoSet(demos)


def ik_certificate(arm: ArmTask, q_start: np.ndarray, n: int = 40) -> tuple[bool, np.ndarray]:
    """Track :func:`mean_hand_path` with position + orientation IK from ``q_start``;
    (every waypoint and segment free and solved, the configurations (k, 7))."""
    from ...sim.kinematics import solve_ik

    quat = hand_orientation(arm)
    q, qs = np.asarray(q_start, dtype=float), [np.asarray(q_start, dtype=float)]
    for p in mean_hand_path(n)[1:]:
        res = solve_ik(arm.robot.kinematics, p, quat, q0=q, restarts=0)
        if not (res.success and arm.motion_is_free(q, res.q)):
            return False, np.array(qs)
        q = res.q
        qs.append(q)
    return True, np.array(qs)


def fit_energy(demos: DemoSet) -> EnergyMap:
    """The energy map of the hand demonstrations with the target's gradient zero."""
    return EnergyMap(gamma=1.0 / (2.0 * KERNEL_SIGMA**2), C=ENERGY_C, margin=ENERGY_MARGIN).fit(
        demos, targets=np.asarray(TARGET))


def draw_start(arm: ArmTask, q_nominal: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """A free start q_nominal + N(0, (20 deg)^2 I); (start, redraws needed)."""
    redraws = 0
    while True:
        q = q_nominal + rng.normal(0.0, np.deg2rad(START_SD_DEG), len(q_nominal))
        if arm.is_free(q):
            return q, redraws
        redraws += 1


def make_window_planner(name: str, arm: ArmTask, energy: EnergyMap):
    """The planner ``name`` of :data:`WINDOW_PLANNERS` on the arm."""
    if name == "hybrid eRRT":
        return HybridERRT(energy, arm, task_step=TASK_STEP)
    if name.startswith("J+RRT"):
        return JPlusRRT(arm, task_step=TASK_STEP, p_goal=float(name[5:]))
    if name.startswith("OMPL-"):
        return OMPLPlanner(name[5:])
    raise KeyError(name)


def window_problem(arm: ArmTask, name: str, q0: np.ndarray, q_goal: np.ndarray, time_limit: float,
                   label: str) -> PlanningProblem:
    """The joint-space query of planner ``name``: a task-space goal, or OMPL's IK goal."""
    goal = (PointGoal(np.asarray(q_goal, dtype=float), OMPL_GOAL_TOL) if name.startswith("OMPL-")
            else TaskSpaceGoal(PointGoal(np.asarray(TARGET, dtype=float), GOAL_TOL), arm))
    return PlanningProblem(q0, goal, arm.lower, arm.upper, arm, step=JOINT_STEP, time_limit=time_limit,
                           name=label)


def side_label(side: float) -> str:
    """``0.25`` -> ``"window025"`` (the summary-key prefix)."""
    return f"window{int(round(side * 100)):03d}"


def run_window(n_seeds: int, time_limit: float, seed: int, rng: np.random.Generator,
               sides: tuple[float, ...] = WINDOW_SIDES, planners: tuple[str, ...] = WINDOW_PLANNERS):
    """Rows of every planner at every window, the summary keys, and the plot data.

    Starts: for seed index k the stream ``default_rng([seed, k])``, so a start is the same
    at every window unless it collides there. Demonstrations and the energy map come from
    ``rng`` and are shared by all windows (the demonstrations do not see the wall).
    """
    demos = window_demos(rng)
    t0 = time.perf_counter()
    energy = fit_energy(demos)
    fit_s = time.perf_counter() - t0
    summary = {"window_fit_s": fit_s,
               "window_fit_s_vs_libsvm_oneclass": fit_s / oneclass_fit_s(demos, 1.0 / (2.0 * KERNEL_SIGMA**2)),
               "window_time_limit_s": time_limit,
               "window_limit_bound_runs": LIMIT_BOUND_RUNS, "window_n_seeds": n_seeds}
    rows, examples, bound = [], {}, set()
    for side in sides:
        if side == min(sides):
            bound = set()
        label = side_label(side)
        _, arm = window_scene(side)
        q_nom = nominal_pose(arm)
        free, cert = ik_certificate(arm, q_nom)
        summary[f"{label}_certificate_free"] = free
        q_goal = cert[-1]
        summary[f"{label}_ik_goal_hand_error_m"] = float(np.linalg.norm(arm.position(q_goal) - np.asarray(TARGET)))
        summary[f"{label}_collision_check_us"] = check_time_s(arm, q_nom) * 1e6
        examples[label] = {"certificate": np.array([arm.position(q) for q in cert]), "results": {}}
        redraws, straight = 0, 0
        at_limit = {name: 0 for name in planners}
        for k in range(n_seeds):
            q0, r = draw_start(arm, q_nom, np.random.default_rng([seed, k]))
            redraws += r
            straight += arm.motion_is_free(q0, q_goal)
            for name in planners:
                row = {"experiment": "window", "problem": label, "window_m": side, "planner": name,
                       "seed": seed + k, "start_redraws": r}
                if name in bound:
                    rows.append({**row, "success": False, "reason": "not run (limit-bound)", "time_s": None,
                                 "nodes": None, "gradient_steps": None, "path_cost": None, "path_length": None})
                    continue
                prob = window_problem(arm, name, q0, q_goal, time_limit, label)
                res = make_window_planner(name, arm, energy).plan(prob, random_state=seed + k)
                hand = np.array([arm.position(q) for q in res.path]) if res.success else None
                valid = res.success and all(arm.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))
                rows.append({**row, "success": bool(valid), "reason": res.reason, "time_s": res.time_s,
                             "nodes": res.n_nodes, "gradient_steps": res.n_gradient_steps,
                             "path_cost": path_length(res.path) if res.success else None,
                             "path_length": path_length(hand) if res.success else None,
                             "hand_error_m": float(np.linalg.norm(hand[-1] - np.asarray(TARGET)))
                             if res.success else None})
                shown = examples[label]["results"].get(name)
                if shown is None or (res.success and not shown[0].success):  # the first solution
                    examples[label]["results"][name] = (res, hand)
                at_limit[name] += res.reason == "time limit"
                if at_limit[name] >= LIMIT_BOUND_RUNS:
                    bound.add(name)
        summary[f"{label}_start_redraws"] = redraws
        summary[f"{label}_straight_free_share"] = straight / n_seeds
    summary.update(window_summary(rows, sides, planners))
    add_check_references(summary, sides, planners)
    return rows, summary, (demos, examples)


def window_summary(rows: list[dict], sides=WINDOW_SIDES, planners=WINDOW_PLANNERS) -> dict:
    """Per window and planner: ``<label>_success_<p>``, ``<label>_median_s_<p>``,
    ``<label>_iqr_s_<p>``, ``<label>_nodes_median_<p>``, ``<label>_path_cost_median_<p>``
    (joint-space length, rad), ``<label>_runs_<p>``; ``<label>_success_jrrt`` is the better
    of the two J+RRT settings; ``<label>_median_s_hybrid_errt_vs_<p>`` the ratio of medians
    (hybrid eRRT over the other)."""
    out = {}
    for side in sides:
        label = side_label(side)
        for name in planners:
            key = SUMMARY_NAMES[name]
            run = [r for r in rows if r["problem"] == label and r["planner"] == name and r["time_s"] is not None]
            out[f"{label}_runs_{key}"] = len(run)
            seeds = [r for r in rows if r["problem"] == label and r["planner"] == name]
            if seeds:
                out[f"{label}_success_{key}_of_seeds"] = sum(r["success"] for r in seeds) / len(seeds)
            if not run:
                continue
            t = np.array([r["time_s"] for r in run])
            ok = [r for r in run if r["success"]]
            q25, q50, q75 = np.percentile(t, [25, 50, 75])
            out[f"{label}_success_{key}"] = len(ok) / len(run)
            out[f"{label}_median_s_{key}"] = float(q50)
            out[f"{label}_iqr_s_{key}"] = float(q75 - q25)
            out[f"{label}_nodes_median_{key}"] = float(np.median([r["nodes"] for r in run]))
            out[f"{label}_path_cost_median_{key}"] = float(np.median([r["path_cost"] for r in ok])) if ok else None
            out[f"{label}_hand_path_m_median_{key}"] = float(np.median([r["path_length"] for r in ok])) if ok else None
        jr = [out.get(f"{label}_success_{k}") for k in ("jrrt04", "jrrt08")]
        jr = [v for v in jr if v is not None]
        if jr:
            out[f"{label}_success_jrrt"] = max(jr)
        ref = out.get(f"{label}_median_s_hybrid_errt")
        for name in planners:
            key = SUMMARY_NAMES[name]
            other = out.get(f"{label}_median_s_{key}")
            if ref is not None and other and key != "hybrid_errt":
                out[f"{label}_median_s_hybrid_errt_vs_{key}"] = ref / other
    return out


def add_check_references(summary: dict, sides=WINDOW_SIDES, planners=WINDOW_PLANNERS) -> None:
    """``<label>_median_s_<p>_vs_collision_check``: the median planning time in units of one
    collision check (``is_free`` at the nominal pose) measured at that window in the same run."""
    for side in sides:
        label = side_label(side)
        check = summary.get(f"{label}_collision_check_us")
        for name in planners:
            key = SUMMARY_NAMES[name]
            t = summary.get(f"{label}_median_s_{key}")
            if check and t is not None:
                summary[f"{label}_median_s_{key}_vs_collision_check"] = t / (check * 1e-6)
