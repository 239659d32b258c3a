"""selection.py: collection / sensor selection strings, parsed with ast and never eval'd."""
import ast
import builtins

import pytest

from atom_rviz_calibration.errors import AtomError, SelectionError
from atom_rviz_calibration.dataset import (compile_lambda, describe_keys, select_collections,
                                             select_sensors)

KEYS = [f"{i:03d}" for i in range(30)]
SENSORS = ["hand_camera", "world_camera", "lidar3d", "lidar2d"]


def ints(keys):
    return [int(k) for k in keys]


@pytest.mark.parametrize("text", [None, "", "  ", "all", "ALL"])
def test_all(text):
    assert select_collections(text, KEYS) == KEYS
    assert select_sensors(text, SENSORS) == SENSORS


@pytest.mark.parametrize("text, expected", [
    ("0-9,12,!5", [0, 1, 2, 3, 4, 6, 7, 8, 9, 12]),
    ("!5,0-9,12", [0, 1, 2, 3, 4, 6, 7, 8, 9, 12]),  # exclusions apply after inclusions
    ("3", [3]),
    ("003, 7", [3, 7]),
    ("25 - 40", [25, 26, 27, 28, 29]),  # a range may run past the last key
    ("!0-27", [28, 29]),  # only exclusions: everything but those
    ("!1,!2", [0] + list(range(3, 30))),
    ("10-12,11", [10, 11, 12]),
])
def test_lists_and_ranges(text, expected):
    assert ints(select_collections(text, KEYS)) == expected


@pytest.mark.parametrize("text, expected", [
    ("lambda name: int(name) < 3", [0, 1, 2]),
    ("lambda name: int(name) <= 2", [0, 1, 2]),
    ("lambda name: int(name) > 27", [28, 29]),
    ("lambda name: int(name) >= 28", [28, 29]),
    ("lambda name: int(name) == 4", [4]),
    ("lambda x: int(x) != 4 and int(x) < 6", [0, 1, 2, 3, 5]),
    ("lambda name: 2 < int(name) < 5", [3, 4]),
    ("lambda name: int(name) < 2 or int(name) > 28", [0, 1, 29]),
    ("lambda name: not int(name) > 1", [0, 1]),
    ("lambda name: name in ['000', '003']", [0, 3]),
    ('lambda name: name in ("000", "029")', [0, 29]),
    ("lambda name: name not in ['000', '001'] and int(name) < 4", [2, 3]),
    ("lambda name: int(name) in [1, 2]", [1, 2]),
    ("lambda name: int(name) % 10 == 0", [0, 10, 20]),
    ("lambda name: int(name) in range(5, 8)", [5, 6, 7]),
    ("lambda name: (int(name) + 1) // 10 == 3", [29]),
    ("lambda name: int(name) > -1 and int(name) < 1", [0]),
    ("lambda name: True", list(range(30))),
])
def test_atom_lambdas(text, expected):
    assert ints(select_collections(text, KEYS)) == expected


def test_lambda_is_never_evaluated_by_python(monkeypatch):
    real_compile = builtins.compile
    used = []

    def forbidden(*args, **kwargs):
        used.append(args)
        raise AssertionError("eval/exec used")

    def ast_only_compile(source, filename, mode, flags=0, *args, **kwargs):
        if not flags & ast.PyCF_ONLY_AST:  # ast.parse is fine; making a code object is not
            used.append(source)
            raise AssertionError("compile to code used")
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(builtins, "exec", forbidden)
    monkeypatch.setattr(builtins, "compile", ast_only_compile)
    picked = select_collections("lambda name: int(name) < 2", KEYS)
    monkeypatch.undo()
    assert ints(picked) == [0, 1] and used == []


@pytest.mark.parametrize("text, match", [
    ("lambda name: __import__('os').system('true')", r"only int\(name\) and range"),
    ("lambda name: int(name) < 3 or open('/etc/passwd')", r"only int\(name\) and range"),
    ("lambda name: name.startswith('0')", r"only int\(name\)"),
    ("lambda name: name.real == 1", "Attribute"),
    ("lambda name: name[0] == '0'", "Subscript"),
    ("lambda name: other < 3", "unknown name 'other'"),
    ("lambda name: [x for x in name]", "ListComp"),
    ("lambda name: int(name) < 3 if name else False", "IfExp"),
    ("lambda name: int(name, base=8) < 3", "only int"),
    ("lambda a, b: a", "one argument"),
    ("lambda: True", "one argument"),
    ("lambda name=1: name", "one argument"),
    ("lambda name: ", "not valid"),
    ("lambda name: name < 5", "compares text with a number"),
    ("lambda name: name % 2 == 0", "needs numbers"),
    ("lambda name: int(name) % 0 == 1", "divides by zero"),
    ("lambda name: name in 5", "needs a list or range"),
    ("lambda name: int(name) ** 2 < 4", "BinOp"),
    ("lambda name: None", "Constant"),
])
def test_rejected_lambdas_say_what_is_accepted(text, match):
    with pytest.raises(SelectionError, match=match) as info:
        select_collections(text, KEYS)
    assert "accepted:" in str(info.value) and isinstance(info.value, AtomError)


def test_int_of_a_non_number():
    with pytest.raises(SelectionError, match=r"int\('abc'\) is not a number"):
        select_collections("lambda name: int(name) < 3", ["abc"])


@pytest.mark.parametrize("text, match", [
    ("lambda name: int(name) > 100", r"matches no collection; available: 000-029"),
    ("!0-29", "matches no collection"),
    ("31", r"collection '31' does not exist; available: 000-029"),
    ("!40", "collection '40' does not exist"),
    ("1,x", "collection 'x' does not exist"),
    ("9-3", "goes backwards"),
    ("!", "must be followed by a collection"),
])
def test_bad_collection_selections(text, match):
    with pytest.raises(SelectionError, match=match):
        select_collections(text, KEYS)


def test_non_text_selection():
    with pytest.raises(SelectionError, match="is not text"):
        select_collections(5, KEYS)


def test_available_lists_gaps():
    keys = ["000", "001", "002", "005", "007", "008"]
    assert describe_keys(keys) == "000-002, 005, 007-008"
    assert describe_keys([]) == "(none)"
    with pytest.raises(SelectionError, match=r"available: 000-002, 005, 007-008"):
        select_collections("lambda name: int(name) == 3", keys)


def test_keys_returned_in_numeric_order_and_above_999():
    keys = ["1000", "999", "001"]
    assert select_collections("all", keys) == ["001", "999", "1000"]
    assert select_collections("999-1000", keys) == ["999", "1000"]


@pytest.mark.parametrize("text, expected", [
    ("hand_camera,lidar3d", ["hand_camera", "lidar3d"]),
    ("lidar3d, hand_camera", ["hand_camera", "lidar3d"]),  # order of the config
    ("!lidar2d", ["hand_camera", "world_camera", "lidar3d"]),
    ("lambda name: name in ['world_camera', 'lidar2d']", ["world_camera", "lidar2d"]),
    ("lambda name: name != 'lidar2d'", ["hand_camera", "world_camera", "lidar3d"]),
    ("lambda name: name not in ['lidar2d', 'lidar3d']", ["hand_camera", "world_camera"]),
    ("lambda s: s == 'lidar3d' or s == 'hand_camera'", ["hand_camera", "lidar3d"]),
])
def test_sensor_selections(text, expected):
    assert select_sensors(text, SENSORS) == expected


@pytest.mark.parametrize("text, match", [
    ("hand_camera,lidar", r"unknown sensor 'lidar'; sensors: hand_camera, world_camera, lidar3d, lidar2d"),
    ("!camera", "unknown sensor 'camera'"),
    ("lambda name: name in ['hand_cam']", r"unknown sensor 'hand_cam'; sensors: hand_camera"),
    ("lambda name: name == 'x' and name == 'y'", "unknown sensor 'x', 'y'"),
    ("!hand_camera,!world_camera,!lidar3d,!lidar2d", "matches no sensor"),
    ("lambda name: int(name) > 1", r"int\('hand_camera'\) is not a number"),
    ("lambda name: name.upper() == 'A'", "accepted:"),
])
def test_bad_sensor_selections(text, match):
    with pytest.raises(SelectionError, match=match):
        select_sensors(text, SENSORS)


def test_compile_lambda_predicate():
    predicate = compile_lambda("lambda name: int(name) % 2 == 1")
    assert [predicate(k) for k in ("000", "001", "002")] == [False, True, False]
