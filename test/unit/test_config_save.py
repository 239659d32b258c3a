"""config: saving (round trip, edits, atomic and crash-safe writes)."""
import copy
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from atom_rviz_calibration.config import apply_changes, load_config, save_config
from atom_rviz_calibration.errors import ConfigError
from config_helpers import DATA, URDF_LINKS, V2, data, keys, message, resolver  # noqa: F401 (fixtures)


# ----------------------------------------------------------------------------------------- saving

def test_save_without_changes_is_byte_identical(data, resolver):
    for name in ("config_v3.yml", V2):
        before = (data / name).read_bytes()
        save_config(load_config(str(data / name), package_resolver=resolver))
        assert (data / name).read_bytes() == before


def test_comments_and_key_order_survive_an_edit(data):
    path = data / "config_v3.yml"
    before = path.read_text()
    cfg = load_config(str(path))
    order = list(cfg.raw)
    save_config(cfg, changes={"calibration_patterns.pattern_1.size": 0.07,
                              "sensors.lidar3d.topic_name": "/velodyne_points",
                              "calibration_patterns.pattern_1.border_size": {"x": 0.11, "y": 0.09}})
    after = path.read_text()
    changed = [(a, b) for a, b in zip(before.splitlines(), after.splitlines()) if a != b]
    assert changed == [
        ('    topic_name: "/lidar3d/points"', '    topic_name: "/velodyne_points"'),
        ('    border_size: { "x": 0.10, "y": 0.09 }  # metres', '    border_size: {"x": 0.11, "y": 0.09}    # metres'),
        ("    size: 0.06", "    size: 0.07")]
    assert len(after.splitlines()) == len(before.splitlines())
    assert [l for l in after.splitlines() if l.lstrip().startswith("#")] == \
        [l for l in before.splitlines() if l.lstrip().startswith("#")]
    again = load_config(str(path))
    assert list(again.raw) == order and again.problems == []
    assert again.data["calibration_patterns"]["pattern_1"]["size"] == 0.07
    assert cfg.data["sensors"]["lidar3d"]["topic_name"] == "/velodyne_points"  # cfg updated


def test_v2_stays_v2(data, resolver):
    path = data / V2
    cfg = load_config(str(path), package_resolver=resolver)
    save_config(cfg, changes={"calibration_patterns.pattern_1.size": 0.08,
                              "calibration_patterns.pattern_1.dimension": {"x": 9, "y": 6},
                              "max_duration_between_msgs": 0.25})
    text = path.read_text()
    assert "calibration_patterns" not in text.replace("# ", "")
    assert "\n  size: 0.08\n" in text and '  dimension: { "x": 9, "y": 6 }' not in text
    assert "\nmax_duration_between_msgs: 250\n" in text  # seconds -> milliseconds, int kept
    again = load_config(str(path), package_resolver=resolver)
    assert again.data["max_duration_between_msgs"] == pytest.approx(0.25)
    assert again.data["calibration_patterns"]["pattern_1"]["dimension"] == {"x": 9, "y": 6}
    assert again.version == 2


def test_v2_rejects_a_second_pattern(data, resolver):
    cfg = load_config(str(data / V2), package_resolver=resolver)
    with pytest.raises(ConfigError, match=r"calibration_patterns\.other\.size: this version-2 file"):
        save_config(cfg, changes={"calibration_patterns.other.size": 0.1})


def test_invalid_change_writes_nothing(data):
    path = data / "config_v3.yml"
    before = path.read_bytes()
    cfg = load_config(str(path))
    raw_before = copy.deepcopy(cfg.raw)
    with pytest.raises(ConfigError) as info:
        save_config(cfg, changes={"calibration_patterns.pattern_1.size": -1,
                                  "sensors.hand_camera.modality": "sonar"})
    assert keys(info.value.problems) == {"calibration_patterns.pattern_1.size",
                                         "sensors.hand_camera.modality"}
    assert path.read_bytes() == before
    assert cfg.raw == raw_before and cfg.data["calibration_patterns"]["pattern_1"]["size"] == 0.06


@pytest.mark.parametrize("dotted", ["sensors.hand_camera.link.x", "a..b", "description_path"])
def test_bad_dotted_keys(data, dotted):
    cfg = load_config(str(data / "config_v3.yml"))
    with pytest.raises(ConfigError, match=dotted.replace(".", r"\.")):
        save_config(cfg, changes={dotted: "x"})


def test_changes_create_keys(data):
    path = data / "config_v3.yml"
    cfg = load_config(str(path))
    new = {"link": "2dlidar", "parent_link": "base_link", "child_link": "2dlidar_base_link",
           "topic_name": "/rear/scan"}
    save_config(cfg, changes={f"sensors.rear.{k}": v for k, v in new.items()})
    again = load_config(str(path))
    assert again.data["sensors"]["rear"]["modality"] == "lidar2d" and again.problems == []
    assert list(again.data["sensors"])[-1] == "rear"


def test_save_keeps_file_mode_and_new_path(data):
    path = data / "config_v3.yml"
    os.chmod(path, 0o640)
    cfg = load_config(str(path))
    save_config(cfg, changes={"world_link": "base_link"})
    assert os.stat(path).st_mode & 0o777 == 0o640
    other = data / "copy.yml"
    assert save_config(cfg, path=str(other)) == str(other)
    assert os.stat(other).st_mode & 0o777 == 0o640 and cfg.path == str(other)


@pytest.mark.parametrize("broken", ["replace", "fsync", "write"])
def test_failed_write_leaves_previous_file(data, monkeypatch, broken):
    path = data / "config_v3.yml"
    before = path.read_bytes()
    cfg = load_config(str(path))

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")
    if broken == "write":
        monkeypatch.setattr(os, "fdopen", lambda fd, mode, real=os.fdopen: _Failing(real(fd, mode)))
    else:
        monkeypatch.setattr(os, broken, boom)
    with pytest.raises(OSError, match="No space left"):
        save_config(cfg, changes={"world_link": "base_link"})
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(os.listdir(data)) == sorted(os.listdir(DATA))  # no temp file left behind
    assert cfg.data["world_link"] == "world"


class _Failing:
    """A file object whose write fails half-way (a full disk)."""

    def __init__(self, f):
        self.f = f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.f.close()

    def write(self, data):
        self.f.write(data[:len(data) // 2])
        raise OSError(28, "No space left on device")


WRITER = textwrap.dedent("""
    import sys
    from atom_rviz_calibration.config import load_config, save_config
    path = sys.argv[1]
    links = {"world", "l", "p", "c"}
    cfg = load_config(path, links=links)
    print("ready", flush=True)
    i = 0
    while True:
        i += 1
        save_config(cfg, changes={"world_link": "world", "max_duration_between_msgs": float(i % 2)})
""")


def test_killed_writer_never_truncates(tmp_path):
    """SIGKILL a process that saves a big config over and over: the file is always complete."""
    import random
    rng = random.Random(7)
    path = tmp_path / "config.yml"
    sensors = "".join(f"  s{i}:  # sensor {i}\n    link: l\n    parent_link: p\n    child_link: c\n"
                      f"    topic_name: /s{i}/scan\n" for i in range(300))
    path.write_text("description_file: r.urdf\nworld_link: world\nmax_duration_between_msgs: 0\n"
                    "sensors:\n" + sensors + "calibration_patterns:\n  p:\n    link: pl\n"
                    "    parent_link: world\n    fixed: true\n    pattern_type: chessboard\n"
                    "    border_size: 0\n    dimension: {x: 3, y: 3}\n    size: 0.1\n")
    size = path.stat().st_size
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    for _ in range(3):
        proc = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE,
                                env=env)
        assert proc.stdout.readline().strip() == b"ready"
        time.sleep(rng.uniform(0.05, 0.3))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        cfg = load_config(str(path), links={"world", "l", "p", "c"})
        assert cfg.problems == [] and len(cfg.data["sensors"]) == 300
        assert cfg.data["max_duration_between_msgs"] in (0.0, 1.0)
        assert abs(path.stat().st_size - size) < 10


def test_apply_changes_keeps_quote_style():
    from ruamel.yaml import YAML
    yaml = YAML()
    yaml.preserve_quotes = True
    raw = yaml.load('a: "x"\nb: 3\nc: \'q\'\n')
    apply_changes(raw, {"a": "y", "b": 4.0, "c": None})
    from atom_rviz_calibration.config import dump_yaml
    assert dump_yaml(raw) == "a: \"y\"\nb: 4\nc: ''\n"


def test_four_space_indent_and_sequences_kept(data):
    path = data / "config_v3.yml"
    text = path.read_text()
    lines = [" " * (2 * (len(l) - len(l.lstrip(" ")))) + l.lstrip(" ") for l in text.splitlines()]
    text = "\n".join(lines) + "\n"  # every indent doubled: a 4-space mapping indent
    text = text.replace('        params_to_calibrate: ["position_bias"]',
                        "        params_to_calibrate:\n          - position_bias\n          - origin_x")
    path.write_text(text)
    cfg = load_config(str(path))
    assert cfg.problems == [] and cfg.indent == (4, 4, 2)
    save_config(cfg, changes={"world_link": "base_link"})
    after = path.read_text()
    assert after == text.replace('world_link: "world"', 'world_link: "base_link"')
