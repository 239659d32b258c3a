"""The install space works on its own: a copy of the package in a scratch catkin workspace,
``catkin_make install`` (nice, -j2), then — with only ``install/setup.bash`` sourced — every file
the launch files, the panel and the demo read is there (no dangling link), the headless demo
calibrates 20 collections, and RViz loads the panel plugin from it.

Run by tools/test.sh (``python3 -m pytest test/install``): needs ROS 1, a C++ tool chain, and an
X display for the panel (tools/test.sh starts Xvfb). The scratch workspace is
``$ATOM_INSTALL_WS`` (default ``.build/install_ws``); its build/ folder is kept between runs, so a
second run only recompiles what changed.
"""
import json
import os
import re
import select
import shutil
import socket
import subprocess
import time

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PKG = "atom_rviz_calibration"
WS = os.environ.get("ATOM_INSTALL_WS") or os.path.join(ROOT, ".build", "install_ws")
INSTALL = os.path.join(WS, "install")
SHARE = os.path.join(INSTALL, "share", PKG)
PLUGIN_ERRORS = re.compile(r"pluginlib|PluginlibFactory|failed to load|could not load|class_loader", re.I)


def clean_env(**extra):
    """A shell environment with no ROS workspace and no venv: what a user has before sourcing."""
    env = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root"), "LANG": "C.UTF-8",
           "ROS_HOME": os.path.join(WS, "ros_home")}
    for key in ("DISPLAY", "TMPDIR", "XAUTHORITY"):
        if os.environ.get(key):
            env[key] = os.environ[key]
    env.update(extra)
    return env


def in_install_space(command):
    """``bash -c`` that sources install/setup.bash, then execs ``command`` (a list)."""
    return ["bash", "-c", 'source "$0/setup.bash" && exec "$@"', INSTALL] + list(command)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _copy_package(dest):
    """The package as a user's clone has it (no .build, no .git); keeps file times, so make only
    rebuilds what really changed."""
    if os.path.exists(dest):
        shutil.rmtree(dest)
    shutil.copytree(ROOT, dest, symlinks=True, ignore=shutil.ignore_patterns(".build", ".git", "__pycache__"))


@pytest.fixture(scope="module")
def install_space():
    if shutil.which("catkin_make") is None:
        pytest.skip("needs ROS 1's catkin_make (tools/setup.sh installs it)")
    os.makedirs(os.path.join(WS, "src"), exist_ok=True)
    _copy_package(os.path.join(WS, "src", PKG))
    shutil.rmtree(INSTALL, ignore_errors=True)
    log = os.path.join(WS, "build.log")
    with open(log, "w") as out:
        rc = subprocess.run(["nice", "-n", "10", "catkin_make", "install", "-j2", "-DCMAKE_BUILD_TYPE=Release",
                             "-DCATKIN_ENABLE_TESTING=OFF"], cwd=WS, stdout=out, stderr=subprocess.STDOUT,
                            env=clean_env(), timeout=1800).returncode
    assert rc == 0, f"catkin_make install failed (log: {log}):\n" + open(log).read()[-3000:]
    return INSTALL


def test_the_install_space_holds_everything_and_no_dangling_link(install_space):
    dangling = [os.path.join(d, f) for d, dirs, files in os.walk(install_space) for f in files + dirs
                if os.path.islink(os.path.join(d, f)) and not os.path.exists(os.path.join(d, f))]
    assert dangling == []
    for rel in ("package.xml", "plugin_description.xml", "calibration/config.yml", "demo/calibration/config.yml",
                "demo/urdf/demo_robot.urdf", "demo/urdf/demo_robot_true.urdf"):
        assert os.path.isfile(os.path.join(SHARE, rel)) and not os.path.islink(os.path.join(SHARE, rel)), rel
    with open(os.path.join(ROOT, "calibration", "config.yml"), "rb") as a, \
            open(os.path.join(SHARE, "demo", "calibration", "config.yml"), "rb") as b:
        assert a.read() == b.read()
    for folder in ("launch", "rviz"):
        assert sorted(os.listdir(os.path.join(SHARE, folder))) == sorted(os.listdir(os.path.join(ROOT, folder)))
    scripts = sorted(os.listdir(os.path.join(ROOT, "scripts")))
    assert sorted(os.listdir(os.path.join(install_space, "lib", PKG))) == scripts
    assert os.path.isfile(os.path.join(install_space, "lib", "libatom_rviz_calibration_panel.so"))
    # every $(find atom_rviz_calibration)/... a launch file names is installed
    for f in os.listdir(os.path.join(SHARE, "launch")):
        text = open(os.path.join(SHARE, "launch", f)).read()
        for rel in re.findall(r"\$\(find " + PKG + r"\)/([^\"'\s]+)", text):
            assert os.path.exists(os.path.join(SHARE, rel)), (f, rel)


def test_the_python_package_and_messages_come_from_the_install_space(install_space):
    code = ("import atom_rviz_calibration as a, atom_rviz_calibration.cvcompat, atom_rviz_calibration.srv, "
            "atom_rviz_calibration.msg, rospkg; print(a.__file__); print(rospkg.RosPack().get_path('" + PKG + "'))")
    out = subprocess.run(in_install_space(["python3", "-c", code]), capture_output=True, text=True, env=clean_env(),
                         timeout=120)
    assert out.returncode == 0, out.stderr
    module, share = out.stdout.split()
    assert module.startswith(install_space + os.sep) and share == SHARE


def test_the_headless_demo_runs_from_the_install_space(install_space, tmp_path):
    """20 collections; each sensor within 10 mm / 0.5 degrees of the truth (the demo reaches about
    a tenth of that)."""
    out_dir = str(tmp_path / "demo")
    cmd = ["nice", "-n", "10", "roslaunch", "-p", str(free_port()), PKG, "demo_headless.launch", "collections:=20",
           f"output:={out_dir}"]
    start = time.monotonic()
    proc = subprocess.run(in_install_space(cmd), capture_output=True, text=True, env=clean_env(), timeout=1200)
    took = time.monotonic() - start
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text[-3000:]
    assert f"phase 1/4 configuration: {SHARE}/calibration/config.yml" in text
    assert "calibrated URDF:" in text and os.path.isfile(os.path.join(out_dir, "results", "calibrated.urdf"))
    with open(os.path.join(out_dir, "results", "results.json"), encoding="utf-8") as f:
        results = json.load(f)  # calibrate's -rf file: read the figures, not the printed table
    assert results["verdict"] == "converged", results["status"]
    sensors = results["sensors"]
    assert set(sensors) == {"hand_camera", "world_camera", "lidar3d", "lidar2d", "rgbd_rgb", "rgbd_depth"}, text[-3000:]
    for name, s in sensors.items():
        err_t, err_r = s["error_translation_mm"], s["error_rotation_deg"]
        print(f"install-space demo: {name}: error {err_t:.3f} mm, {err_r:.4f} deg")
        assert err_t < 10.0 and err_r < 0.5, (name, err_t, err_r)
    print(f"install-space demo: {took:.0f} s")


def test_rviz_loads_the_panel_plugin_from_the_install_space(install_space, tmp_path):
    if not os.environ.get("DISPLAY"):
        pytest.skip("needs an X display (tools/test.sh starts Xvfb)")
    config = tmp_path / "plugin_load.rviz"
    shutil.copy(os.path.join(ROOT, "test", "ros", "rviz_plugin_load.rviz"), config)
    port = free_port()
    env = clean_env(ROS_MASTER_URI=f"http://localhost:{port}")
    core = subprocess.Popen(in_install_space(["roscore", "-p", str(port)]), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    rviz = None
    try:
        time.sleep(3.0)
        rviz = subprocess.Popen(in_install_space(["stdbuf", "-oL", "-eL", "rviz", "-d", str(config)]),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                                start_new_session=True)
        lines, loaded, deadline = [], False, time.monotonic() + 90
        while time.monotonic() < deadline and rviz.poll() is None:
            ready, _, _ = select.select([rviz.stdout], [], [], 1.0)
            if ready:
                line = rviz.stdout.readline()
                lines.append(line.rstrip())
                if "ATOM Calibration panel loaded" in line:
                    loaded = True
                    break
        time.sleep(2.0)  # errors right after the panel would still be read below
        libs = set()
        if loaded and rviz.poll() is None:
            with open(f"/proc/{_child_pid(rviz.pid, 'rviz')}/maps") as f:
                libs = {ln.split()[-1] for ln in f if "libatom_rviz_calibration_panel" in ln}
    finally:
        for p in (rviz, core):
            if p is not None and p.poll() is None:
                os.killpg(p.pid, 15)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, 9)
    assert loaded, "\n".join(lines[-30:])
    assert [ln for ln in lines if PLUGIN_ERRORS.search(ln)] == []
    assert libs and all(lib.startswith(install_space + os.sep) for lib in libs), libs


def _child_pid(pid, name):
    """``pid`` itself, or its descendant whose command is ``name`` (``bash`` execs, ``stdbuf`` execs)."""
    with open(f"/proc/{pid}/comm") as f:
        if f.read().strip() == name:
            return pid
    for entry in os.listdir("/proc"):
        try:
            with open(f"/proc/{entry}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        if ppid == pid:
            return _child_pid(int(entry), name)
    return pid
