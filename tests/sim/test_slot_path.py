"""Tests for graspds.sim.slot_path: arc length, chord heading, projection, offsets."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim.slot_path import SlotPath, curved_channel_path


def test_curved_channel_length_is_straight_plus_arc_plus_straight():
    path = SlotPath(curved_channel_path(0.1, 0.25, np.deg2rad(50), 0.06, step=0.001))
    assert path.length == pytest.approx(0.1 + 0.25 * np.deg2rad(50) + 0.06, abs=1e-4)
    end_tangent = path.tangent(path.length)
    assert end_tangent == pytest.approx([np.sin(np.deg2rad(50)), np.cos(np.deg2rad(50))],
                                        abs=1e-3)


def test_chord_heading_is_the_tangent_on_straight_parts_and_the_chord_on_the_arc():
    path = SlotPath(curved_channel_path(0.1, 0.25, np.deg2rad(50), 0.2, step=0.001))
    assert path.chord_heading(0.05, 0.1) == pytest.approx(np.pi / 2, abs=1e-6)
    assert path.chord_heading(-0.3, 0.1) == pytest.approx(np.pi / 2, abs=1e-6)
    s = path.length - 0.01  # well past the arc: tool on the exit straight
    assert path.chord_heading(s, 0.1) == pytest.approx(np.pi / 2 - np.deg2rad(50), abs=1e-4)
    mid = 0.1 + 0.25 * np.deg2rad(25)
    heading = path.chord_heading(mid, 0.1)
    front, direction = path.point(mid), np.array([np.cos(heading), np.sin(heading)])
    back_s, lateral = path.project(front - 0.1 * direction)
    assert lateral < 2e-4  # the tool's back end lies on the path ...
    assert mid - back_s == pytest.approx(0.1, abs=1e-3)  # ... a chord of ~0.1 m behind
    assert path.chord_heading(mid, 0.1) == pytest.approx(path._chord_heading_exact(mid, 0.1),
                                                         abs=1e-4)


def test_project_and_offset():
    path = SlotPath([(0.0, 0.0), (0.0, 1.0)])
    assert path.project(np.array([0.02, 0.4])) == pytest.approx((0.4, 0.02))
    left = path.offset(0.05, 0.1)
    assert left[:, 0] == pytest.approx(np.full(len(left), -0.05))
    assert len(left) == 11


def test_bad_vertices_are_refused():
    with pytest.raises(ParameterError, match="repeated vertex"):
        SlotPath([(0, 0), (0, 0), (1, 0)])
    with pytest.raises(ParameterError, match="n >= 2"):
        SlotPath([(0, 0)])
    with pytest.raises(ParameterError, match="turn"):
        curved_channel_path(turn=0.0)
