#!/usr/bin/env bash
# Set up everything (tools/setup.sh), then run the demo calibration on the bundled demo robot.
#   With a display: RViz with the ATOM Calibration panel (launch/demo.launch).
#   Without one (DISPLAY unset: over SSH, in CI): the same four phases headlessly
#   (launch/demo_headless.launch), ending with the paths of the calibrated URDF, the report and
#   the true URDF. Extra arguments go to roslaunch (e.g. seed:=3 collections:=30).
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/tools/setup.sh"
OUT="$ATOM_BUILD/demo"
export ROS_HOME="${ROS_HOME:-$ATOM_BUILD/ros_home}"
if [ -n "${DISPLAY:-}" ]; then
  printf '\033[1m[demo]\033[0m opening RViz (output in %s)\n' "$OUT"
  exec roslaunch atom_rviz_calibration demo.launch output:="$OUT" "$@"
fi
printf '\033[1m[demo]\033[0m no display: running the four phases headlessly (output in %s)\n' "$OUT"
rm -rf "$OUT"; mkdir -p "$OUT"
# A master on a port of our own, so a roscore the user already runs is left alone.
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://localhost:$port"
set +e
roslaunch -p "$port" atom_rviz_calibration demo_headless.launch output:="$OUT" "$@"
rc=$?
set -e
if [ ! -f "$OUT/results/summary.txt" ]; then
  printf '\033[1m[demo]\033[0m the demo did not finish (roslaunch exit %s); logs in %s/log\n' "$rc" "$ROS_HOME"
  exit 1
fi
cat "$OUT/results/summary.txt"
