"""Export from the README's layout: config.yml in a package of the user's, its description_file
relative to it, the dataset in a folder elsewhere; and what a failed export does."""
import json
import os
import shutil

import pytest

from atom_rviz_calibration.cli import calibrate as calibrate_cli
from atom_rviz_calibration.config import load_config
from atom_rviz_calibration.dataset import DatasetStore, load_dataset, save_dataset
from atom_rviz_calibration.demo.config import CONFIG_FILE, NOMINAL_URDF
from atom_rviz_calibration.demo.maker import make_dataset
from atom_rviz_calibration.geometry import Robot


@pytest.fixture
def layout(tmp_path, monkeypatch):
    """my_robot_calibration/{calibration/config.yml, urdf/robot.urdf} with description_file
    '../urdf/robot.urdf'; the dataset in calib/session1 as collect_data's store writes it."""
    pkg = tmp_path / "ws" / "src" / "my_robot_calibration"
    (pkg / "calibration").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    shutil.copy(NOMINAL_URDF, pkg / "urdf" / "robot.urdf")
    with open(CONFIG_FILE, encoding="utf-8") as f:
        text = f.read()
    text = text.replace('"package://atom_rviz_calibration/demo/urdf/demo_robot.urdf"', '"../urdf/robot.urdf"')
    assert '"../urdf/robot.urdf"' in text
    (pkg / "calibration" / "config.yml").write_text(text)
    cfg = load_config(str(pkg / "calibration" / "config.yml"))
    demo = tmp_path / "demo"
    make_dataset(str(demo), 8, seed=3, labels="perfect")
    d = load_dataset(str(demo / "dataset.json"))
    session = tmp_path / "calib" / "session1"
    store = DatasetStore(str(session), cfg.data, d["sensors"], d["patterns"])  # what collect_data does
    d["calibration_config"] = store.dataset["calibration_config"]
    for f in os.listdir(demo):
        if f.endswith((".pcd", ".png")):  # the side files (clouds, depth images)
            shutil.copy(demo / f, session / f)
    save_dataset(d, str(session / "dataset.json"))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # neither the package nor the dataset folder
    return {"pkg": pkg, "session": session, "out": tmp_path / "out", "urdf": pkg / "urdf" / "robot.urdf"}


def test_the_dataset_keeps_the_resolved_description_path(layout):
    cc = load_dataset(str(layout["session"] / "dataset.json"))["calibration_config"]
    assert cc["description_file"] == "../urdf/robot.urdf"
    assert cc["description_path"] == str(layout["urdf"])


def test_export_edits_the_description_the_config_names(layout):
    out = layout["out"]
    code = calibrate_cli.main(["-json", str(layout["session"] / "dataset.json"), "-ox", str(out / "robot.urdf"),
                               "-oj", str(out / "ds" / "dataset.json"), "-rf", str(out / "results.json")])
    res = json.loads((out / "results.json").read_text())
    assert code == 0 and res["status"] == "converged", res["message"]
    assert res["outputs"]["urdf_written_as"] == "edited" and res["outputs"]["errors"] == {}
    new, old = Robot.from_file(str(out / "robot.urdf")), Robot.from_file(str(layout["urdf"]))
    moved = [j for j in new.joints.values() if (abs(j.origin - old.joints[j.name].origin) > 1e-6).any()]
    atomic = {(s["transform"]["parent"], s["transform"]["child"]) for s in res["sensors"].values()}
    joints = {(j["parent"], j["child"]) for j in res["joints"].values() if any(p != "position_bias" for p in j["params"])}
    assert joints == {("forearm_link", "wrist_link")}  # the demo config calibrates the wrist joint's origin
    assert moved and {(j.parent, j.child) for j in moved} <= atomic | joints


def test_a_failed_export_fails_the_run_and_still_writes_the_dataset(layout):
    """A dataset without the resolved path and a description_file relative to a config folder
    that is not recorded: -ox cannot find it. The status is failed with the reason; -oj and -rf
    are written all the same."""
    path = layout["session"] / "dataset.json"
    d = load_dataset(str(path))
    del d["calibration_config"]["description_path"]
    save_dataset(d, str(path))
    out = layout["out"]  # (the joints' type and axis come from the description too: calibrate none)
    code = calibrate_cli.main(["-json", str(path), "-ox", str(out / "robot.urdf"), "-oj", str(out / "ds" / "dataset.json"),
                               "-rf", str(out / "results.json"), "-jsf", "none"])
    res = json.loads((out / "results.json").read_text())
    assert code == 1 == res["exit_code"] and res["status"] == "failed" == res["verdict"]
    assert "export failed: -ox: calibration_config.description_file ('../urdf/robot.urdf')" in res["message"]
    assert str(layout["session"].parent / "urdf" / "robot.urdf") in res["outputs"]["errors"]["urdf"]  # what was tried
    assert res["outputs"]["urdf"] is None and not (out / "robot.urdf").exists()
    assert res["outputs"]["json"] == str(out / "ds" / "dataset.json")
    assert load_dataset(res["outputs"]["json"])["collections"]
    assert res["sensors"]  # the estimate is still reported
    for c in d["collections"].values():  # joint records as a writer without the description leaves them
        c["joints"] = {n: {"position": r["position"]} for n, r in c["joints"].items()}
    save_dataset(d, str(path))
    code = calibrate_cli.main(["-json", str(path), "-rf", str(out / "results.json")])
    res = json.loads((out / "results.json").read_text())
    assert code == 2 and "calibration_config.joints.shoulder_lift_joint: the joint's type and axis are not in the " \
                         "dataset, and the robot description cannot be read" in res["message"]
