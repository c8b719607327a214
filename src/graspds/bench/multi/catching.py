"""Experiment 4: catching a thrown two-handled object at real gravity (thesis Fig. 3.12).

A :class:`graspds.sim.Dumbbell` (two 3.5 cm balls 18 cm apart on a bar, 0.12 kg) is
thrown in front of the Panda + Inspire hand with random release heights, velocities,
tilts and spins (:func:`draw_throw`) and flies at g = 9.81 m/s^2 (no slowed time). The
hand waits palm up at a ready pose below the catch zone.

* Model: a :class:`graspds.multi.MultiAttractorDS` (ASVM) learned in the object frame
  on approaches from below toward the two balls (closed-form funnels, as experiment 3,
  :func:`graspds.data.synthetic_multi_attractor.synthetic_grasp_approaches`; SEDS base
  DS; kernel width chosen as in experiment 3 on the training data), and beside it the
  naive switching :class:`graspds.multi.SVMSwitchingDS` (same data, base DS, width).
* Catch point and time (:func:`graspds.sim.flight.plan_interception`, at the release):
  the earliest point of the predicted flight (parabola + torque-free rotation with the
  body's inertia) whose object origin lies in :data:`ZONE` and which the hand can reach
  in time under the Panda's datasheet joint-speed and -acceleration limits (a Jacobian
  estimate, see :mod:`graspds.sim.flight`). A throw for which no such point exists is
  *unreachable*: it is run and judged like any other,
  and reported apart (``catch_success_asvm_reachable`` is the rate over the reachable
  ones).
* Run time (:class:`graspds.sim.catch_policy.ObjectFrameCatchPolicy`): velocity
  matching (``frame="matched"``, Kim, Shukla, Billard 2014): the attractor frame rests
  at the object's predicted pose :data:`MATCH_TIME` s before the catch, then moves along
  the predicted flight into the catch point with the object's predicted velocity as
  feed-forward (the moving-target DS ``xdot = f(x - x*(t)) + x*dot(t)``) and brakes to
  rest :data:`BRAKE_DISTANCE` m past it, so the hand arrives moving with the object and
  decelerates with it. Ablation on the same throws (``*_no_feedforward``, the previous
  run time): the frame at rest at the predicted catch pose until :data:`FOLLOW_LEAD` s
  before the catch, then the object's current pose (``frame="predicted"``). Neither
  uses the current pose throughout, as the thesis
  does on the KUKA: the object falls at 2-4 m/s, faster than the arm moves the hand
  (1.3 m/s by the Jacobian bound at the ready pose, about 1 m/s measured), so a hand
  chasing the object's current pose trails it (the ablation measures it); going to where it will be is what the prediction is for. The hand
  follows the modulated DS toward whichever attractor region it is in; commanded joint
  rates are clipped to the datasheet limits (the arm controller's ``max_joint_speed``)
  and the hand's speed is bounded along its direction; the fingers close
  :data:`CLOSE_LEAD_MATCHED` (:data:`CLOSE_LEAD` without feed-forward) s before the
  catch time.
* Ablations on the same throws (full mode): no feed-forward (ASVM and naive), the
  current-pose frame throughout and the fixed palm-up heading.
* Success: the lift test of :mod:`graspds.sim.lift` (held, two fingers, rises with the
  hand 10 cm) after :data:`SETTLE` s past the catch time.

Seeds: tuned on development seed 100, the velocity matching on 100-102 (the multi
bench's development seeds);
the report seed is the CLI default 0. Constants chosen from outcomes say so below.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...data.synthetic_multi_attractor import synthetic_grasp_approaches
from ...ds import SEDS
from ...geometry import matrix_to_quat, quat_exp, quat_from_axes, quat_multiply, quat_to_matrix
from ...multi import MultiAttractorDS, SVMSwitchingDS
from ...sim import Dumbbell, build_scene
from ...sim.catch_policy import ObjectFrameCatchPolicy
from ...sim.episode import Episode, run_episode
from ...sim.flight import BodyInertia, CatchZone, FlightState, plan_interception
from ...sim.grasp_pose import sphere_hold_point
from ...sim.kinematics import Kinematics, solve_ik
from ...sim.perturbations import ThrowObject
from ...sim.robots import HANDS
from .selection import choose

GRAVITY = 9.81  # m/s^2: real gravity
HAND = HANDS["inspire"]
HALF_LENGTH = 0.09
OBJECT = Dumbbell("bell", position=(0.5, 0.0, 0.8), half_length=HALF_LENGTH)
SITES = OBJECT.grasp_sites()
GRASP_POINTS = np.array([SITES["a"], SITES["b"]])
HOLD_POINT = sphere_hold_point(HAND, OBJECT.handle_radius)
#: Palm-up heading (fingers turned 150 degrees left of the base-to-object direction), the
#: palm-up orientation of the cds bench (:data:`graspds.bench.cds.demos.PALM_UP_QUAT`,
#: in the range of headings the Panda reaches palm up).
PALM_UP_TURN = np.pi / 2 - HAND.top_grasp_yaw
MAX_TURN = np.deg2rad(50.0)
"""Largest turn (rad) of the fingers' heading away from PALM_UP_TURN to put the bar
across the hand (:func:`grasp_orientation`): the palm-up headings the Panda reaches span
about 30-145 degrees left of the base-to-object direction (cds bench); 150 +- 50
degrees overlaps most of that range (set before any run). Added after the bar's other ball hit the forearm in
development throw 4 (seed 100) with the fixed palm-up heading."""
#: Where the object's origin may be caught (m, world; the table top is z = 0): in front
#: of the base, where the palm-up hand reaches. The top was 0.5 m at first; no
#: development throw (seed 100) then had a reachable point where it flew slower than
#: HOLDABLE_SPEED, and the Panda reaches palm-up hold points up to 0.8 m (IK at
#: x = 0.4-0.6 m), so it is 0.75 m.
ZONE = CatchZone((0.35, -0.25, 0.15), (0.65, 0.25, 0.75))
#: Hold point of the palm-up hand at the ready pose (m), below the zone's centre.
READY = np.array([0.5, 0.0, 0.20])
#: Throw distribution: release origin (m), origin velocity (m/s), tilt (rad, about the
#: bar's normal) and world angular velocity (rad/s). Releases first drew z in 0.6-1.1 m
#: and v_z in -1.0-1.5 m/s: all 10 development throws (seed 100) reached the zone at
#: 2.5-3.6 m/s and none was caught (HOLDABLE_SPEED: the still hand holds drops
#: arriving at 0.6 m/s, not at 2.4 m/s); the range now reaches down to 0.35 m with tosses up
#: to 2 m/s, so slow arrivals (near a toss's apex) are drawn beside the fast ones. The
#: lateral ranges (release y +-0.35 m, beyond the zone's +-0.25 m, and horizontal speeds
#: up to 0.6 m/s) were widened after every development throw had a reachable catch
#: point, so that some throws leave or miss the zone (unreachable, reported as such).
RELEASE_LOW, RELEASE_HIGH = np.array([0.40, -0.35, 0.35]), np.array([0.60, 0.35, 0.90])
VELOCITY_LOW, VELOCITY_HIGH = np.array([-0.6, -0.6, -0.5]), np.array([0.6, 0.6, 2.0])
MAX_TILT = 0.3
SPIN_HIGH = np.array([1.0, 1.0, 4.0])
#: Demonstrations toward each ball: from below, tilted 30 degrees outward (so the two
#: classes' starts do not overlap), 5 x 15 points per class as experiment 3; a fast
#: reach (normal rate 5 / s: 1.5 m/s at 30 cm), set before any run.
APPROACH_TILT = np.deg2rad(30.0)
DEMO = dict(n_trajectories=5, points_per_trajectory=15, start_distance=(0.15, 0.3), cone_deg=25.0,
            tangential_rate=8.0, normal_rate=5.0, duration=1.2)
GAMMAS = [25.0, 100.0, 400.0]
"""RBF gamma candidates (1/m^2), those of experiment 3."""
QUICK_GAMMA = 100.0
"""The width the full choice picks on development seed 100 (``quick`` skips the choice)."""
ROA = dict(n_levels=4, resolution=24, max_points=16, dt=0.02, max_steps=600, tol=1e-2)
MAX_ERROR_PCT = 5.0
CLOSE_LEAD = 0.0
"""s before the catch time the fingers start closing (they reach ~0.3 mean curl in
0.18 s and ~0.5 in 0.31 s, measured open -> closed without an object). 0.15 s at first;
on development seed 100, 12 throws, 0.0 caught 1 and 0.15 none (at each FOLLOW_LEAD of
0, 0.1, 0.2 s); dumbbells dropped 2 and 10 cm into the still hand, the bar out of
either side of it: closing at the arrival held 3 of 4, closing 0.15 s early 1 of 4
(closed early, the fingers let the ball roll off)."""
FOLLOW_LEAD = 0.1
"""s before the catch time the attractor frame turns from the predicted catch pose to
the object's current pose (ObjectFrameCatchPolicy.follow_lead). 0, 0.1 and 0.2 s each
caught 1 of 12 development throws (seed 100); the middle value is kept."""
HOLDABLE_SPEED = 1.0
"""m/s: arrival speed the palm-up hand can hold, for ``catch_slow_reachable_fraction``:
dumbbells dropped into the still hand, the bar out of either side, fingers closing at
the arrival, were held from 2 cm (0.6 m/s) on both sides, from 10 cm (1.4 m/s) on one,
from 30 cm (2.4 m/s) on neither."""
MATCH_TIME = 0.1
"""s before the catch time the matched attractor frame starts moving along the predicted
flight (ObjectFrameCatchPolicy.match_time). Development seeds 100-102, 15 throws each (21
reachable), ASVM caught (median hold-point gap to the nearer ball at the catch time,
median speed of the object relative to the hand there): 0.05 s 0 (8.7 cm, 1.65 m/s),
0.1 s 2 (10.4 cm, 1.43 m/s), 0.15 s 2 (12.7 cm, 1.41 m/s), 0.2 s 2; without the
feed-forward 3 (14.1 cm, 1.66 m/s). 0.1 s: the first value of the best count."""
BRAKE_DISTANCE = 0.1
"""m past the catch point the matched attractor frame stops in
(ObjectFrameCatchPolicy.brake_distance). Same development throws (MATCH_TIME 0.1 s):
0.05 m caught 2, 0.1 m 2, 0.2 m 0 of 21."""
CLOSE_LEAD_MATCHED = 0.0
"""CLOSE_LEAD of the matched frame: 0.1 s caught 0 of the 21 development throws at
MATCH_TIME 0.1 s and at 0.2 s (0.0 s: 2 and 2); matching lowers the relative speed by
~0.2 m/s only (the arm is slower than the object), too little for closing early."""
SETTLE = 0.6
"""s after the catch time before the lift test."""
CLOSED = np.full(6, 0.8)
"""Finger target of the catch: the cds bench's power-grasp posture (squeezes a 3-4.5 cm
ball with the actuators' force limit)."""
TRIALS = 50
RATE_HZ = 100.0


@dataclass(frozen=True)
class Throw:
    """One randomized throw: the object at its release (time 0)."""

    release: FlightState

    @property
    def quat(self) -> tuple[float, ...]:
        return tuple(float(v) for v in self.release.quat)


def grasp_orientation(catch: FlightState, base_position=(0.0, 0.0, 0.0), max_turn: float = MAX_TURN) -> np.ndarray:
    """Palm-up grasp orientation (3, 3) for the object's predicted catch state: the
    fingers across the bar (the bar along the grasp frame's y axis, out of the hand's
    side, not over the fingers or onto the forearm), of the two such headings the one
    nearest the palm-up heading, turned at most ``max_turn`` rad from it (0: the fixed
    palm-up heading)."""
    rel = catch.position - np.asarray(base_position, float)
    default = np.arctan2(rel[1], rel[0]) + PALM_UP_TURN
    bar = quat_to_matrix(catch.quat)[:, 0]
    across = np.arctan2(bar[1], bar[0]) + np.pi / 2
    turn = (across - default + np.pi / 2) % np.pi - np.pi / 2  # nearest of across, across + pi
    psi = default + np.clip(turn, -max_turn, max_turn)
    return quat_to_matrix(quat_from_axes((np.cos(psi), np.sin(psi), 0.0), (0.0, 0.0, 1.0)))


def draw_throw(rng: np.random.Generator) -> Throw:
    """A throw from the distribution above (uniform in each range, yaw uniform)."""
    p = rng.uniform(RELEASE_LOW, RELEASE_HIGH)
    v = rng.uniform(VELOCITY_LOW, VELOCITY_HIGH)
    yaw = quat_exp([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
    tilt = quat_exp([0.0, rng.uniform(-MAX_TILT, MAX_TILT), 0.0])
    omega = rng.uniform(-SPIN_HIGH, SPIN_HIGH)
    return Throw(FlightState(p, quat_multiply(yaw, tilt), v, omega))


def demonstrations(rng: np.random.Generator) -> list:
    """Object-frame approaches of the hand's hold point toward the two balls."""
    s, c = np.sin(APPROACH_TILT), np.cos(APPROACH_TILT)
    normals = np.array([[-s, 0.0, -c], [s, 0.0, -c]])
    sets, _ = synthetic_grasp_approaches(GRASP_POINTS, normals, **DEMO, random_state=int(rng.integers(2**31)))
    return sets


def fit_models(rng: np.random.Generator, quick: bool = False
               ) -> tuple[MultiAttractorDS, SVMSwitchingDS, list, list[dict[str, Any]]]:
    """ASVM and naive switching on the same demos, base DS and width (experiment 3's
    choice on the training data; QUICK_GAMMA when ``quick``)."""
    sets = demonstrations(rng)
    bases = [SEDS(n_init=1, random_state=int(rng.integers(2**31))).fit(s) for s in sets]
    rows: list[dict[str, Any]] = []
    gamma = QUICK_GAMMA
    if not quick:
        X = np.concatenate([s.positions() for s in sets])
        lo, hi = X.min(axis=0) - 0.05, X.max(axis=0) + 0.05
        choice, rows = choose("catch", MultiAttractorDS(base_ds=bases), sets, GAMMAS, lo, hi, ROA, rng, "base",
                              MAX_ERROR_PCT)
        gamma = choice.gamma
    asvm = MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets)
    naive = SVMSwitchingDS(gamma=gamma, base_ds=bases).fit(sets)
    return asvm, naive, sets, rows


@dataclass
class Robot:
    """The ready configuration and what the catch planning needs of the arm."""

    q_ready: np.ndarray
    hold_position: np.ndarray
    jacobian: np.ndarray
    joint_speed_limit: np.ndarray
    joint_acceleration_limit: np.ndarray
    base_position: np.ndarray


def ready_robot() -> Robot:
    """Solve the ready pose (palm up, hold point at READY) and its Jacobian."""
    scene = build_scene("panda", "inspire", objects=[OBJECT])
    kin = Kinematics(scene)
    base = scene.data.xpos[scene.model.body("base").id].copy()
    R = grasp_orientation(FlightState(READY, (1.0, 0.0, 0.0, 0.0), np.zeros(3), np.zeros(3)), base)
    ik = solve_ik(kin, READY - R @ HOLD_POINT, matrix_to_quat(R))
    if not ik.success:
        raise RuntimeError(f"ready pose out of reach: IK error {ik.position_error * 1e3:.1f} mm")
    J = kin.jacobian(ik.q)[:3]
    return Robot(ik.q, READY.copy(), J, scene.joint_speed_limit.copy(), scene.joint_acceleration_limit.copy(), base)


def plan(throw: Throw, robot: Robot, inertia: BodyInertia, max_object_speed: float = float("inf")):
    """The catch of ``throw`` (:func:`graspds.sim.flight.plan_interception`) among the
    points where the object flies at most ``max_object_speed`` m/s."""
    return plan_interception(throw.release, ZONE, robot.hold_position, robot.jacobian, robot.joint_speed_limit,
                             joint_acceleration_limit=robot.joint_acceleration_limit, gravity=GRAVITY, grasp_points=GRASP_POINTS, inertia=inertia,
                             max_object_speed=max_object_speed)


def run_throw(field, throw: Throw, robot: Robot, interception, frame: str = "matched",
              max_turn: float = MAX_TURN, close_lead: float | None = None,
              match_time: float = MATCH_TIME, brake_distance: float = BRAKE_DISTANCE
              ) -> tuple[Episode, ObjectFrameCatchPolicy]:
    """One catch attempt of ``field`` on ``throw`` (module docstring) with the attractor
    frame ``frame`` (ObjectFrameCatchPolicy; "current" for a throw never in the zone),
    the grasp heading's largest turn ``max_turn`` (:func:`grasp_orientation`), the
    fingers' lead ``close_lead`` (default: CLOSE_LEAD_MATCHED for "matched", else
    CLOSE_LEAD) and the matched frame's ``match_time`` and ``brake_distance``."""
    if close_lead is None:
        close_lead = CLOSE_LEAD_MATCHED if frame == "matched" else CLOSE_LEAD
    obj = Dumbbell("bell", position=tuple(throw.release.position), quat=throw.quat, hold=True,
                   half_length=HALF_LENGTH)
    scene = build_scene("panda", "inspire", objects=[obj], target="bell")
    scene.reset(robot.q_ready)
    kin = Kinematics(scene)
    catch = interception.state if interception.state is not None else throw.release
    t_catch = interception.time if np.isfinite(interception.time) else 0.0
    policy = ObjectFrameCatchPolicy(field, "bell", catch, t_catch, HOLD_POINT,
                                    lambda c: grasp_orientation(c, robot.base_position, max_turn), kin,
                                    scene.joint_speed_limit, CLOSED, close_lead,
                                    frame=frame if interception.state is not None else "current",
                                    follow_lead=FOLLOW_LEAD, match_time=match_time,
                                    brake_distance=brake_distance, gravity=GRAVITY)
    events = [ThrowObject(0.0, "bell", tuple(throw.release.linear_velocity), tuple(throw.release.angular_velocity))]
    episode = run_episode(policy, scene, rate_hz=RATE_HZ, duration=t_catch + SETTLE, perturbations=events,
                          q0=robot.q_ready, lift_test=True,
                          controller_options={"max_joint_speed": scene.joint_speed_limit})
    return episode, policy


def _attempt(name: str, field, throw: Throw, robot: Robot, phys, slow, k: int, **options
             ) -> tuple[dict[str, Any], Episode]:
    episode, policy = run_throw(field, throw, robot, phys, **options)
    g = episode.grasp
    regions = np.asarray(policy.regions)
    state = phys.state
    return {"experiment": "catch", "kind": "throw", "method": name, "throw": k,
            "success": bool(g.success), "reachable": bool(phys.reachable),
            "in_zone": state is not None, "slow_reachable": bool(slow.reachable),
            "flight_time": float(phys.time), "time_needed": float(phys.time_needed),
            "catch_speed": float(np.linalg.norm(state.linear_velocity)) if state is not None else float("nan"),
            "catch_z": float(state.position[2]) if state is not None else float("nan"),
            "release_z": float(throw.release.position[2]), "release_vz": float(throw.release.linear_velocity[2]),
            "region_switches": int(np.count_nonzero(np.diff(regions))) if regions.size else 0,
            "final_region": int(regions[-1]) if regions.size else -1,
            "enclosure_margin_mm": 1000.0 * float(g.enclosure_margin), "fingers": len(g.fingers),
            "object_rise": float(g.object_rise),
            "policy_step_us_p50": 1e6 * float(np.nanmedian(episode.policy_time))}, episode


def _rate(rows: list[dict[str, Any]], method: str, only=None) -> float | None:
    sel = [r["success"] for r in rows if r["method"] == method and (only is None or r[only])]
    return float(np.mean(sel)) if sel else None


def mj_step_us(robot: Robot, steps: int = 2000) -> float:
    """Median-of-rounds cost (us) of one plain ``mj_step`` of the catching scene: the
    in-run reference of the policy's step cost."""
    import mujoco

    from ..timing import per_call_us

    scene = build_scene("panda", "inspire", objects=[OBJECT], target="bell")
    scene.reset(robot.q_ready)
    return per_call_us(lambda: mujoco.mj_step(scene.model, scene.data), calls=steps, rounds=5)


def run(rng: np.random.Generator, plots: Path | None, n_trials: int = TRIALS, quick: bool = False
        ) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Experiment 4 (module docstring): ``n_trials`` throws, each caught by the ASVM and
    by the naive switching with velocity matching and (unless ``quick``) ablations on
    the same throws: both without the feed-forward (``frame="predicted"``,
    ``catch_success_{asvm,naive}_no_feedforward``), and the ASVM with the attractor frame
    on the object's current pose throughout (the thesis' choice,
    ``catch_success_asvm_current_frame``) and with the fixed palm-up heading
    (``max_turn = 0``, ``catch_success_asvm_fixed_heading``); rows per attempt, summary
    keys ``catch_*`` (None for a method not run)."""
    t0 = time.perf_counter()
    model_rng, throw_rng = rng.spawn(2)
    asvm, naive, sets, rows = fit_models(model_rng, quick)
    robot = ready_robot()
    scene = build_scene("panda", "inspire", objects=[OBJECT])
    inertia = BodyInertia.of_body(scene.model, scene.model.body("bell").id)
    throws = [draw_throw(throw_rng) for _ in range(n_trials)]
    methods = [("asvm", asvm, {}), ("naive", naive, {})]
    if not quick:  # ablations on the same throws
        methods += [("asvm_no_feedforward", asvm, {"frame": "predicted"}),
                    ("naive_no_feedforward", naive, {"frame": "predicted"}),
                    ("asvm_current_frame", asvm, {"frame": "current"}),
                    ("asvm_fixed_heading", asvm, {"max_turn": 0.0})]
    shown: tuple[Episode, dict, Throw, Any] | None = None
    attempts = []
    for k, throw in enumerate(throws):
        phys = plan(throw, robot, inertia)
        slow = plan(throw, robot, inertia, HOLDABLE_SPEED)
        for name, field, options in methods:
            row, episode = _attempt(name, field, throw, robot, phys, slow, k, **options)
            attempts.append(row)
            if name == "asvm" and (shown is None or (row["success"] and not shown[1]["success"])):
                shown = (episode, row, throw, phys)
    rows += attempts
    asvm_rows = [r for r in attempts if r["method"] == "asvm"]
    step_us = float(np.median([r["policy_step_us_p50"] for r in asvm_rows]))
    ref_us = mj_step_us(robot)
    summary = {
        "catch_trials": n_trials, "catch_gravity": GRAVITY, "catch_gamma": float(asvm.gamma),
        "catch_n_sv": int(asvm.n_support_.sum()),
        "catch_success_asvm": _rate(attempts, "asvm"), "catch_success_naive": _rate(attempts, "naive"),
        "catch_success_asvm_reachable": _rate(attempts, "asvm", "reachable"),
        "catch_success_asvm_no_feedforward": _rate(attempts, "asvm_no_feedforward"),
        "catch_success_naive_no_feedforward": _rate(attempts, "naive_no_feedforward"),
        "catch_success_asvm_no_feedforward_reachable": _rate(attempts, "asvm_no_feedforward", "reachable"),
        "catch_success_asvm_current_frame": _rate(attempts, "asvm_current_frame"),
        "catch_success_asvm_fixed_heading": _rate(attempts, "asvm_fixed_heading"),
        "catch_success_naive_reachable": _rate(attempts, "naive", "reachable"),
        "catch_reachable_fraction": float(np.mean([r["reachable"] for r in asvm_rows])),
        "catch_in_zone_fraction": float(np.mean([r["in_zone"] for r in asvm_rows])),
        "catch_slow_reachable_fraction": float(np.mean([r["slow_reachable"] for r in asvm_rows])),
        "catch_flight_time_median_s": float(np.nanmedian([r["flight_time"] for r in asvm_rows])),
        "catch_speed_median": float(np.nanmedian([r["catch_speed"] for r in asvm_rows])),
        "catch_region_switches_mean_asvm": float(np.mean([r["region_switches"] for r in asvm_rows])),
        "catch_region_switches_mean_naive": float(np.mean([r["region_switches"] for r in attempts
                                                           if r["method"] == "naive"])),
        "catch_policy_step_us_p50": step_us, "catch_mj_step_us_p50": ref_us,
        "catch_policy_step_us_p50_vs_mj_step": step_us / ref_us,
        "catch_wall_s": time.perf_counter() - t0,
    }
    if plots is not None and shown is not None:
        from .plots import plot_catch_success, plot_catch_trial

        plot_catch_success(plots / "multi_catch_success.png", attempts, GRAVITY)
        episode, row, throw, phys = shown
        plot_catch_trial(plots / "multi_catch_trial.png", episode, HOLD_POINT, GRASP_POINTS, phys, row)
    return rows, summary
