"""The panel's Qt tests run against stand-ins for calibrate and config_tool (test/panel/): each
stand-in must answer in the same JSON shape as the real program, so the tests built on it test
what the panel really gets. A fake that drifts from the real output fails here."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REAL = {"calibrate": os.path.join(ROOT, "scripts", "calibrate"),
        "config_tool": os.path.join(ROOT, "scripts", "config_tool")}
FAKE = {"calibrate": os.path.join(ROOT, "test", "panel", "fake_calibrate"),
        "config_tool": os.path.join(ROOT, "test", "panel", "fake_config_tool")}


def run(path, *argv, **env):
    environ = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p), **env)
    proc = subprocess.run([sys.executable, path, *argv], capture_output=True, text=True, env=environ, timeout=60)
    return proc


def answer(path, *argv):
    proc = run(path, *argv)
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.splitlines()) == 1, "expected one JSON line, got:\n" + proc.stdout[:500]
    return json.loads(proc.stdout)


def shape(value):
    """The JSON type of a value, with the shape of each key of an object and of list items."""
    if isinstance(value, dict):
        return {k: shape(v) for k, v in value.items()}
    if isinstance(value, list):
        return ["list"]
    return type(value).__name__


def test_fake_calibrate_describes_its_flags_like_the_real_one():
    real = answer(REAL["calibrate"], "--describe-flags")
    fake = answer(FAKE["calibrate"], "--describe-flags")
    assert set(fake) == set(real)
    assert (fake["program"], fake["format"], fake["groups"]) == (real["program"], real["format"], real["groups"])
    real_flags = {f["dest"]: f for f in real["flags"]}
    assert fake["flags"], "the fake describes no flags"
    for flag in fake["flags"]:
        assert flag["dest"] in real_flags, f"the fake has {flag['name']}, which calibrate no longer has"
        mine, theirs = dict(flag), dict(real_flags[flag["dest"]])
        assert isinstance(mine.pop("help"), str) and theirs.pop("help")
        assert mine == theirs, f"{flag['name']}: the fake describes it differently from calibrate"
    fake_order = [f["dest"] for f in fake["flags"]]
    assert fake_order == [d for d in real_flags if d in fake_order], "the fake lists the flags in another order"


def test_every_fake_flag_has_every_key_the_panel_reads():
    fake = answer(FAKE["calibrate"], "--describe-flags")
    real = answer(REAL["calibrate"], "--describe-flags")
    flag_keys = set(real["flags"][0])
    value_keys = {k for f in real["flags"] for v in f["values"] for k in v}
    for flag in fake["flags"]:
        assert set(flag) == flag_keys, flag["name"]
        for value in flag["values"]:
            assert set(value) == value_keys, flag["name"]


def test_fake_calibrate_broken_descriptions_are_broken_as_advertised():
    bad = run(FAKE["calibrate"], "--describe-flags", FAKE_CALIBRATE_FLAGS="bad-json")
    assert bad.returncode == 0
    try:
        json.loads(bad.stdout)
        raise AssertionError("bad-json printed valid JSON")
    except json.JSONDecodeError:
        pass
    missing = json.loads(run(FAKE["calibrate"], "--describe-flags", FAKE_CALIBRATE_FLAGS="missing-key").stdout)
    assert any("dest" not in f for f in missing["flags"])
    crash = run(FAKE["calibrate"], "--describe-flags", FAKE_CALIBRATE_FLAGS="crash")
    assert crash.returncode == 1 and crash.stdout == "" and crash.stderr


def test_fake_config_tool_schema_has_the_real_shape_and_only_real_entries():
    real = answer(REAL["config_tool"], "schema")
    fake = answer(FAKE["config_tool"], "schema")
    assert shape(fake) == shape(real)
    assert real["ok"] is True and fake["ok"] is True
    for key in ("modalities", "pattern_types", "dictionaries"):
        assert fake[key] and all(isinstance(x, str) for x in fake[key]), key
        assert set(fake[key]) <= set(real[key]), f"{key}: the fake offers {set(fake[key]) - set(real[key])}"
    assert fake["modalities"] == real["modalities"] and fake["pattern_types"] == real["pattern_types"]


def test_fake_config_tool_loads_a_config_with_keys_the_real_one_has():
    demo = os.path.join(ROOT, "demo", "calibration", "config.yml")
    real = answer(REAL["config_tool"], "load", demo)
    fake = answer(FAKE["config_tool"], "load", "/tmp/fake_calibration/calibration/config.yml")
    assert set(fake) == set(real)
    assert set(fake["config"]) <= set(real["config"])  # the panel shows a part of the config
    real_sensor = next(iter(real["config"]["sensors"].values()))
    fake_sensor = next(iter(fake["config"]["sensors"].values()))
    assert set(fake_sensor) <= set(real_sensor)
    real_pattern = next(iter(real["config"]["calibration_patterns"].values()))
    fake_pattern = next(iter(fake["config"]["calibration_patterns"].values()))
    assert set(fake_pattern) <= set(real_pattern)


def _calibrate_results(tmp_path, path, *argv, **env):
    rf = tmp_path / ("%s.json" % os.path.basename(path))
    proc = run(path, *argv, "-rf", str(rf), **env)
    assert rf.exists(), proc.stdout + proc.stderr
    with open(rf) as f:
        return proc.returncode, json.load(f)


def _same_types(fake, real, where):
    """Every key of ``fake`` is in ``real`` with the same JSON type (null matches anything)."""
    for key, value in fake.items():
        assert key in real, f"{where}: the fake writes {key!r}, calibrate does not"
        if value is not None and real[key] is not None:
            assert isinstance(value, type(real[key])) or {type(value), type(real[key])} <= {int, float}, \
                f"{where}.{key}: the fake writes {type(value).__name__}, calibrate {type(real[key]).__name__}"


def test_fake_calibrate_results_have_the_keys_and_types_of_the_real_ones(tmp_path):
    data = tmp_path / "dataset"
    made = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_demo_dataset"), "-n", "8",
                           "--labels", "perfect", "--no-side-files", "-o", str(data)],
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p)))
    assert made.returncode == 0, made.stderr
    code, real = _calibrate_results(tmp_path, REAL["calibrate"], "-json", str(data / "dataset.json"), "-uic",
                                    "-gt", str(data / "ground_truth.json"))
    assert code == real["exit_code"] == 0 and real["verdict"] == "converged", real["message"]
    real_sensor = next(iter(real["sensors"].values()))
    for verdict, exit_code in (("converged", 0), ("converged_with_outliers", 3), ("stopped", 130)):
        code, fake = _calibrate_results(tmp_path, FAKE["calibrate"], "-json", "x.json", "-gt", "gt.json",
                                        FAKE_CALIBRATE_VERDICT=verdict)
        assert code == fake["exit_code"] == exit_code and fake["verdict"] == verdict
        _same_types(fake, real, verdict)
        for name, sensor in fake["sensors"].items():
            _same_types(sensor, real_sensor, f"{verdict}: sensors.{name}")
        _same_types(fake["rejection"], real["rejection"], f"{verdict}: rejection")
        _same_types(fake["outputs"], real["outputs"], f"{verdict}: outputs")

    code, real_failed = _calibrate_results(tmp_path, REAL["calibrate"], "-json", str(tmp_path / "missing.json"))
    code_fake, fake_failed = _calibrate_results(tmp_path, FAKE["calibrate"], "-json", "x.json",
                                                FAKE_CALIBRATE_VERDICT="failed")
    assert real_failed["verdict"] == fake_failed["verdict"] == "failed" and code_fake == 1
    _same_types(fake_failed, real_failed, "failed")


def test_fake_not_converged_words_it_as_calibrate_does(tmp_path):
    """The Calibration tab offers to raise -mi when the message says "did not converge in N iterations"."""
    data = tmp_path / "dataset"
    made = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_demo_dataset"), "-n", "8",
                           "--labels", "perfect", "--no-side-files", "-o", str(data)],
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p)))
    assert made.returncode == 0, made.stderr
    code, real = _calibrate_results(tmp_path, REAL["calibrate"], "-json", str(data / "dataset.json"), "-uic",
                                    "-mi", "1", "-nig", "0.1", "0.1")
    code_fake, fake = _calibrate_results(tmp_path, FAKE["calibrate"], "-json", "x.json", "-mi", "1",
                                         FAKE_CALIBRATE_VERDICT="not_converged")
    assert code == code_fake == 1 and real["verdict"] == fake["verdict"] == "failed"
    assert real["message"] == fake["message"] == "did not converge in 1 iterations"
    _same_types(fake, real, "not converged")


def test_fake_live_view_flag_has_the_shape_of_a_real_on_off_flag():
    fake = json.loads(run(FAKE["calibrate"], "--describe-flags", FAKE_CALIBRATE_FLAGS="with-rv").stdout)
    real = answer(REAL["calibrate"], "--describe-flags")
    rv = [f for f in fake["flags"] if f["dest"] == "ros_visualization"]
    assert len(rv) == 1 and rv[0]["name"] == "-rv" and rv[0]["group"] in {g["id"] for g in real["groups"]}
    real_bool = next(f for f in real["flags"] if f["type"] == "bool")
    assert set(rv[0]) == set(real_bool) and rv[0]["values"] == [] and rv[0]["default"] is False
    real_rv = [f for f in real["flags"] if f["dest"] == "ros_visualization"]
    if real_rv:  # once calibrate has it, the fake must describe it the same way
        assert {k: v for k, v in rv[0].items() if k != "help"} == {k: v for k, v in real_rv[0].items() if k != "help"}


def test_fake_links_and_target_answer_like_the_real_ones_once_it_has_them(tmp_path):
    demo = os.path.join(ROOT, "demo", "calibration", "config.yml")
    fake_links = answer(FAKE["config_tool"], "links", "/tmp/fake_calibration/calibration/config.yml")
    assert fake_links["links"] and {"name", "parent", "child", "type"} == set(fake_links["joints"][0])
    fake_target = answer(FAKE["config_tool"], "target", str(tmp_path / "c.yml"), "--out", str(tmp_path / "t"))
    t = fake_target["targets"][0]
    assert os.path.isfile(t["pdf"]) and os.path.isfile(t["png"])
    real = run(REAL["config_tool"], "links", demo)
    if real.returncode == 0:
        real_links = json.loads(real.stdout)
        assert set(fake_links) <= set(real_links) and set(fake_links["joints"][0]) <= set(real_links["joints"][0])
    real = run(REAL["config_tool"], "target", demo, "--out", str(tmp_path / "real"))
    if real.returncode == 0:
        real_target = json.loads(real.stdout)
        assert set(fake_target) <= set(real_target)
        assert set(t) - {"name"} <= set(real_target["targets"][0]), "the fake's target keys are not the real ones"
