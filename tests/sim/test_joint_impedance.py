"""Tests for graspds.sim.joint_impedance: Eqs. 15-16 and compliance under a push."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim.joint_impedance import (PAPER_DAMPING, PAPER_STIFFNESS,
                                         VariableImpedanceController, compliance_gain)


def test_the_paper_gains():
    assert PAPER_STIFFNESS == (1500, 1500, 1500, 1500, 170, 100, 50)
    assert PAPER_DAMPING == (60, 60, 60, 60, 25, 20, 10)


def test_compliance_gain_limits_and_midpoint():
    beta, gmin, delta = 1.0, 5.0, 3.0
    assert compliance_gain(np.zeros(7), beta, gmin, delta) == pytest.approx(
        0.5 * (1 - np.tanh(3.0)))
    assert compliance_gain(np.full(7, 1e4), beta, gmin, delta) == pytest.approx(1.0)
    tau = np.zeros(7)
    tau[2] = -beta * gmin * delta  # the largest |component| counts, whatever its sign
    assert compliance_gain(tau, beta, gmin, delta) == pytest.approx(0.5)
    values = [compliance_gain(np.full(7, x), beta, gmin, delta) for x in np.linspace(0, 40, 9)]
    assert np.all(np.diff(values) > 0)


def _push_response(tps, gamma_min):
    from graspds.sim.tool_path_trial import TrialRunner

    scene = tps.scene
    scene.reset()
    ctrl = VariableImpedanceController(scene, gamma_min=gamma_min)
    runner = TrialRunner(tps, controller=ctrl)
    p0 = tps.ee_pose()[0]
    zero = lambda r, R, t: (np.zeros(3), np.zeros(3))  # noqa: E731
    dev, gamma = [], []
    for k in range(1000):  # 2 s at 500 Hz; 40 N sideways from 0.5 s to 0.8 s
        t = k * runner.period
        runner.step(zero, t, True, np.array([0.0, 40.0, 0.0]) if 0.5 <= t < 0.8 else None)
        dev.append(np.linalg.norm(tps.ee_pose()[0] - p0))
        gamma.append(ctrl.gamma)
    return np.array(dev), np.array(gamma)


@pytest.mark.sim
def test_the_arm_holds_under_gravity_yields_to_a_push_and_recovers():
    from graspds.sim.tool_path_scene import ToolPathScene

    tps = ToolPathScene()
    dev, gamma = _push_response(tps, gamma_min=5.0)
    assert dev[:250].max() < 1e-4  # gravity compensated: holds still before the push
    assert gamma.max() > 0.5  # the push made the arm compliant ...
    stiff_dev, stiff_gamma = _push_response(tps, gamma_min=1e6)
    assert stiff_gamma.max() < 0.01
    assert dev.max() > 2.0 * stiff_dev.max()  # ... so it yields more than a stiff arm
    assert dev[-1] < 1e-3  # and returns to its target once the push is over


def test_bad_gains_are_refused():
    from types import SimpleNamespace

    scene = SimpleNamespace(arm_dof=np.arange(7))
    with pytest.raises(ParameterError, match="7 entries"):
        VariableImpedanceController(scene, stiffness=(1.0, 2.0))
    with pytest.raises(ParameterError, match="gamma_min"):
        VariableImpedanceController(scene, gamma_min=0.0)
