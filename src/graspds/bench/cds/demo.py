"""The CDS part of ``graspds demo``: one perturbed reach-and-grasp in simulation.

A top power grasp of a ball is learned by a :class:`graspds.coupled.CDS` from
synthetic human-like demonstrations placed in the Panda's workspace (the robot bench's
models, :mod:`.models`, quick size). The Panda + Inspire hand then reaches for
one of two balls side by side; at ``SWITCH_TIME`` the target switches to the other ball
(the thesis' two-ball experiment, Sec. 2.5.3). The fingers reopen for the new hand-ball
distance and close again in step with the hand, to each ball's own final posture
(:func:`.models.ball_posture`); the grasp is judged by the 10 cm lift test.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SWITCH_TIME = 3.8  # s: the fingers are closing on the first ball by then
POLICY_TIME = 9.5  # s before the lift test: the quick-fit model approaches slowly


def render_cds_demo_episode(out_dir: Path, seed: int = 0) -> tuple[list[Path], bool]:
    """Fit the CDS, run the switched grasp with a recording and write
    ``cds_switch.png`` (four frames above the finger and distance traces) and
    ``cds_switch.gif`` into ``out_dir``.

    Returns the written paths and whether the grasp succeeded.
    """
    from ...sim import build_scene, save_clip  # sets MUJOCO_GL first
    from ...sim.coupled_policy import CoupledPolicy, sphere_hold_points
    from ...sim.episode import Recording, run_episode
    from ...sim.objects import Sphere
    from ...sim.perturbations import SwapTarget
    from .demos import FRAME, HAND, POWER_TOP
    from .models import PRESS, grasp_demos, make_cds, side_by_side_pair
    from .trials import MIN_SPEED, MIN_SPEED_RADIUS, RATE_HZ, SUBSTEPS, ball_postures

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cds = make_cds(seed).fit(grasp_demos(POWER_TOP, quick=True, seed=seed))
    first, second = side_by_side_pair(np.random.default_rng(seed))
    balls = {"ball": first, "ball2": second}
    scene = build_scene("panda", "inspire", grasp_type="power", target="ball",
                        objects=[Sphere(n, position=b.centre, radius=b.radius) for n, b in balls.items()])
    hold = sphere_hold_points(HAND, {n: b.radius for n, b in balls.items()}, PRESS)
    policy = CoupledPolicy(cds, hold, FRAME, grasp_postures=ball_postures(balls),
                           substeps=SUBSTEPS, min_speed=MIN_SPEED,
                           min_speed_radius=MIN_SPEED_RADIUS, record=True)
    episode = run_episode(policy, scene, rate_hz=RATE_HZ, duration=POLICY_TIME,
                          perturbations=[SwapTarget(SWITCH_TIME, "ball2")], lift_test=True,
                          record=Recording(fps=10.0, width=400, height=300, view="front"))
    trace = policy.trace()
    frames, times = episode.frames, np.asarray(episode.frame_times)
    success = bool(episode.grasp.success)

    fig = plt.figure(figsize=(13, 7.5), dpi=90)
    picks = [0, int(np.searchsorted(times, SWITCH_TIME)), int(np.searchsorted(times, SWITCH_TIME + 0.8)),
             len(frames) - 1]
    for j, i in enumerate(picks):
        ax = fig.add_subplot(2, 4, j + 1)
        ax.imshow(frames[i])
        ax.set_title(f"t = {times[i]:.1f} s" + ("  (target switched)" if j == 1 else ""), fontsize=10)
        ax.axis("off")
    ax = fig.add_subplot(2, 2, 3)
    ax.plot(trace.time, trace.fingers.mean(axis=1), lw=2, label="mean finger curl")
    ax.plot(trace.time, trace.fingers[:, 1], lw=1.2, label="index proximal")
    ax.axvline(SWITCH_TIME, color="tab:red", lw=1.2, label="target switch")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("curl [0 open, 1 closed]")
    ax.set_title("fingers reopen after the switch, then close with the hand")
    ax.legend(fontsize=8)
    ax = fig.add_subplot(2, 2, 4)
    ax.plot(trace.time, np.linalg.norm(trace.x, axis=1), color="tab:purple", lw=2)
    ax.axvline(SWITCH_TIME, color="tab:red", lw=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("hand distance to the current target's grasp point [m]")
    ax.set_title(f"CDS two-ball switch: grasp {'succeeded' if success else 'FAILED'} (10 cm lift)")
    fig.tight_layout()
    png = out_dir / "cds_switch.png"
    fig.savefig(png)
    plt.close(fig)
    gif = save_clip(frames, out_dir / "cds_switch.gif", fps=10.0)
    return [png, gif], success
