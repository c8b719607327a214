"""Bench ``sim``: costs of the simulated-robot layer (MuJoCo Panda + Inspire hand) and
the success rate of the scripted reach-and-grasp.

Reports the model load time (compose + compile a scene), one ``mj_step``, one DLS IK
iteration, collision checks per second at random configurations, and the real-time
factor of a 1 kHz closed loop with a trivial (hold) policy; then the scripted top grasp
(:class:`graspds.sim.scripted_grasp.ReachGraspPolicy`) over randomized trials
(:mod:`graspds.sim.grasp_trials`: balls of 3-4.5 cm on the table at random reachable
places, plus pushed hands, switched targets and dropped balls), with its policy compute
time; and PNG snapshots. Timings are medians (see :mod:`graspds.bench.timing`); other
processes on the machine make them noisy, so each comes with an in-run reference as a
``<name>_vs_<reference>`` ratio key: the IK iteration and the grasp policy's step
against one ``mj_step``, a collision check against one ``mj_forward`` (which runs the
same collision detection plus the dynamics).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .report import write_report
from .timing import median_seconds, per_call_us

TARGET_CHECKS_PER_S = 20_000
TARGET_REALTIME_FACTOR = 3.0
TARGET_GRASP_SUCCESS = 0.98
GRASP_TRIALS = {"plain": 50, "push": 20, "swap": 20, "drop": 20}
QUICK_GRASP_TRIALS = {"plain": 2, "push": 1, "swap": 1, "drop": 1}
DEMO_BALL = ((0.55, 0.1, 0.04), 0.04)  # centre (m), radius (m)


def _demo_scene():
    from ..sim.grasp_trials import BallTrial, ball_scene

    return ball_scene([BallTrial(*DEMO_BALL)])


def _save_sheet(images: list[np.ndarray], titles: list[str], title: str, path: Path,
                columns: int = 3) -> Path:
    """Tile RGB images (each (h, w, 3) uint8) with a caption each into a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = -(-len(images) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.0 * columns, 3.2 * rows + 0.4),
                             squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, image, caption in zip(axes.flat, images, titles):
        ax.imshow(image)
        ax.set_title(caption, fontsize=10)
    fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def render_demo_episode(out_dir: Path) -> list[Path]:
    """Run one scripted reach-and-grasp of a ball on the table (Panda + Inspire hand) and
    write ``sim_grasp.png`` (six captioned key frames: the reach from the front, then
    close-ups of the hand and the ball while closing, holding and after the lift) and
    ``sim_grasp.gif`` into ``out_dir``.

    Returns the written paths.
    """
    from ..sim import SceneRenderer, save_clip
    from ..sim.episode import Recording, run_episode
    from ..sim.scripted_grasp import ReachGraspPolicy

    out_dir = Path(out_dir)
    scene = _demo_scene()
    stills: list[tuple[str, np.ndarray]] = []

    class Snapshots:
        """The policy, plus a close-up when the fingers start closing and one when they
        hold (the frame shown is the state the policy saw)."""

        def __init__(self, policy, renderer) -> None:
            self.policy, self.renderer, self.seen = policy, renderer, set()

        @property
        def phase(self) -> str:
            return self.policy.phase

        def step(self, state, dt):
            command = self.policy.step(state, dt)
            if self.policy.phase in ("close", "hold") and self.policy.phase not in self.seen:
                self.seen.add(self.policy.phase)
                label = "fingers closing" if self.policy.phase == "close" else "holding"
                stills.append((f"{label}, t = {state.time:.1f} s",
                               self.renderer.render("hand")))
            return command

    with SceneRenderer(scene, 400, 300) as renderer:
        policy = Snapshots(ReachGraspPolicy.for_scene(scene), renderer)
        episode = run_episode(policy, scene, rate_hz=100.0, duration=5.0, lift_test=True,
                              record=Recording(fps=10.0, width=400, height=300, view="front"))
        stills.append((f"after the 10 cm lift: success = {episode.grasp.success}",
                       renderer.render("hand")))
    frames, times = episode.frames, episode.frame_times
    picks = [0, len(frames) // 4, len(frames) // 2]
    images = [frames[i] for i in picks] + [image for _, image in stills[:3]]
    titles = [f"front view, t = {times[i]:.1f} s" for i in picks] + [t for t, _ in stills[:3]]
    png = _save_sheet(images, titles, "Scripted top grasp of a 4 cm ball (Panda + Inspire hand)",
                      out_dir / "sim_grasp.png")
    gif = save_clip(frames[::2], out_dir / "sim_grasp.gif", fps=5.0)
    return [png, gif]


def _grasp_rows(quick: bool) -> tuple[list[dict], dict]:
    """Randomized scripted-grasp trials of every kind: rows and summary entries."""
    from ..sim.grasp_trials import run_trial, sample_trials

    counts = QUICK_GRASP_TRIALS if quick else GRASP_TRIALS
    rows, summary, policy_times = [], {}, []
    for kind, n in counts.items():
        results = []
        for setup in sample_trials(n, kind, random_state=0):
            result, episode, _ = run_trial(setup)
            results.append(result)
            policy_times.append(episode.policy_time[np.isfinite(episode.policy_time)])
        rate = sum(r.success for r in results) / n
        failed = [f"r={r.setup.balls[0].radius * 100:.1f} cm at "
                  f"{np.round(r.setup.balls[0].centre[:2], 2).tolist()}: "
                  f"enclosed={r.outcome.enclosed}, fingers={len(r.outcome.fingers)}, "
                  f"slip={r.outcome.hand_rise - r.outcome.object_rise:.3f} m"
                  for r in results if not r.success]
        margins = [r.outcome.enclosure_margin for r in results]
        rows.append({"measure": f"scripted_grasp_{kind}", "value": rate, "unit": "fraction",
                     "trials": n, "min_enclosure_margin_mm": float(np.min(margins)) * 1e3,
                     "what": f"{kind} trials, seed 0; failures: {'; '.join(failed) or 'none'}"})
        key = "scripted_grasp_success_rate" if kind == "plain" else f"scripted_grasp_{kind}_rate"
        summary[key] = rate
        summary["scripted_grasp_trials" if kind == "plain" else f"scripted_grasp_{kind}_trials"] = n
    policy_us = float(np.median(np.concatenate(policy_times)) * 1e6)
    rows.append({"measure": "scripted_grasp_policy_step", "value": policy_us, "unit": "us",
                 "what": "median policy.step time over all scripted-grasp trials"})
    summary["policy_step_us"] = policy_us
    summary["grasp_target_met"] = summary["scripted_grasp_success_rate"] >= TARGET_GRASP_SUCCESS
    return rows, summary


def run(json_path, plots_dir=None, quick: bool = False) -> dict:
    """Run the bench, write the JSON report to ``json_path`` and PNGs to ``plots_dir``;
    returns the report (as written, see :func:`graspds.bench.report.write_report`).

    ``quick`` shortens every measurement and runs a handful of grasp trials (for tests);
    the numbers are then rougher.
    """
    from ..sim import build_scene, save_png  # sets MUJOCO_GL before MuJoCo loads
    from ..sim.collision import PlannerRobot
    from ..sim.episode import run_episode
    from ..sim.kinematics import Kinematics, ik_iteration
    from ..sim.policies import HoldPolicy
    from ..sim.render import SceneRenderer

    import mujoco

    rows = []
    load_s = median_seconds(lambda: build_scene("panda", "inspire"), repeats=1 if quick else 3)
    rows.append({"measure": "model_load", "value": load_s, "unit": "s",
                 "what": "compose + compile Panda + Inspire + table"})

    scene = _demo_scene()
    m, d = scene.model, scene.data
    scene.reset()
    step_us = per_call_us(lambda: mujoco.mj_step(m, d), calls=200 if quick else 2000,
                          rounds=3 if quick else 7)
    rows.append({"measure": "mj_step", "value": step_us, "unit": "us",
                 "what": "one physics step (1 ms), arm + hand + ball on the table"})
    forward_us = per_call_us(lambda: mujoco.mj_forward(m, d), calls=200 if quick else 2000,
                             rounds=3 if quick else 7)
    rows.append({"measure": "mj_forward", "value": forward_us, "unit": "us",
                 "what": "one mj_forward (kinematics + collision + dynamics, no integration): "
                         "the in-run reference of a collision check"})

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

    grasp_rows, grasp_summary = _grasp_rows(quick)
    rows += grasp_rows

    if plots_dir is not None:
        plots = Path(plots_dir)
        scene.reset()
        with SceneRenderer(scene, 640, 480) as renderer:
            for view in ("front", "side", "hand"):
                save_png(renderer.render(view), plots / f"sim_scene_{view}.png")
        if not quick:
            render_demo_episode(plots)

    summary = {
        "model_load_s": load_s,
        "mj_step_us": step_us,
        "mj_forward_us": forward_us,
        "ik_iteration_us": ik_us,
        "ik_iteration_us_vs_mj_step": ik_us / step_us,
        "collision_checks_per_s": checks_per_s,
        "collision_check_us_vs_mj_forward": 1e6 / checks_per_s / forward_us,
        "collision_checks_free_per_s": checks_free_per_s,
        "realtime_factor_1khz": rtf,
        **grasp_summary,
        "policy_step_us_vs_mj_step": grasp_summary["policy_step_us"] / step_us,
        "scripted_grasp_success": grasp_summary["scripted_grasp_success_rate"] == 1.0,
        "target_collision_checks_per_s": TARGET_CHECKS_PER_S,
        "target_realtime_factor_1khz": TARGET_REALTIME_FACTOR,
        "target_grasp_success_rate": TARGET_GRASP_SUCCESS,
        "collision_target_met": checks_per_s >= TARGET_CHECKS_PER_S,
        "realtime_target_met": rtf >= TARGET_REALTIME_FACTOR,
        "quick": quick,
    }
    return write_report("sim", rows, summary, json_path)
