"""The trials of ``graspds bench constrained``: Table III, the perturbed trials with
unseen targets, the reversed task and the second everyday task (constants in the
package docstring)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...constraints import TargetFrameDS
from ...geometry import exp_so3
from ...metrics import acceleration_smoothness
from ...data import load_tool_use_demos
from ...sim import PlateRackConfig, ToolPathConfig, ToolPathScene, record_tool_path_demos, run_tool_path_trial
from ...sim.perturbations import PushEndEffector
from .methods import FittedMethod, ProposedPolicy, RetracePolicy, fit_methods

START_POSITION_SD = 0.02
"""Standard deviation (m, per axis) of the random initial positions around the via point."""
START_YAW_SD = float(np.deg2rad(5.0))
"""Standard deviation (rad) of the random initial heading about world z."""
TARGET_SHIFT = 0.03
"""Unseen targets: slot entry moved uniformly within +- this (m) in x and y."""
TARGET_YAW = 0.2
"""Unseen targets: slot turned uniformly within +- this (rad) about z."""
PUSH_FORCE = 10.0
"""Mid-path push (N, horizontal, random direction) held for :data:`PUSH_DURATION` s."""
PUSH_DURATION = 0.3
PUSH_WINDOW = (1.0, 2.5)
"""Push time range (s after the hand-over), uniform."""
MAX_TIME = 20.0
"""Policy time budget of a trial (s)."""


def draw_starts(rng: np.random.Generator, via: tuple[np.ndarray, np.ndarray], n: int,
                include_via: bool = True) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` initial grasp-frame poses: the via pose itself first (``include_via``), then
    random ones around it (:data:`START_POSITION_SD`, :data:`START_YAW_SD`)."""
    r_via, R_via = via
    starts = [(r_via.copy(), R_via.copy())] if include_via else []
    while len(starts) < n:
        yaw = rng.normal(0.0, START_YAW_SD)
        starts.append((r_via + rng.normal(0.0, START_POSITION_SD, 3),
                       exp_so3(np.array([0.0, 0.0, yaw])) @ R_via))
    return starts


def draw_unseen_config(rng: np.random.Generator, base: ToolPathConfig) -> ToolPathConfig:
    """A slot placement not demonstrated (:data:`TARGET_SHIFT`, :data:`TARGET_YAW`)."""
    dx, dy = rng.uniform(-TARGET_SHIFT, TARGET_SHIFT, 2)
    x, y = base.slot_position
    return replace(base, slot_position=(x + dx, y + dy),
                   slot_yaw=base.slot_yaw + rng.uniform(-TARGET_YAW, TARGET_YAW))


def draw_push(rng: np.random.Generator) -> PushEndEffector:
    """A horizontal push of :data:`PUSH_FORCE` N in a random direction (module constants)."""
    angle = rng.uniform(0.0, 2 * np.pi)
    impulse = PUSH_FORCE * PUSH_DURATION * np.array([np.cos(angle), np.sin(angle), 0.0])
    return PushEndEffector(time=float(rng.uniform(*PUSH_WINDOW)), impulse=tuple(impulse),
                           duration=PUSH_DURATION)


def trial_row(result, **labels: Any) -> dict[str, Any]:
    """One row of a trial's outcome (plain numbers and strings)."""
    smooth = (acceleration_smoothness(result.time, result.ee_position)
              if len(result.time) >= 4 else float("nan"))
    return {**labels, "success": bool(result.success), "reason": result.reason,
            "duration_s": float(result.end_time - result.handover_time),
            "smoothness": float(smooth), "max_contact_force": float(result.max_contact_force),
            "max_penetration": float(result.max_penetration),
            "realtime_factor": float(result.realtime_factor)}


def run_table3(methods: dict[str, FittedMethod], tps: ToolPathScene,
               starts: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[list[dict], dict[str, list]]:
    """Every method from every start towards the demonstrated slot's target; returns the
    rows and, per method, the results (for the figures)."""
    target = tps.target_pose()
    rows, results = [], {}
    for name, method in methods.items():
        results[name] = []
        for i, start in enumerate(starts):
            result = run_tool_path_trial(tps, method.policy(target), initial_pose=start, max_time=MAX_TIME)
            rows.append(trial_row(result, experiment="table3", method=name, trial=i))
            results[name].append(result)
    return rows, results


def run_perturbed(method: FittedMethod, base: ToolPathConfig, rng: np.random.Generator,
                  n: int) -> tuple[list[dict], list]:
    """``n`` trials, each with an unseen slot placement, a random start around the via
    point the method estimates for it, and a mid-path push."""
    rows, results = [], []
    for i in range(n):
        config = draw_unseen_config(rng, base)
        tps = ToolPathScene(config)
        target = tps.target_pose()
        via = method.model.via_pose(*target)
        start = draw_starts(rng, via, 1, include_via=False)[0]
        push = draw_push(rng)
        result = run_tool_path_trial(tps, method.policy(target), initial_pose=start, push=push,
                                     max_time=MAX_TIME)
        rows.append(trial_row(result, experiment="perturbed", method=method.name, trial=i,
                              slot_x=config.slot_position[0], slot_y=config.slot_position[1],
                              slot_yaw=config.slot_yaw, push_time=push.time))
        results.append((config, result))
    return rows, results


REVERSALS = ("eq7", "retrace")
"""Reversed-task policies: Eq. (7) as written (negated GP outputs and via point, run to
the forward via pose, :meth:`ConstraintAwareDS.step_pose` with ``reverse=True``) and the
route run backwards (:meth:`ConstraintAwareDS.retrace_step_pose`)."""


def run_reversed(method: FittedMethod, base: ToolPathConfig, n: int, rng: np.random.Generator
                 ) -> tuple[list[dict], list]:
    """The reversed task: holding the tool at the target (fin at the exit), leave along
    the path through the entry, with each policy of :data:`REVERSALS`. Trial 0 uses the
    demonstrated slot, the others unseen placements (:func:`draw_unseen_config`); every
    trial starts exactly at the target pose, since a start off it would put the fin into
    the bolts."""
    rows, results = [], []
    for i in range(n):
        config = base if i == 0 else draw_unseen_config(rng, base)
        tps = ToolPathScene(config)
        target = tps.target_pose()
        paper = method.model.model if isinstance(method.model, TargetFrameDS) else method.model
        policies = {"eq7": ProposedPolicy(paper, paper.via_pose(*target), reverse=True),
                    "retrace": RetracePolicy(method.model, target)}
        for kind, policy in policies.items():
            result = run_tool_path_trial(tps, policy, initial_pose=target, max_time=MAX_TIME, goal="entry")
            rows.append(trial_row(result, experiment="reversed", method=method.name, reversal=kind, trial=i,
                                  slot_x=config.slot_position[0], slot_y=config.slot_position[1],
                                  slot_yaw=config.slot_yaw))
            results.append((kind, config, result))
    return rows, results


SECOND_TASK_METHODS = ("proposed", "mt")
"""Methods run on the second task: the proposed method and MT, the best baseline on the
bolt channel."""
SECOND_TASK_CARRY_SPREAD = 0.05
"""Spread (m) of the demonstrator's carry in the second task's demonstrations
(:func:`graspds.sim.record_tool_path_demos`): the plate turns only about the grasped
rim, so identical carries would coincide in the relative state and make the whole carry
critical (set before any learned method ran on the task)."""


@dataclass
class SecondTask:
    """What :func:`run_second_task` measured and drew on."""

    rows: list[dict]
    results: dict[str, list]
    methods: dict[str, FittedMethod]
    scene: ToolPathScene
    record_s: float


def run_second_task(config: PlateRackConfig, demo_path, seed: int, demo_seed: int,
                    rng: np.random.Generator, n: int, n_success: int = 6, n_fail: int = 3,
                    methods: tuple[str, ...] = SECOND_TASK_METHODS) -> SecondTask:
    """The second everyday task (seed 001, Sec. III-C): record ``n_success`` +
    ``n_fail`` demonstrations of the plate rack by the same scripted teaching
    (``demo_seed``), save them to ``demo_path`` and read them back, fit ``methods``
    (fitting seed ``seed``) and run ``n`` trials each from the same starts: the proposed
    method's estimated via point, then random poses around it (:func:`draw_starts`).
    Rows have ``experiment="second_task"`` and the task's name."""
    t0 = time.perf_counter()
    record_tool_path_demos(demo_seed, n_success=n_success, n_fail=n_fail, path=demo_path, config=config,
                           carry_spread=SECOND_TASK_CARRY_SPREAD)
    record_s = time.perf_counter() - t0
    demos = load_tool_use_demos(demo_path)
    fitted = fit_methods(demos, seed, methods)
    tps = config.make_scene()
    target = tps.target_pose()
    starts = draw_starts(rng, fitted["proposed"].model.via_pose(*target), n)
    rows, results = [], {}
    for name, method in fitted.items():
        results[name] = []
        for i, start in enumerate(starts):
            result = run_tool_path_trial(tps, method.policy(target), initial_pose=start, max_time=MAX_TIME)
            rows.append(trial_row(result, experiment="second_task", task=config.name, method=name, trial=i))
            results[name].append(result)
    return SecondTask(rows, results, fitted, tps, record_s)


def success_rate(rows: Sequence[dict], **match: Any) -> tuple[int, int]:
    """(successes, trials) among the rows matching ``match``."""
    chosen = [r for r in rows if all(r.get(k) == v for k, v in match.items())]
    return sum(r["success"] for r in chosen), len(chosen)


__all__ = ["MAX_TIME", "REVERSALS", "SECOND_TASK_CARRY_SPREAD", "SECOND_TASK_METHODS", "SecondTask", "PUSH_DURATION", "PUSH_FORCE", "PUSH_WINDOW", "START_POSITION_SD", "START_YAW_SD",
           "TARGET_SHIFT", "TARGET_YAW", "draw_push", "draw_starts", "draw_unseen_config", "run_perturbed",
           "run_reversed", "run_second_task", "run_table3", "success_rate", "trial_row"]
