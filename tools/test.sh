#!/usr/bin/env bash
# Set up everything (tools/setup.sh), then run the whole test suite:
#   1. pytest on the pure-Python core (test/unit),
#   2. the compatibility matrix: test/unit again under PyPI's OpenCV 4.5 / 4.x / 5.x, Python 3.8
#      with ROS Noetic's versions and Python 3.13 (tools/compat_matrix.py; venvs cached in
#      .build/matrix; ATOM_MATRIX=off leaves them out),
#   3. the install space: catkin_make install in a scratch workspace, the headless demo and the
#      panel plugin run from it (test/install),
#   4. every rostest integration test (test/ros/*.test, run by catkin_make run_tests),
# starting a virtual X server for the RViz/Qt tests when no display is set.
# Exit code 0 only when every test passed. Results (JUnit XML, screenshots): .build/test_results/.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/tools/setup.sh"
say() { printf '\033[1m[test]\033[0m %s\n' "$*"; }

RESULTS="$ATOM_BUILD/test_results"
rm -rf "$RESULTS"; mkdir -p "$RESULTS"
export ROS_HOME="$ATOM_BUILD/ros_home"; mkdir -p "$ROS_HOME"
export ATOM_TEST_RESULTS="$RESULTS"

XVFB_PID=""
cleanup() { [ -n "$XVFB_PID" ] && kill "$XVFB_PID" 2>/dev/null || true; }
trap cleanup EXIT
if [ -z "${DISPLAY:-}" ]; then
  for n in $(seq 90 120); do
    if [ ! -e "/tmp/.X11-unix/X$n" ] && [ ! -e "/tmp/.X$n-lock" ]; then
      Xvfb ":$n" -screen 0 1280x800x24 -nolisten tcp >"$RESULTS/xvfb.log" 2>&1 &
      XVFB_PID=$!
      export DISPLAY=":$n"
      break
    fi
  done
  sleep 1
  say "started Xvfb on $DISPLAY"
fi

say "pytest: test/unit"
set +e
( cd "$ROOT" && python3 -m pytest test/unit -q -rs -p no:cacheprovider --timeout=600 \
    --junitxml="$RESULTS/pytest.xml" ) 2>&1 | tee "$RESULTS/pytest.log"
PYTEST_RC=${PIPESTATUS[0]}
set -e

say "compatibility matrix: test/unit under other Python / numpy / OpenCV stacks"
set +e
/usr/bin/python3 "$ROOT/tools/compat_matrix.py" --system-junit "$RESULTS/pytest.xml" --junit "$RESULTS/matrix.xml" \
  2>&1 | tee "$RESULTS/matrix.log"
MATRIX_RC=${PIPESTATUS[0]}
set -e

say "install space: catkin_make install in a scratch workspace, the demo and the panel from it"
set +e
( cd "$ROOT" && python3 -m pytest test/install -q -s -rs -p no:cacheprovider --timeout=1500 \
    --junitxml="$RESULTS/install_space.xml" ) 2>&1 | tee "$RESULTS/install_space.log"
INSTALL_RC=${PIPESTATUS[0]}
set -e

say "rostest: test/ros/*.test (catkin_make run_tests)"
set +e
( cd "$ATOM_WS" && catkin_make run_tests -j1 >"$RESULTS/rostest.log" 2>&1 )
set -e
grep -E '^\s*(\[ROSTEST\]|\[ROSUNIT\]|SUMMARY|\* RESULT|\* TESTS|\* ERRORS|\* FAILURES)' "$RESULTS/rostest.log" || true
set +e
catkin_test_results "$ATOM_WS/build/test_results" >"$RESULTS/rostest_summary.txt" 2>&1
ROSTEST_RC=$?
set -e

# One closing line for both runners, counted from the JUnit files (each test case once; every
# skipped test named with its reason).
say "results in $RESULTS"
[ -f "$RESULTS/pytest.xml" ] || say "pytest wrote no result file (see $RESULTS/pytest.log)"
set +e
/usr/bin/python3 "$ROOT/tools/junit_summary.py" "$RESULTS/pytest.xml" "$RESULTS/matrix.xml" \
  "$RESULTS/install_space.xml" "$ATOM_WS/build/test_results" | tee "$RESULTS/summary.txt"
SUMMARY_RC=${PIPESTATUS[0]}
set -e
[ "$PYTEST_RC" -eq 0 ] && [ "$MATRIX_RC" -eq 0 ] && [ "$INSTALL_RC" -eq 0 ] && [ "$ROSTEST_RC" -eq 0 ] \
  && [ "$SUMMARY_RC" -eq 0 ] && [ -f "$RESULTS/pytest.xml" ] && [ -f "$RESULTS/matrix.xml" ] \
  && [ -f "$RESULTS/install_space.xml" ]
