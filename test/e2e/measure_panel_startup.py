#!/usr/bin/env python3
"""Measure the demo's launch-to-usable time and a Load File click, through the panel's own log.

Starts Xvfb and ``roslaunch atom_rviz_calibration demo.launch`` (own master port, own ROS_HOME)
RUNS times; per run, from the launch command to each milestone the panel logs: the panel made,
set_initial_estimate and collect_data available, the config loaded, calibrate's flags read
("usable": the config shown and both nodes reachable); then
clicks Load File (xdotool, at its place in rviz/demo.rviz's layout) and takes the panel's own
"loaded ... in N s". With --debug the time of every config_tool / calibrate request is listed too.
Prints a table (seconds). A measurement, not a test.

    test/e2e/measure_panel_startup.py --runs 3 --display 37 --port 12100
"""
import argparse
import glob
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time

STAMP = re.compile(r"\[\s*(?:INFO|DEBUG)\]\s*\[(\d+\.\d+)\]: (.*)")
MILESTONES = [("panel", "ATOM Calibration panel loaded"),
              ("estimate up", "set_initial_estimate available"),
              ("collect up", "collect_data available"),
              ("config", "config loaded"),
              ("flags", "describe-flags answered")]
LOAD_BUTTON = (120, 653)  # Load File in rviz/demo.rviz at 1280x800


def lines(ros_home):
    out = []
    for path in glob.glob(os.path.join(ros_home, "log", "latest", "rviz*.log")):
        with open(path, errors="replace") as f:
            for line in f:
                m = STAMP.search(line)
                if m:
                    out.append((float(m.group(1)), m.group(2).replace("\x1b[0m", "")))
    return sorted(out)


def one_run(args, env):
    ros_home = tempfile.mkdtemp(prefix="atom_startup_")
    env = dict(env, ROS_HOME=ros_home, ROS_MASTER_URI="http://localhost:%d" % args.port)
    t0 = time.time()
    launch = subprocess.Popen(["roslaunch", "-p", str(args.port), "atom_rviz_calibration", "demo.launch",
                               "output:=" + os.path.join(ros_home, "demo")], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=os.setsid)
    found, load_click = {}, None
    try:
        deadline = t0 + args.timeout
        while time.time() < deadline and len(found) < len(MILESTONES):
            time.sleep(0.25)
            for stamp, text in lines(ros_home):
                for name, needle in MILESTONES:
                    if name not in found and needle in text:
                        found[name] = stamp - t0
        if len(found) == len(MILESTONES):
            time.sleep(2.0)
            before = len([1 for _, t in lines(ros_home) if "loaded " in t and " in " in t])
            if args.scroll:  # the panel's tab scrolls: bring Load File into view with the mouse wheel
                subprocess.run(["xdotool", "mousemove", "240", "450", "click", "--repeat", str(args.scroll), "5"], env=env)
                time.sleep(0.5)
            if args.shot:
                subprocess.run(["import", "-window", "root", args.shot], env=env)
            x, y = args.load_button
            subprocess.run(["xdotool", "mousemove", str(x), str(y), "click", "1"], env=env)
            end = time.time() + 30
            while time.time() < end and load_click is None:
                time.sleep(0.2)
                loads = [t for _, t in lines(ros_home) if re.search(r"loaded \S+ in [\d.]+ s", t)]
                if len(loads) > before:
                    load_click = float(re.search(r"in ([\d.]+) s", loads[-1]).group(1))
        requests = [(s - t0, t) for s, t in lines(ros_home) if "answered in" in t and "describe-flags answered" not in t]
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()
        shutil.rmtree(ros_home, ignore_errors=True)
    return found, load_click, requests


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--display", type=int, default=37)
    parser.add_argument("--port", type=int, default=12100)
    parser.add_argument("--timeout", type=float, default=90.0)
    parser.add_argument("--debug", action="store_true", help="list every config_tool / calibrate request")
    parser.add_argument("--load-button", type=lambda t: tuple(int(v) for v in t.split(",")), default=LOAD_BUTTON,
                        help="x,y of Load File on the screen (default: its place in rviz/demo.rviz)")
    parser.add_argument("--scroll", type=int, default=0, help="mouse-wheel steps down over the panel before the click")
    parser.add_argument("--shot", default="", help="save a screenshot here before clicking Load File")
    args = parser.parse_args()
    xvfb = subprocess.Popen(["Xvfb", ":%d" % args.display, "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY=":%d" % args.display, LIBGL_ALWAYS_SOFTWARE="1", ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
    if args.debug:
        conf = tempfile.NamedTemporaryFile("w", suffix=".config", delete=False)
        conf.write("log4j.logger.ros=INFO\nlog4j.logger.ros.atom_rviz_calibration.tools=DEBUG\n")
        conf.close()
        env["ROSCONSOLE_CONFIG_FILE"] = conf.name
    time.sleep(1.0)
    rows = []
    try:
        for run in range(args.runs):
            found, load_click, requests = one_run(args, env)
            # Usable: the config shown and both back ends reachable (calibrate's flags are read after
            # the config, for the Calibration tab; they are listed on their own).
            need = ("estimate up", "collect up", "config")
            usable = max(found[n] for n in need) if all(n in found for n in need) else None
            rows.append((run + 1, found, usable, load_click))
            if args.debug:
                for t, text in requests:
                    print("  run %d  %6.2f s  %s" % (run + 1, t, text.replace("ATOM Calibration panel: ", "")))
    finally:
        xvfb.terminate()
        xvfb.wait(10)
    names = [n for n, _ in MILESTONES]
    print("\nseconds from `roslaunch demo.launch` (2 cores, software GL, Xvfb 1280x800)")
    print("%4s " % "run" + " ".join("%12s" % n for n in names) + " %8s %10s" % ("usable", "Load File"))
    fmt = lambda v: "%12s" % ("—" if v is None else "%.1f" % v)
    for run, found, usable, load_click in rows:
        print("%4d " % run + " ".join(fmt(found.get(n)) for n in names) + " %8s %10s" % (
            "—" if usable is None else "%.1f" % usable, "—" if load_click is None else "%.2f" % load_click))


if __name__ == "__main__":
    main()
