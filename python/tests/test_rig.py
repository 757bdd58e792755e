"""visuomotor.Rig: the rig step by step."""

from __future__ import annotations

import numpy as np
import pytest

import visuomotor
from conftest import kinematic_fig7

#: Joints (rad) whose path from the rest pose enters the table (the upper arm swung over to
#: the front and down), checked by the test below.
DOWN = np.radians([105.0, 194.0, -47.0])


@pytest.fixture
def rig(tmp_path):
    return visuomotor.Rig(kinematic_fig7(tmp_path, 10), seed=3)


def test_set_target_and_moves_see_the_lamp(rig):
    u = rig.set_target()
    assert u.shape == (4,) and u.dtype == np.float64 and np.all(np.isfinite(u))
    t = rig.truth()
    assert t["target"].shape == (3,) and t["error_mm"] > 0
    v, q = rig.move(np.radians([10.0, 30.0, -150.0]))
    assert q.shape == (3,)
    np.testing.assert_allclose(q, np.radians([10.0, 30.0, -150.0]), atol=1e-9)
    assert v is None or v.shape == (4,)
    np.testing.assert_allclose(rig.joints(), q)
    rig.rest()
    np.testing.assert_allclose(rig.joints(), np.radians([0.0, 40.0, -170.0]), atol=1e-9)


def test_a_refused_motion_names_link_zone_and_moves_nothing(rig):
    before = rig.joints()
    lamp = rig.truth()["lamp"]
    with pytest.raises(visuomotor.MotionRefused) as e:
        rig.move(DOWN)
    assert e.value.zone == "table" and e.value.link is not None
    assert 0.0 <= e.value.at_fraction <= 1.0
    assert e.value.zone in str(e.value)
    np.testing.assert_array_equal(rig.joints(), before)
    np.testing.assert_array_equal(rig.truth()["lamp"], lamp)


def test_a_command_outside_the_limits_is_refused_without_a_zone(rig):
    with pytest.raises(visuomotor.MotionRefused) as e:
        rig.move([10.0, 0.0, 0.0])
    assert e.value.zone is None


@pytest.mark.parametrize(
    "bad, what", [([0.0, 0.1], "shape"), ([0.0, float("nan"), 0.0], "finite"), ("x", "array")]
)
def test_bad_theta_raises_value_error_naming_it(rig, bad, what):
    with pytest.raises(ValueError, match=f"theta: .*{what}"):
        rig.move(bad)


def test_images_are_two_uint8_frames_and_change_no_observation(tmp_path):
    scn = kinematic_fig7(tmp_path, 10)
    a, b = visuomotor.Rig(scn, seed=1), visuomotor.Rig(scn, seed=1)
    (w0, h0), (w1, h1) = a.image_sizes()
    i0, i1 = a.images()
    assert i0.dtype == np.uint8 and i0.shape == (h0, w0) and i1.shape == (h1, w1)
    assert i0.max() > i0.min()
    np.testing.assert_array_equal(a.set_target(), b.set_target())


def test_apply_events_makes_the_segment_change_once_at_its_step(tmp_path):
    scn = kinematic_fig7(tmp_path, 10)
    rig = visuomotor.Rig(scn)
    assert rig.apply_events(3000, step=2999) == []
    assert rig.apply_events(3001, step=3000) == ["segment Tool +100 mm"]
    assert rig.apply_events(3002, step=3001) == []


def test_target_not_seen_is_its_own_exception():
    assert issubclass(visuomotor.TargetNotSeen, visuomotor.VisuomotorError)
