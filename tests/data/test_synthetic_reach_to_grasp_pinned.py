"""Pinned draws of the synthetic reach-to-grasp generator.

The values were recorded from the generator before it was split into named stages; a
seeded call must keep giving them (the refactor changed structure, not numbers).
"""

import numpy as np
import pytest

from graspds.data import synthetic_reach_to_grasp

CASES = {
    "defaults": (dict(n_demos=4, random_state=0),
                 [423, -0.19510337875239162, -0.07783409729352364, 0.0763272217755089],
                 (None, None, None, None)),
    "reset_switch_orientation_approach": (
        dict(n_demos=5, random_state=1, orientation=True, approach=(0, 0, -1),
             switch_probability=0.6, grasp_quat=(0.0, 1.0, 0.0, 0.0)),
        [437, -0.03175239469965806, -0.11433624194096481, 0.25406293438774824,
         0.004655467327501429],
        (2.7937621347108896, 3.2261786972836033, None, None, 2.1777244362579578)),
    "amplitude_switch": (
        dict(n_demos=5, random_state=2, switch_probability=1.0, switch_fingers="amplitude"),
        [419, -0.17403101329662438, -0.16212654509405144, 0.33519937206832706],
        (2.1751143344606474, 1.6944080932140053, 1.839597748096932, 2.5703085562224333,
         2.1660319850107004)),
    "reset_single_rate": (
        dict(n_demos=3, random_state=3, switch_times=(None, 2.0, 1.8), resume_rate=None,
             duration=(3.0, 3.5)),
        [535, -0.1546827851515317, -0.14788412689304398, 0.37489336344005286],
        (None, 2.0, 1.8)),
    "minimal_1d": (
        dict(n_demos=3, random_state=4, hand_dim=1, n_fingers=1, switch_probability=1.0),
        [591, 0.3231266896413923, -0.23120150397236117, 0.0959176462474977],
        (3.854351030997044, 1.7292432786671135, 3.1903861865618817)),
    "planar": (
        dict(n_demos=3, random_state=5, hand_dim=2, n_fingers=2, grasp_posture=(0.8, 0.7),
             n_subjects=2),
        [333, -0.24433013768528275, -0.0873847805406669, 0.07330918198860889],
        (None, None, None)),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_seeded_draws_are_pinned(name):
    kwargs, pinned, times = CASES[name]
    rg = synthetic_reach_to_grasp(**kwargs)
    demo = list(rg)[-1]
    k = len(demo.t) // 3
    values = [len(demo.t), demo.x[k, 0], demo.xdot[k, -1]]
    values += [demo.channels[c][2 * k, 0] for c in sorted(demo.channels)]
    assert values[0] == pinned[0]
    np.testing.assert_allclose(values[1:], pinned[1:], rtol=1e-12, atol=1e-15)
    assert len(rg.perturbation_times) == len(times)
    for got, want in zip(rg.perturbation_times, times):
        assert (got is None) == (want is None)
        if want is not None:
            assert got == pytest.approx(want, rel=1e-12)
