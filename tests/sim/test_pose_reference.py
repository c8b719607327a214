"""Tests for graspds.sim.pose_reference: timings, segments, tracking twist."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.geometry import exp_so3, log_so3
from graspds.sim.pose_reference import PoseReference, cruise, line_segment, minimum_jerk


def test_minimum_jerk_and_cruise_start_and_end_at_rest():
    for timing in (minimum_jerk, cruise(0.2)):
        assert timing(0.0) == 0.0 and timing(1.0) == pytest.approx(1.0)
        eps = 1e-4
        assert (timing(eps) - timing(0.0)) / eps < 1e-2
        assert (timing(1.0) - timing(1.0 - eps)) / eps < 1e-2
    c = cruise(0.2)
    u = np.array([c(x) for x in np.linspace(0, 1, 501)])
    assert np.all(np.diff(u) >= 0)
    speeds = np.diff([c(x) for x in (0.4, 0.5, 0.6)]) / 0.1
    assert speeds == pytest.approx([1 / 0.8, 1 / 0.8])  # constant cruise speed


def test_reference_twist_matches_the_motion_and_feedback_closes_the_error():
    R0, R1 = np.eye(3), exp_so3(np.array([0.0, 0.0, 0.6]))
    ref = PoseReference([(line_segment((np.zeros(3), R0), (np.array([0.2, 0, 0]), R1)), 2.0,
                          "move")], gains=(4.0, 3.0))
    v, w = ref.twist(1.0)
    assert v[0] == pytest.approx(0.2 * 1.875 / 2.0, rel=1e-4)  # min-jerk peak speed
    assert w[2] == pytest.approx(0.6 * 1.875 / 2.0, rel=1e-4)
    p, R = ref.pose(1.0)
    v_fb, w_fb = ref.desired_twist(p + np.array([0, 0.01, 0]), R, 1.0)
    assert v_fb - v == pytest.approx([0, -0.04, 0])
    assert w_fb == pytest.approx(w)
    assert log_so3(ref.pose(5.0)[1] @ R1.T) == pytest.approx(np.zeros(3), abs=1e-12)
    assert ref.label_at(0.5) == "move"


def test_bad_segments_are_refused():
    with pytest.raises(ParameterError, match="at least one"):
        PoseReference([])
    with pytest.raises(ParameterError, match="durations"):
        PoseReference([(line_segment((np.zeros(3), np.eye(3)), (np.ones(3), np.eye(3))), 0.0,
                        "x")])
    with pytest.raises(ParameterError, match="ramp"):
        cruise(0.7)
