"""The constrained execution that ``graspds demo`` shows: a few demonstrations recorded in
the simulated bolt-channel scene, the constraint-aware DS fitted on them, and one trial
from its estimated via point, drawn like Fig. 6."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...constraints import ConstraintAwareDS
from ...data import load_tool_use_demos
from ...sim import ToolPathConfig, ToolPathScene, record_tool_path_demos, run_tool_path_trial
from .methods import PROPOSED, ProposedPolicy
from .plots import plot_table3, save_tool_path_figure

DEMO_SEED = 0


def render_constrained_demo(out: Path) -> tuple[list[Path], bool, dict[str, float]]:
    """Record 3 success + 1 fail demos, fit, run one trial; returns the PNGs, whether
    the tool got through the channel, and a few figures for the report."""
    out.mkdir(parents=True, exist_ok=True)
    config = ToolPathConfig()
    record_tool_path_demos(DEMO_SEED, n_success=3, n_fail=1, path=out / "demos.npz", config=config)
    demos = load_tool_use_demos(out / "demos.npz")
    model = ConstraintAwareDS(**PROPOSED, random_state=DEMO_SEED).fit(demos)
    tps = ToolPathScene(config)
    target = tps.target_pose()
    policy = ProposedPolicy(model, target)
    result = run_tool_path_trial(tps, policy, initial_pose=model.via_pose(*target), max_time=20.0)
    paths = [save_tool_path_figure(config, demos, out / "constrained_demos.png",
                                   "3 success + 1 fail demonstrations (simulated kinesthetic teaching)"),
             plot_table3(tps, {"constraint-aware DS": [result]}, model, out / "constrained_trial.png",
                         "one execution from the estimated via point")]
    facts = {"duration_s": float(result.end_time - result.handover_time),
             "max_contact_force": float(result.max_contact_force),
             "active_fraction": float(np.mean(result.policy_active)) if len(result.policy_active) else 0.0}
    return paths, bool(result.success), {**facts, "reason": result.reason}


__all__ = ["render_constrained_demo"]
