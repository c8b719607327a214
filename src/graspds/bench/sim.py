"""Bench ``sim``: costs of the simulated-robot layer (MuJoCo Panda + Inspire hand).

Reports the model load time (compose + compile a scene), one ``mj_step``, one DLS IK
iteration, collision checks per second at random configurations, and the real-time
factor of a 1 kHz closed loop with a trivial (hold) policy; plus one scripted
reach-and-grasp episode (outcome and policy compute time) and PNG snapshots.
Timings are medians (see :mod:`graspds.bench.timing`); other processes on the machine
make them noisy.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .report import write_report
from .timing import median_seconds, per_call_us

TARGET_CHECKS_PER_S = 20_000
TARGET_REALTIME_FACTOR = 3.0


def _demo_scene():
    from ..sim import Sphere, Stand, build_scene

    radius = 0.035
    stand = Stand("stand", position=(0.55, 0.0, 0.0), height=0.12, cup_radius=0.6 * radius)
    ball = Sphere("ball", position=stand.ball_position(radius), radius=radius)
    return build_scene("panda", "inspire", objects=[ball, stand])


def _grasp_start(scene) -> np.ndarray:
    from ..sim.kinematics import Kinematics, solve_ik
    from ..sim.policies import OVERHAND

    result = solve_ik(Kinematics(scene), np.array([0.5, 0.0, 0.3]), OVERHAND, restarts=0)
    return result.q


def render_demo_episode(out_dir: Path) -> list[Path]:
    """Run one scripted reach-and-grasp of a ball (Panda + Inspire hand) and write
    ``sim_grasp.png`` (four key frames) and ``sim_grasp.gif`` into ``out_dir``.

    Returns the written paths.
    """
    from ..sim import save_clip, save_png
    from ..sim.episode import Recording, run_episode
    from ..sim.policies import ReachGraspPolicy

    out_dir = Path(out_dir)
    scene = _demo_scene()
    episode = run_episode(ReachGraspPolicy(), scene, rate_hz=100.0, duration=5.0,
                          q0=_grasp_start(scene), lift_test=True,
                          record=Recording(fps=5.0, width=400, height=300, view="front"))
    frames = episode.frames
    picks = [frames[i] for i in np.linspace(0, len(frames) - 1, 4).astype(int)]
    sheet = np.concatenate([np.concatenate(picks[:2], axis=1),
                            np.concatenate(picks[2:], axis=1)], axis=0)
    png = save_png(sheet, out_dir / "sim_grasp.png")
    gif = save_clip(frames, out_dir / "sim_grasp.gif", fps=10.0)
    return [png, gif]


def run(json_path, plots_dir=None, quick: bool = False) -> dict:
    """Run the bench, write the JSON report to ``json_path`` and PNGs to ``plots_dir``.

    ``quick`` shortens every measurement (for tests); the numbers are then rougher.
    """
    from ..sim import build_scene, save_png  # sets MUJOCO_GL before MuJoCo loads
    from ..sim.collision import PlannerRobot
    from ..sim.episode import run_episode
    from ..sim.kinematics import Kinematics, ik_iteration
    from ..sim.policies import OVERHAND, HoldPolicy, ReachGraspPolicy
    from ..sim.render import SceneRenderer

    import mujoco

    rows = []
    load_s = median_seconds(lambda: build_scene("panda", "inspire"), repeats=1 if quick else 3)
    rows.append({"measure": "model_load", "value": load_s, "unit": "s",
                 "what": "compose + compile Panda + Inspire + table"})

    scene = _demo_scene()
    m, d = scene.model, scene.data
    scene.reset(_grasp_start(scene))
    step_us = per_call_us(lambda: mujoco.mj_step(m, d), calls=200 if quick else 2000,
                          rounds=3 if quick else 7)
    rows.append({"measure": "mj_step", "value": step_us, "unit": "us",
                 "what": "one physics step (1 ms), arm + hand + ball on a stand"})

    kin = Kinematics(scene)
    target_p, target_q = kin.fk(scene.home)
    target_p = target_p + np.array([0.05, 0.05, -0.05])
    q = scene.home.copy()
    sid = scene.ee_site

    def one_iteration():
        ik_iteration(kin, q, target_p, target_q, sid, 0.02, 0.3, scene.home, 0.05, 0.2)

    ik_us = per_call_us(one_iteration, calls=200 if quick else 2000, rounds=3 if quick else 7)
    rows.append({"measure": "ik_iteration", "value": ik_us, "unit": "us",
                 "what": "one DLS iteration, position + orientation, nullspace posture"})

    robot = PlannerRobot(scene)
    rng = np.random.default_rng(0)
    n_checks = 2000 if quick else 20000
    qs = rng.uniform(scene.lower, scene.upper, size=(n_checks, 7))
    robot.is_free(qs[0])
    t0 = time.perf_counter()
    n_free = sum(robot.is_free(x) for x in qs)
    checks_per_s = n_checks / (time.perf_counter() - t0)
    rows.append({"measure": "collision_checks", "value": checks_per_s, "unit": "1/s",
                 "what": f"is_free at {n_checks} uniform random configurations "
                         f"({n_free / n_checks:.0%} free)"})
    t0 = time.perf_counter()
    for _ in range(n_checks // 4):
        robot.is_free(scene.home)
    checks_free_per_s = (n_checks // 4) / (time.perf_counter() - t0)
    rows.append({"measure": "collision_checks_free", "value": checks_free_per_s,
                 "unit": "1/s", "what": "is_free at a collision-free configuration"})

    loop_duration = 1.0 if quick else 5.0
    rtfs = [run_episode(HoldPolicy(), scene, rate_hz=1000.0, duration=loop_duration)
            .realtime_factor for _ in range(1 if quick else 3)]
    rtf = float(np.median(rtfs))
    rows.append({"measure": "realtime_factor_1khz", "value": rtf, "unit": "x",
                 "what": f"hold policy, 1 kHz control and physics, {loop_duration} s episodes"})

    grasp_ep = run_episode(ReachGraspPolicy(orientation=OVERHAND), scene, rate_hz=100.0,
                           duration=5.0, q0=_grasp_start(scene), lift_test=True)
    policy_us = float(np.nanmedian(grasp_ep.policy_time) * 1e6)
    rows.append({"measure": "scripted_grasp_success", "value": int(grasp_ep.grasp.success),
                 "unit": "bool", "what": f"fingers in contact: {list(grasp_ep.grasp.fingers)}"})
    rows.append({"measure": "scripted_grasp_policy_step", "value": policy_us, "unit": "us",
                 "what": "median policy.step time of the scripted reach-and-grasp"})

    if plots_dir is not None:
        plots = Path(plots_dir)
        scene.reset(_grasp_start(scene))
        with SceneRenderer(scene, 640, 480) as renderer:
            for view in ("front", "side", "hand"):
                save_png(renderer.render(view), plots / f"sim_scene_{view}.png")
        if not quick:
            render_demo_episode(plots)

    summary = {
        "model_load_s": load_s,
        "mj_step_us": step_us,
        "ik_iteration_us": ik_us,
        "collision_checks_per_s": checks_per_s,
        "collision_checks_free_per_s": checks_free_per_s,
        "realtime_factor_1khz": rtf,
        "scripted_grasp_success": bool(grasp_ep.grasp.success),
        "policy_step_us": policy_us,
        "target_collision_checks_per_s": TARGET_CHECKS_PER_S,
        "target_realtime_factor_1khz": TARGET_REALTIME_FACTOR,
        "collision_target_met": checks_per_s >= TARGET_CHECKS_PER_S,
        "realtime_target_met": rtf >= TARGET_REALTIME_FACTOR,
        "quick": quick,
    }
    write_report("sim", rows, summary, json_path)
    return summary
