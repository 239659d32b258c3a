"""package.xml declares, by rosdep key, everything the package imports, links, includes and
launches: a third-party Python import, a catkin / Qt component, a C++ header of another package
or a package a launch file starts that has no declared dependency fails here (so
``rosdep install`` gives a user's workspace all it needs)."""
import ast
import os
import re
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PKG = "atom_rviz_calibration"

# Python import name -> rosdep key (ROS packages are their own key)
IMPORT_KEYS = {
    "numpy": "python3-numpy", "scipy": "python3-scipy", "cv2": "python3-opencv",
    "ruamel": "python3-ruamel.yaml", "yaml": "python3-yaml", "rospkg": "python3-rospkg",
    "pytest": "python3-pytest", "setuptools": "python3-setuptools", "catkin_pkg": "catkin",
    "xacro": "xacro", "genmsg": "genmsg", "genpy": "genpy",
}
ROS_PYTHON_PACKAGES = {
    "rospy", "rosgraph", "rosbag", "rostest", "rosunit", "rosservice", "roslib", "roslaunch", "tf2_ros",
    "interactive_markers", "std_msgs", "std_srvs", "geometry_msgs", "sensor_msgs", "visualization_msgs",
    "tf2_msgs", "rosgraph_msgs",
}
# C++ include folder -> rosdep key
INCLUDE_KEYS = {"ros": "roscpp", "QtCharts": "libqt5-charts-dev", "QtConcurrent": "qtbase5-dev",
                "gtest": "rosunit"}
ROS_CPP_PACKAGES = {"rviz", "pluginlib", "tf2", "tf2_ros", "std_msgs", "std_srvs", "geometry_msgs",
                    "sensor_msgs", "visualization_msgs", "interactive_markers"}
QT_COMPONENT_KEYS = {"Widgets": "qtbase5-dev", "Concurrent": "qtbase5-dev", "Test": "qtbase5-dev",
                     "Core": "qtbase5-dev", "Gui": "qtbase5-dev", "Charts": "libqt5-charts-dev"}
RUNTIME = ("src", "scripts", "bench")   # what a user runs: exec dependencies
TESTS = ("test", "tools")               # the test suite and its tools: test (or exec) dependencies


def declared():
    """{"build" | "exec" | "test": set of rosdep keys} from package.xml (test includes the others)."""
    root = ET.parse(os.path.join(ROOT, "package.xml")).getroot()
    tags = {"build": ("depend", "build_depend", "buildtool_depend", "build_export_depend"),
            "exec": ("depend", "exec_depend"), "test": ("test_depend",)}
    out = {scope: {e.text.strip() for t in names for e in root.iter(t)} for scope, names in tags.items()}
    out["test"] |= out["exec"] | out["build"]
    return out


def _stdlib():
    names = getattr(sys, "stdlib_module_names", None)  # Python >= 3.10
    if names is not None:
        return set(names) | set(sys.builtin_module_names)
    import importlib.util
    import sysconfig
    std = os.path.realpath(sysconfig.get_paths()["stdlib"])

    class Std(set):
        def __contains__(self, name):
            if name in sys.builtin_module_names:
                return True
            spec = importlib.util.find_spec(name)
            origin = getattr(spec, "origin", None) or ""
            return spec is not None and (origin in ("built-in", "frozen") or (
                os.path.realpath(origin).startswith(std) and "-packages" not in origin))
    return Std()


STDLIB = _stdlib()


def python_files(folders):
    for top in folders:
        for folder, dirs, files in os.walk(os.path.join(ROOT, top)):
            dirs[:] = [d for d in dirs if d not in ("data", "__pycache__")]
            for f in files:
                path = os.path.join(folder, f)
                if f.endswith(".py"):
                    yield path
                elif "." not in f:
                    with open(path, "rb") as fh:
                        if b"python" in fh.readline():
                            yield path


def third_party_imports(path):
    """Top-level names of the absolute imports of one file that are neither the standard library,
    this package, nor a module beside the file or in tools/."""
    here = os.path.dirname(path)
    out = set()
    for node in ast.walk(ast.parse(open(path, encoding="utf-8").read())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            local = any(os.path.exists(os.path.join(d, top + ".py")) for d in (here, os.path.join(ROOT, "tools")))
            if top == PKG or top in STDLIB or local:
                continue
            out.add(top)
    return out


def key_of_import(name):
    return name if name in ROS_PYTHON_PACKAGES else IMPORT_KEYS.get(name)


def undeclared_imports(folders, scope):
    deps, missing = declared()[scope], {}
    for path in python_files(folders):
        for name in third_party_imports(path):
            key = key_of_import(name)
            if key is None or key not in deps:
                missing.setdefault(f"{name} -> {key or 'no rosdep key known: add it to IMPORT_KEYS'}", []).append(
                    os.path.relpath(path, ROOT))
    return missing


def test_the_declared_keys_are_read():
    deps = declared()
    assert {"python3-numpy", "python3-scipy", "python3-opencv", "python3-ruamel.yaml", "xacro",
            "robot_state_publisher", "libqt5-charts-dev", "rosbag", "std_srvs"} <= deps["exec"]
    assert {"catkin", "message_generation", "qtbase5-dev", "libqt5-charts-dev"} <= deps["build"]
    assert "rostest" in deps["test"] and "rostest" not in deps["exec"]


def test_runtime_imports_are_exec_dependencies():
    assert undeclared_imports(RUNTIME, "exec") == {}


def test_test_imports_are_test_dependencies():
    assert undeclared_imports(TESTS, "test") == {}


def test_setup_py_imports_are_build_tools():
    deps = declared()["build"]
    names = third_party_imports(os.path.join(ROOT, "setup.py"))
    assert names == {"setuptools", "catkin_pkg"}
    assert {key_of_import(n) for n in names} <= deps


def test_the_check_sees_an_undeclared_import(tmp_path):
    (tmp_path / "x.py").write_text("import numpy\nimport pandas\nimport os, json\nfrom . import y\nimport helper\n")
    (tmp_path / "helper.py").write_text("")
    assert third_party_imports(str(tmp_path / "x.py")) == {"numpy", "pandas"}
    assert key_of_import("pandas") is None and key_of_import("rospy") == "rospy"


def _cmake(path):
    text = open(os.path.join(ROOT, path), encoding="utf-8").read()
    return re.sub(r"#.*", "", text)


def test_catkin_and_qt_components_are_build_dependencies():
    deps = declared()
    cmake = _cmake("CMakeLists.txt")
    catkin = re.search(r"find_package\(catkin REQUIRED COMPONENTS([^)]*)\)", cmake).group(1).split()
    assert "roscpp" in catkin and set(catkin) - deps["build"] == set()
    qt = set()
    for path in ("cmake/panel.cmake", "cmake/panel_tests.cmake"):
        for match in re.finditer(r"find_package\(Qt5 REQUIRED COMPONENTS([^)]*)\)", _cmake(path)):
            qt |= set(match.group(1).split())
    assert {"Widgets", "Charts"} <= qt
    assert {QT_COMPONENT_KEYS[c] for c in qt} - deps["build"] == set()


def _cpp_files():
    for top in ("src/panel", "include", "test/panel", "test/e2e"):
        for folder, _, files in os.walk(os.path.join(ROOT, top)):
            for f in files:
                if f.endswith((".cpp", ".h", ".hpp")):
                    yield os.path.join(folder, f)


def test_cpp_includes_of_other_packages_are_declared():
    deps, missing = declared(), {}
    for path in _cpp_files():
        scope = "test" if os.path.relpath(path, ROOT).startswith("test") else "build"
        for inc in re.findall(r"#include\s*<([^>]+)>", open(path, encoding="utf-8").read()):
            first = inc.split("/")[0]
            if "/" in inc:
                if first in (PKG, "sys", "bits"):
                    continue
                key = INCLUDE_KEYS.get(first) or (first if first in ROS_CPP_PACKAGES else None)
            elif re.match(r"Q[A-Z]", inc):
                key = "qtbase5-dev"
            else:
                continue  # the C / C++ standard library
            if key is None or key not in deps[scope]:
                missing.setdefault(f"<{inc}> -> {key}", []).append(os.path.relpath(path, ROOT))
    assert missing == {}


@pytest.mark.parametrize("folder", ["launch", "test/ros"])
def test_packages_the_launch_files_use_are_declared(folder):
    deps = declared()["exec" if folder == "launch" else "test"]
    used = set()
    for f in os.listdir(os.path.join(ROOT, folder)):
        if f.endswith((".launch", ".test")):
            text = open(os.path.join(ROOT, folder, f), encoding="utf-8").read()
            used |= set(re.findall(r'pkg="([^"]+)"', text)) | set(re.findall(r"\$\(find ([^)\s]+)\)", text))
    used.discard(PKG)
    assert "robot_state_publisher" in used or folder != "launch"
    assert used - deps == set()
