#!/usr/bin/env python3
"""The compatibility matrix: test/unit under each Python / numpy / scipy / OpenCV stack users have.

    tools/compat_matrix.py [--cells NAME,...] [--system-junit FILE] [--junit FILE] [--list]

Every cell but ``debian-12`` is a venv made from PyPI only (no system site packages, so numpy,
scipy and OpenCV come from one source), from ``tools/matrix/<cell>.txt``, cached in
``.build/matrix/<cell>/`` and reinstalled only when that file or the interpreter changed. Each
cell runs all of test/unit; tests that need ROS skip there with that reason. A cell whose
interpreter is not on the machine is "not run" (and never counted as passed); a cell that fails
to install or has a failing test fails the command. ``debian-12`` is Debian's own stack: the test
command's main pytest run (``--system-junit``), else a run in ``.build/venv``.

Prints a table of cells with the versions each really ran and its counts; ``--junit`` writes one
test case per cell for the test command's closing line. ``ATOM_MATRIX=off`` leaves the PyPI
cells out ("not run").
"""
import argparse
import glob
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from junit_summary import summarise  # noqa: E402

WORK = os.path.join(ROOT, ".build", "matrix")
SYSTEM_PYTHON = os.path.join(ROOT, ".build", "venv", "bin", "python3")
INSTALL_TIMEOUT, TEST_TIMEOUT = 1800, 1800  # seconds per cell

# name, interpreter ("system" = Debian's python3, or "X.Y"), what the cell stands for
CELLS = [
    ("debian-12", None, "Debian 12's python3-numpy / -scipy / -opencv (the main pytest run)"),
    ("opencv-4.5", "system", "PyPI OpenCV 4.5: old aruco API, old ChArUco layout"),
    ("opencv-4.14", "system", "PyPI's newest OpenCV 4, numpy 2"),
    ("opencv-5.1", "system", "PyPI's newest OpenCV 5, numpy 2"),
    ("noetic-py3.8", "3.8", "Python 3.8 with ROS Noetic's numpy, scipy, OpenCV"),
    ("py3.13", "3.13", "Python 3.13 with the newest OpenCV 5, numpy, scipy"),
]
VERSIONS = ("import json, sys, numpy, scipy, cv2, ruamel.yaml; print(json.dumps({'python': sys.version.split()[0], "
            "'numpy': numpy.__version__, 'scipy': scipy.__version__, 'opencv': cv2.__version__, "
            "'ruamel.yaml': ruamel.yaml.__version__}))")


def say(text):
    print(f"\033[1m[matrix]\033[0m {text}", flush=True)


def _python_version(exe):
    try:
        out = subprocess.run([exe, "-c", "import sys, venv, ensurepip; print('%d.%d.%d' % sys.version_info[:3])"],
                             capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def find_python(want):
    """``(path, version)`` of an interpreter for ``want`` ("system" or "X.Y"), or ``(None, why)``."""
    if want == "system":
        candidates = ["/usr/bin/python3", shutil.which("python3") or ""]
    else:
        pyenv = os.environ.get("PYENV_ROOT") or os.path.expanduser("~/.pyenv")
        candidates = [shutil.which(f"python{want}") or "", f"/usr/bin/python{want}", f"/usr/local/bin/python{want}"]
        candidates += sorted(glob.glob(os.path.join(pyenv, "versions", f"{want}.*", "bin", f"python{want}")),
                             reverse=True)
    for exe in filter(None, candidates):
        version = _python_version(exe)
        if version and (want == "system" or version.startswith(want + ".")):
            return exe, version
    where = "python3" if want == "system" else f"python{want} on PATH, /usr/bin, /usr/local/bin, pyenv"
    return None, f"no Python {want if want != 'system' else '3'} interpreter with venv ({where})"


def _clean_env(venv_bin):
    """No ROS, no PYTHONPATH, no display: only the venv and the base system tools."""
    env = {"PATH": f"{venv_bin}:/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root"), "LANG": "C.UTF-8",
           "LC_ALL": "C.UTF-8", "PYTHONNOUSERSITE": "1", "PYTHONDONTWRITEBYTECODE": "1",
           "PIP_CACHE_DIR": os.path.join(WORK, "pip-cache"), "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    for key in ("TMPDIR", "PIP_INDEX_URL", "PIP_EXTRA_INDEX_URL", "PIP_CERT", "PIP_FIND_LINKS", "PIP_DEFAULT_TIMEOUT",
                "HTTPS_PROXY", "HTTP_PROXY", "NO_PROXY", "https_proxy", "http_proxy", "no_proxy"):
        if key in os.environ:
            env[key] = os.environ[key]
    return env


def _tail(path, n=3):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = [ln.strip() for ln in f if ln.strip()]
    except OSError:
        return ""
    return " | ".join(lines[-n:])[:300]


def ensure_venv(name, exe, version, folder):
    """Create / refresh the cell's venv. Returns ``(ok, seconds, message)``."""
    req = os.path.join(ROOT, "tools", "matrix", name + ".txt")
    venv = os.path.join(folder, "venv")
    with open(req, "rb") as f:
        want = hashlib.sha256(f.read() + f"\n{os.path.realpath(exe)} {version}".encode()).hexdigest()
    stamp = os.path.join(folder, "installed.sha256")
    if os.path.isfile(stamp) and open(stamp).read().strip() == want and os.path.isfile(os.path.join(venv, "bin", "python")):
        return True, 0.0, "cached"
    start = time.monotonic()
    shutil.rmtree(venv, ignore_errors=True)
    os.makedirs(folder, exist_ok=True)
    if os.path.exists(stamp):
        os.remove(stamp)
    log = os.path.join(folder, "install.log")
    env = _clean_env(os.path.join(venv, "bin"))
    steps = [[exe, "-m", "venv", venv],
             [os.path.join(venv, "bin", "python"), "-m", "pip", "install", "--only-binary=:all:", "-r", req]]
    with open(log, "w") as out:
        for cmd in steps:
            try:
                rc = subprocess.run(["nice", "-n", "10"] + cmd, stdout=out, stderr=subprocess.STDOUT, env=env,
                                    timeout=INSTALL_TIMEOUT).returncode
            except subprocess.TimeoutExpired:
                return False, time.monotonic() - start, f"install timed out after {INSTALL_TIMEOUT} s ({log})"
            if rc != 0:
                return False, time.monotonic() - start, f"install failed: {_tail(log)} ({log})"
    with open(stamp, "w") as f:
        f.write(want + "\n")
    return True, time.monotonic() - start, "installed"


def run_tests(python, folder, env, setup=None):
    """pytest on test/unit (after sourcing ``setup``, a ROS workspace's setup.bash, when given);
    returns ``(junit path or None, seconds, message)``."""
    junit, log = os.path.join(folder, "junit.xml"), os.path.join(folder, "pytest.log")
    if os.path.exists(junit):
        os.remove(junit)
    cmd = ["nice", "-n", "10", python, "-m", "pytest", "test/unit", "-q", "-rs", "-p", "no:cacheprovider",
           "--timeout=600", f"--junitxml={junit}"]
    if setup:
        cmd = ["bash", "-c", 'source "$0" && exec "$@"', setup] + cmd
    start = time.monotonic()
    with open(log, "w") as out:
        try:
            subprocess.run(cmd, cwd=ROOT, stdout=out, stderr=subprocess.STDOUT, env=env, timeout=TEST_TIMEOUT)
        except subprocess.TimeoutExpired:
            return None, time.monotonic() - start, f"tests timed out after {TEST_TIMEOUT} s ({log})"
    if not os.path.isfile(junit):
        return None, time.monotonic() - start, f"pytest wrote no results: {_tail(log)} ({log})"
    return junit, time.monotonic() - start, log


def versions(python, env):
    out = subprocess.run([python, "-c", VERSIONS], capture_output=True, text=True, env=env, timeout=120)
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return {"error": _tail_text(out.stderr)}


def _tail_text(text):
    lines = [ln for ln in text.splitlines() if ln.strip()]
    return lines[-1][:200] if lines else "no output"


def judge(junit):
    counts, listed = summarise([junit])
    ok = counts["failed"] == 0 and counts["passed"] > 0
    first = f"; first: {listed['failed'][0][0]}" if listed["failed"] else ""
    return ok, counts, first


def run_cell(name, want, system_junit):
    """One cell: a dict with state ("passed" / "failed" / "not run"), why, counts, versions, times."""
    folder = os.path.join(WORK, name)
    cell = {"name": name, "state": "failed", "why": "", "counts": None, "versions": {}, "install_s": 0.0, "test_s": 0.0}
    if want is None:  # Debian's stack
        if not os.path.isfile(SYSTEM_PYTHON):
            return dict(cell, state="not run", why=f"{SYSTEM_PYTHON} missing (run tools/setup.sh)")
        env = dict(os.environ)
        cell["versions"] = versions(SYSTEM_PYTHON, env)
        if system_junit:
            if not os.path.isfile(system_junit):
                return dict(cell, why=f"the main pytest run wrote no {system_junit}")
            junit = system_junit
        else:
            os.makedirs(folder, exist_ok=True)
            setup = os.path.join(ROOT, ".build", "ws", "devel", "setup.bash")
            junit, cell["test_s"], message = run_tests(SYSTEM_PYTHON, folder, env, setup if os.path.isfile(setup) else None)
            if junit is None:
                return dict(cell, why=message)
            cell["log"] = message
    else:
        if os.environ.get("ATOM_MATRIX", "").lower() in ("off", "0", "no"):
            return dict(cell, state="not run", why="ATOM_MATRIX=off")
        exe, version = find_python(want)
        if exe is None:
            return dict(cell, state="not run", why=version)
        ok, cell["install_s"], message = ensure_venv(name, exe, version, folder)
        if not ok:
            return dict(cell, why=message)
        python = os.path.join(folder, "venv", "bin", "python")
        env = _clean_env(os.path.dirname(python))
        cell["versions"] = versions(python, env)
        junit, cell["test_s"], message = run_tests(python, folder, env)
        if junit is None:
            return dict(cell, why=message)
        cell["log"] = message
    ok, cell["counts"], first = judge(junit)
    cell["state"] = "passed" if ok else "failed"
    if not ok:
        cell["why"] = f"{cell['counts']['failed']} failed{first} ({cell.get('log') or junit})"
    return cell


def table(cells):
    head = ["cell", "python", "numpy", "scipy", "opencv", "ruamel.yaml", "result", "passed", "failed", "skipped",
            "install s", "tests s"]
    rows = []
    for c in cells:
        v, n = c["versions"], c["counts"] or {}
        rows.append([c["name"], v.get("python", "-"), v.get("numpy", "-"), v.get("scipy", "-"), v.get("opencv", "-"),
                     v.get("ruamel.yaml", "-"), c["state"], str(n.get("passed", "-")), str(n.get("failed", "-")),
                     str(n.get("skipped", "-")), f"{c['install_s']:.0f}", f"{c['test_s']:.0f}"])
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    lines = ["  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip() for r in [head] + rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    notes = [f"  {c['name']}: {c['state']}: {c['why']}" for c in cells if c["state"] != "passed"]
    return "\n".join(lines + notes + [f"  logs: {os.path.relpath(WORK, ROOT)}/<cell>/install.log, pytest.log"])


def write_junit(path, cells):
    suite = ET.Element("testsuite", name="compat_matrix", tests=str(len(cells)))
    for c in cells:
        case = ET.SubElement(suite, "testcase", classname="compat_matrix", name=c["name"],
                             time=f"{c['install_s'] + c['test_s']:.1f}")
        if c["state"] == "failed":
            ET.SubElement(case, "failure", message=c["why"])
        elif c["state"] == "not run":
            ET.SubElement(case, "skipped", message=f"not run: {c['why']}")
    tmp = path + ".tmp"
    ET.ElementTree(suite).write(tmp, encoding="utf-8", xml_declaration=True)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", help="comma-separated cell names (default: all)")
    ap.add_argument("--system-junit", help="JUnit file of the main pytest run (the debian-12 cell)")
    ap.add_argument("--junit", help="write one JUnit test case per cell here")
    ap.add_argument("--list", action="store_true", help="list the cells and exit")
    args = ap.parse_args(argv)
    names = [c[0] for c in CELLS]
    if args.list:
        for name, want, what in CELLS:
            print(f"{name:14} {('Debian' if want is None else want):7} {what}")
        return 0
    chosen = names if not args.cells else [n.strip() for n in args.cells.split(",") if n.strip()]
    unknown = [n for n in chosen if n not in names]
    if unknown:
        ap.error(f"--cells: unknown cell {', '.join(unknown)}; expected some of {', '.join(names)}")
    os.makedirs(WORK, exist_ok=True)
    start, cells = time.monotonic(), []
    for name, want, what in CELLS:
        if name not in chosen:
            continue
        say(f"{name}: {what}")
        cells.append(run_cell(name, want, args.system_junit))
        say(f"{name}: {cells[-1]['state']}" + (f" ({cells[-1]['why']})" if cells[-1]["state"] != "passed" else ""))
    print(table(cells), flush=True)
    n = {s: sum(c["state"] == s for c in cells) for s in ("passed", "failed", "not run")}
    say(f"{n['passed']} of {len(cells)} cells passed, {n['failed']} failed, {n['not run']} not run "
        f"({time.monotonic() - start:.0f} s)")
    if args.junit:
        write_junit(args.junit, cells)
    return 1 if n["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
