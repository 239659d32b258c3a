"""The compatibility matrix tool: every cell's requirements pin its whole numeric stack from PyPI,
venvs never see the system's site packages, and the table / JUnit output say passed, failed or
not run per cell (a cell that did not run is never a pass)."""
import os
import re
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import compat_matrix as cm  # noqa: E402


def test_every_pypi_cell_pins_numpy_scipy_and_opencv():
    for name, want, _ in cm.CELLS:
        path = os.path.join(ROOT, "tools", "matrix", name + ".txt")
        if want is None:
            assert not os.path.exists(path)
            continue
        pins = dict(re.findall(r"^([A-Za-z0-9_.-]+)==(\S+)", open(path).read(), re.M))
        assert {"numpy", "scipy", "ruamel.yaml", "pytest", "pytest-timeout", "xacro"} <= set(pins), name
        assert [p for p in pins if p.startswith("opencv-")], name


def test_the_cells_cover_what_users_run():
    pins = {name: open(os.path.join(ROOT, "tools", "matrix", name + ".txt")).read()
            for name, want, _ in cm.CELLS if want is not None}
    assert "opencv-contrib-python-headless==4.5" in pins["opencv-4.5"]
    assert "opencv-contrib-python-headless==4.2.0.34" in pins["noetic-py3.8"]
    assert re.search(r"^numpy==1\.(1[7-9]|2[0-4])\.", pins["noetic-py3.8"], re.M)  # numpy < 1.25
    assert re.search(r"opencv-python-headless==5\.", pins["opencv-5.1"])
    assert [w for n, w, _ in cm.CELLS if n == "noetic-py3.8"] == ["3.8"]


def test_venvs_are_made_without_system_site_packages():
    text = open(os.path.join(ROOT, "tools", "compat_matrix.py")).read()
    assert "system-site-packages" not in text.replace("no system site packages", "")
    env = cm._clean_env("/x/venv/bin")
    assert env["PATH"].startswith("/x/venv/bin:") and "PYTHONPATH" not in env
    assert not [k for k in env if k.startswith("ROS")]


def test_the_system_interpreter_is_found_and_a_missing_one_is_explained(monkeypatch):
    exe, version = cm.find_python("system")
    assert exe and re.match(r"3\.\d+\.\d+$", version)
    monkeypatch.setenv("PYENV_ROOT", "/nonexistent")
    monkeypatch.setattr(cm, "_python_version", lambda exe: None)
    exe, why = cm.find_python("3.8")
    assert exe is None and "no Python 3.8 interpreter" in why


def _cell(name, state, counts=None, why=""):
    return {"name": name, "state": state, "why": why, "counts": counts, "versions": {"numpy": "1.17.4"},
            "install_s": 1.0, "test_s": 2.0}


def test_table_and_junit_tell_passed_failed_and_not_run(tmp_path):
    cells = [_cell("a", "passed", {"passed": 5, "failed": 0, "skipped": 1}),
             _cell("b", "failed", {"passed": 4, "failed": 1, "skipped": 0}, "1 failed; first: t.x"),
             _cell("c", "not run", None, "no Python 3.8 interpreter")]
    text = cm.table(cells)
    assert re.search(r"^a .* passed +5 +0 +1", text, re.M) and "1.17.4" in text
    assert "b: failed: 1 failed; first: t.x" in text and "c: not run: no Python 3.8 interpreter" in text
    out = tmp_path / "m.xml"
    cm.write_junit(str(out), cells)
    cases = {c.get("name"): c for c in ET.parse(str(out)).getroot().iter("testcase")}
    assert cases["a"].find("failure") is None and cases["a"].find("skipped") is None
    assert cases["b"].find("failure").get("message").startswith("1 failed")
    assert "not run" in cases["c"].find("skipped").get("message")


def test_a_junit_with_a_failure_or_no_test_fails_the_cell(tmp_path):
    good, bad, empty = tmp_path / "g.xml", tmp_path / "b.xml", tmp_path / "e.xml"
    good.write_text('<testsuite><testcase classname="t" name="a"/></testsuite>')
    bad.write_text('<testsuite><testcase classname="t" name="a"><failure message="x"/></testcase></testsuite>')
    empty.write_text("<testsuite/>")
    assert cm.judge(str(good))[0] and not cm.judge(str(bad))[0] and not cm.judge(str(empty))[0]
    assert "t.a" in cm.judge(str(bad))[2]
