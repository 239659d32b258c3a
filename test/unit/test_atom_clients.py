"""Requests as ATOM's own RViz panel sends them: a collection named without its zero padding
("0" for "000"), and a pose whose quaternion is no rotation (roll / pitch / yaw written into
x / y / z, w = 0; all zeros when they are 0)."""
import numpy as np
import pytest

from atom_rviz_calibration.dataset.names import resolve_collection_name
from atom_rviz_calibration.errors import InitialEstimateError
from atom_rviz_calibration.estimate import poses as ie
from atom_rviz_calibration.geometry import transforms as tf

from test_initial_estimate import make


@pytest.mark.parametrize("name,keys,key", [
    ("0", ["000", "001"], "000"),
    ("12", ["000", "012"], "012"),
    (" 7 ", ["007"], "007"),
    ("001", ["000", "001"], "001"),          # an exact key is itself
    ("1000", ["999", "1000"], "1000"),
    ("0", ["0", "000"], "0"),               # exact match wins over the padded reading
])
def test_a_bare_number_names_its_one_padded_key(name, keys, key):
    assert resolve_collection_name(name, keys) == (key, None)


@pytest.mark.parametrize("name,keys,words", [
    ("0", ["000", "0000"], ["ambiguous", "'000'", "'0000'"]),
    ("5", ["000", "001"], ["'5' does not exist", "existing: 000-001"]),
    ("x1", ["001"], ["'x1' does not exist"]),
    ("", ["000"], ["no collection name"]),
    (None, ["000"], ["no collection name"]),
    ("٣", ["003"], ["does not exist"]),      # a non-ASCII digit is not a collection number
])
def test_ambiguous_or_unknown_names_are_refused_clearly(name, keys, words):
    key, why = resolve_collection_name(name, keys)
    assert key is None
    for w in words:
        assert w in why, why


def test_all_zero_quaternion_moves_the_translation_keeps_the_rotation():
    p = make()
    T0 = p.pose("cam")
    warning = p.set_pose_values("cam", [0.1, -0.2, 0.3], [0.0, 0.0, 0.0, 0.0], frame_id="")
    T = p.pose("cam")
    assert np.allclose(T[:3, 3], [0.1, -0.2, 0.3]) and np.allclose(T[:3, :3], T0[:3, :3], atol=1e-12)
    assert "is all zeros" in warning and "kept the current rotation" in warning and "'cam'" in warning


def test_atom_panels_rpy_in_xyz_with_w_zero_keeps_the_rotation():
    p = make()
    p.set_pose("cam", tf.matrix_from_rotvec_trans([0.3, 0.0, 0.0], [0.0, 0.0, 0.0]))
    R0 = p.pose("cam")[:3, :3]
    warning = p.set_pose_values("cam", [0.5, 0.0, 0.0], [0.3, 0.1, 0.0, 0.0])
    assert np.allclose(p.pose("cam")[:3, :3], R0) and np.allclose(p.pose("cam")[:3, 3], [0.5, 0, 0])
    assert "w = 0" in warning


def test_a_unit_quaternion_with_w_zero_is_a_half_turn_and_applied():
    p = make()
    assert p.set_pose_values("cam", [0, 0, 0], [1.0, 0.0, 0.0, 0.0]) is None
    assert np.allclose(p.pose("cam")[:3, :3], np.diag([1.0, -1.0, -1.0]))


def test_a_valid_pose_gives_no_warning_and_bad_ones_still_fail():
    p = make()
    assert p.set_pose_values("cam", [0.1, 0, 0], [0, 0, 0, 1]) is None
    T = p.pose("cam")
    for quat in ([0, 0, 0, 0.5], [np.nan, 0, 0, 0]):
        with pytest.raises(InitialEstimateError):
            p.set_pose_values("cam", [0.2, 0, 0], quat)
    with pytest.raises(InitialEstimateError, match="exceeds"):
        p.set_pose_values("cam", [1e9, 0, 0], [0, 0, 0, 0])  # the translation is checked all the same
    assert np.allclose(p.pose("cam"), T)
    with pytest.raises(InitialEstimateError, match="norm"):  # without the current pose there is nothing to keep
        ie.pose_from_msg_values([0, 0, 0], [0, 0, 0, 0])
