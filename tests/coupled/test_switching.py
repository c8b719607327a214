import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspds.coupled import CDS, CDSSet, ImplicitCouplingDS
from graspds.data import ReachGraspDemoSet
from graspds.errors import NotFittedError, ParameterError


@pytest.fixture(scope="module")
def two_grasps(demos3d, small_seds):
    """A 'power' CDS and a 'pinch' CDS with another posture and grasp orientation."""
    shifted = ReachGraspDemoSet(demos3d.demos, demos3d.grasp_posture,
                                grasp_quat=Rotation.from_euler("z", 90, degrees=True).as_quat()[[3, 0, 1, 2]])
    power = CDS(2, 2, 2, n_components_orientation=1, seds_options=small_seds, random_state=0).fit(demos3d)
    pinch = CDS(2, 2, 2, n_components_orientation=1, seds_options=small_seds, random_state=1).fit(shifted)
    pinch.grasp_posture_ = pinch.grasp_posture_ - 0.2
    return CDSSet({"power": power, "pinch": pinch})


def test_mapping_interface(two_grasps):
    assert len(two_grasps) == 2 and set(two_grasps) == {"power", "pinch"}
    assert "power" in two_grasps and "bottle" not in two_grasps
    assert two_grasps.get("bottle") is None
    assert "CDS" in repr(two_grasps)


def test_step_by_key_switches_on_the_next_step(two_grasps):
    s = np.array([0.2, 0.05, 0.0, 0.1, 0.0, 0.0, -0.3, -0.3, -0.2, -0.3, -0.2, -0.3])
    np.testing.assert_array_equal(two_grasps.step("power", s, 0.01), two_grasps["power"].step(s, 0.01))
    rate_pinch = two_grasps.step("pinch", s, 0.01)
    np.testing.assert_array_equal(rate_pinch, two_grasps["pinch"].step(s, 0.01))
    assert not np.allclose(rate_pinch, two_grasps.step("power", s, 0.01))


def test_unknown_keys(two_grasps):
    with pytest.raises(ParameterError, match="no model for key 'bottle'.*power"):
        two_grasps.step("bottle", np.zeros(12), 0.01)
    with pytest.raises(KeyError):
        two_grasps["bottle"]
    with pytest.raises(ParameterError):
        del two_grasps["bottle"]
    with pytest.raises(ParameterError):
        two_grasps.switch_state(np.zeros(12), "power", "bottle")


def test_switch_state_keeps_the_absolute_fingers_and_orientation(two_grasps):
    a, b = two_grasps["power"], two_grasps["pinch"]
    s = np.array([0.2, 0.05, 0.0, 0.1, -0.2, 0.3, -0.3, -0.3, -0.2, -0.3, -0.2, -0.3])
    t = two_grasps.switch_state(s, "power", "pinch")
    np.testing.assert_array_equal(t[:3], s[:3])
    np.testing.assert_allclose(t[6:] + b.grasp_posture_, s[6:] + a.grasp_posture_)

    def hand_rotation(model, state):
        w, x, y, z = model.grasp_quat_
        return Rotation.from_quat([x, y, z, w]) * Rotation.from_rotvec(state[3:6])

    np.testing.assert_allclose(hand_rotation(b, t).as_matrix(), hand_rotation(a, s).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(two_grasps.switch_state(t, "pinch", "power"), s, atol=1e-12)
    with pytest.raises(ParameterError, match="shape"):
        two_grasps.switch_state(np.zeros(9), "power", "pinch")


def test_mixed_models_and_rejections(two_grasps, demos3d, small_seds):
    no_orientation = CDS(2, 2, 2, orientation=False, seds_options=small_seds, random_state=0).fit(demos3d)
    implicit = ImplicitCouplingDS(2, orientation=False, seds_options=small_seds, random_state=0).fit(demos3d)
    models = CDSSet({"a": two_grasps["power"], "b": no_orientation, "c": implicit})
    s = np.array([0.2, 0.05, 0.0, 0.1, -0.2, 0.3, -0.3, -0.3, -0.2, -0.3, -0.2, -0.3])
    t = models.switch_state(s, "a", "b")
    np.testing.assert_allclose(t, np.r_[s[:3], s[6:]])
    np.testing.assert_allclose(models.switch_state(t, "b", "a")[3:6], 0.0, atol=1e-15)
    np.testing.assert_array_equal(models.step("c", t, 0.01), implicit.step(t, 0.01))
    with pytest.raises(ParameterError, match="lacks"):
        models["d"] = object()
    with pytest.raises(NotFittedError):
        models["e"] = CDS()
    del models["c"]
    assert list(models) == ["a", "b"]
