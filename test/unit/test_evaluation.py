"""evaluation: errors vs truth and cross-sensor reprojection, on synthetic ground truth."""
import copy

import numpy as np
import pytest

from atom_rviz_calibration.optim import evaluation
from atom_rviz_calibration.testing import make_synthetic
from atom_rviz_calibration.geometry import trans_quat_from_matrix


@pytest.fixture(scope="module")
def synth():
    return make_synthetic(8, seed=11)


def _with_atomic(ds, atomic):
    out = copy.deepcopy(ds)
    for s, T in atomic.items():
        sd = out["sensors"][s]
        key = f"{sd['calibration_parent']}-{sd['calibration_child']}"
        t, q = trans_quat_from_matrix(T)
        for col in out["collections"].values():
            col["transforms"][key].update(trans=t.tolist(), quat=q.tolist())
    return out


def test_true_transforms_give_noise_level_reprojection(synth):
    ds, clouds, truth = synth
    good = _with_atomic(ds, truth["sensors"])
    res = evaluation.evaluate_calibration(good, lambda c, s: clouds[(c, s)], truth["sensors"], test_collections=["000", "001",
                                                                                                      "002", "003"])
    assert res["train"] == ["004", "005", "006", "007"]
    for e in res["truth"].values():
        assert e["translation_mm"] < 1e-6 and e["rotation_deg"] < 1e-6
    pairs = {(p["from"], p["to"]): p for p in res["pairs"]}
    cc = pairs[("world_camera", "hand_camera")]
    assert cc["test_n"] > 100 and cc["test_rms_px"] < 1.5  # PnP noise + 0.5 px corner noise
    assert cc["test_rms_point_px"] == pytest.approx(np.sqrt(2) * cc["test_rms_px"], rel=1e-9)  # per corner, both axes
    lc = pairs[("lidar3d", "world_camera")]
    assert lc["test_n"] > 20 and lc["test_rms_px"] < 4.0   # limit points sit within a beam step of the edge
    assert lc["test_rms_point_px"] == lc["test_rms_px"]


def test_wrong_transforms_show_up(synth):
    ds, clouds, truth = synth
    nominal = evaluation.evaluate_calibration(ds, lambda c, s: clouds[(c, s)], truth["sensors"])
    good = evaluation.evaluate_calibration(_with_atomic(ds, truth["sensors"]), lambda c, s: clouds[(c, s)], truth["sensors"])
    err = nominal["truth"]["hand_camera"]
    assert 20 < err["translation_mm"] < 40  # make_synthetic's truth is 3 cm / 0.05 rad from nominal
    key = lambda r, a, b: next(p["test_rms_px"] for p in r["pairs"] if (p["from"], p["to"]) == (a, b))  # noqa: E731
    assert key(nominal, "world_camera", "hand_camera") > 5 * key(good, "world_camera", "hand_camera")
    assert key(nominal, "lidar3d", "hand_camera") > 2 * key(good, "lidar3d", "hand_camera")
