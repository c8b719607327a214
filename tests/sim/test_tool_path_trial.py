"""Trials of the bolt-channel task (graspds.sim.tool_path_trial) with the scripted
demonstrator's motion as the policy: the correct execution passes, a wrong heading jams,
a trial can start from the grasp, and a push before the channel is recovered from."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim.perturbations import PushEndEffector
from graspds.sim.tool_path_monitor import JamThresholds
from graspds.sim.tool_path_scene import ToolPathScene
from graspds.sim.tool_path_teaching import ScriptedToolPathPolicy
from graspds.sim.tool_path_trial import run_tool_path_trial

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def tps():
    return ToolPathScene()


@pytest.mark.slow
def test_correct_heading_passes_and_a_wrong_heading_jams(tps):
    ok = run_tool_path_trial(tps, ScriptedToolPathPolicy(tps), initial_pose=tps.via_pose())
    assert ok.success and ok.reason == "success"
    assert ok.max_contact_force < JamThresholds().contact_force
    exit_tip = tps.tip_at(tps.path.length)
    assert np.linalg.norm(ok.tip_position[-1] - exit_tip) < 0.015
    assert ok.policy_active.sum() > 0 and ok.time.shape[0] == ok.ee_position.shape[0]
    for sign in (1.0, -1.0):
        bad = run_tool_path_trial(tps, ScriptedToolPathPolicy(
            tps, kind="wrong_heading", error=sign * np.deg2rad(25.0)),
            initial_pose=tps.via_pose())
        assert not bad.success and bad.reason.startswith("jam")
        s, _ = tps.tip_progress()
        assert s < 0.1  # jammed at the entry, not further down the channel


@pytest.mark.slow
def test_a_trial_from_the_grasp_picks_the_tool_up_and_completes(tps):
    res = run_tool_path_trial(tps, ScriptedToolPathPolicy(tps), start="grasp", max_time=25)
    assert res.reason == "success"
    assert res.handover_time > 3.0  # approach, descend, close, lift before the policy
    assert not res.policy_active[: int(res.handover_time * 100) - 5].any()


def test_a_push_before_the_channel_makes_the_arm_compliant_and_the_run_still_succeeds(tps):
    push = PushEndEffector(time=0.3, impulse=(0.0, 12.0, 0.0), duration=0.3)
    res = run_tool_path_trial(tps, ScriptedToolPathPolicy(tps), initial_pose=tps.via_pose(),
                              push=push)
    assert res.gamma.max() > 0.5 and res.success


def test_bad_trial_arguments_are_refused(tps):
    policy = ScriptedToolPathPolicy(tps)
    with pytest.raises(ParameterError, match="start"):
        run_tool_path_trial(tps, policy, start="teleport")
    with pytest.raises(ParameterError, match="impulse"):
        run_tool_path_trial(tps, policy, push=PushEndEffector(time=1.0,
                                                              displacement=(0, 0.1, 0)))
    with pytest.raises(ParameterError, match="grasp_pose"):
        run_tool_path_trial(tps, object(), start="grasp")
    with pytest.raises(ParameterError, match="not both"):
        run_tool_path_trial(tps, policy, initial_q=tps.scene.home,
                            initial_pose=tps.via_pose())
