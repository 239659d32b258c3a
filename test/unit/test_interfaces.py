"""The generated services must be wire-compatible with ATOM's atom_msgs (same MD5 sums).

ATOM's definition texts are copied below (field names, types and order are what count); the MD5
of each is computed with genmsg, exactly as catkin does, and compared with the class generated
from this package's srv/ files.
"""
import os

import pytest

genmsg = pytest.importorskip("genmsg")
from genmsg import msg_loader  # noqa: E402

ATOM_SRVS = {
    "GetSensorInteractiveMarker": "---\nbool visible\nfloat32 scale\n",
    "SetSensorInteractiveMarker": "bool visible\nfloat32 scale\n---\nbool success\nstring message\n",
    "SaveCollection": "---\nbool success\nstring message\n",
    "DeleteCollection": "string collection_name\n---\nbool success\nstring message\n",
    "GetDataset": "---\nbool success\nstring dataset_json\n",
}
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def md5_of(text, name, package):
    ctx = msg_loader.MsgContext.create_default()
    spec = msg_loader.load_srv_from_string(ctx, text, f"{package}/{name}")
    msg_loader.load_depends(ctx, spec, {})
    return genmsg.compute_md5(ctx, spec)


@pytest.mark.parametrize("name", sorted(ATOM_SRVS))
def test_srv_files_match_atom_definitions(name):
    with open(os.path.join(ROOT, "srv", f"{name}.srv")) as f:
        ours = f.read()
    assert md5_of(ours, name, "atom_rviz_calibration") == md5_of(ATOM_SRVS[name], name, "atom_msgs")


@pytest.mark.parametrize("name", sorted(ATOM_SRVS))
def test_generated_classes_have_atom_md5(name):
    srv = pytest.importorskip("atom_rviz_calibration.srv", reason="workspace not built (run tools/setup.sh)")
    cls = getattr(srv, name)
    assert cls._md5sum == md5_of(ATOM_SRVS[name], name, "atom_msgs")
    assert cls._request_class._md5sum and cls._response_class._md5sum


def test_progress_message_fields():
    msg = pytest.importorskip("atom_rviz_calibration.msg", reason="workspace not built (run tools/setup.sh)")
    m = msg.OptimizationProgress()
    assert m.__slots__ == ["header", "iteration", "total_error", "sensor_names", "sensor_rms",
                           "sensor_units", "elapsed", "status", "message"]
