#!/usr/bin/env bash
# Set up everything on a fresh Debian 12 machine, idempotently:
#   Debian packages (apt-get), a Python venv with PyPI packages, the catkin workspace build.
# Source it (". tools/setup.sh") to get the environment; run it to only set up.
# Everything it builds lives under .build/ (git-ignored).
set -eo pipefail
ATOM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ATOM_BUILD="$ATOM_ROOT/.build"
ATOM_WS="$ATOM_BUILD/ws"
ATOM_VENV="$ATOM_BUILD/venv"
export ATOM_ROOT ATOM_BUILD ATOM_WS ATOM_VENV
say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

sudo_() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# 1. Debian packages: only when one is missing, so a second run is quick.
mapfile -t pkgs < <(grep -vE '^\s*(#|$)' "$ATOM_ROOT/tools/apt-packages.txt")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo_ apt-get update -qq
  sudo_ env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
else
  say "Debian packages: all ${#pkgs[@]} present"
fi

# 2. The venv: Debian's python with its site packages (ROS, numpy, scipy, OpenCV) plus PyPI extras.
if [ ! -x "$ATOM_VENV/bin/python3" ]; then
  say "creating venv $ATOM_VENV"
  /usr/bin/python3 -m venv --system-site-packages "$ATOM_VENV"
fi
stamp="$ATOM_VENV/.requirements.sha"
want=$(sha256sum "$ATOM_ROOT/requirements.txt" | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  say "installing PyPI packages (requirements.txt)"
  "$ATOM_VENV/bin/pip" install -q --disable-pip-version-check -r "$ATOM_ROOT/requirements.txt"
  echo "$want" > "$stamp"
else
  say "PyPI packages: up to date"
fi

# ROS needs Debian's python first (the default python3 may be a pyenv that cannot see ROS).
export PATH="$ATOM_VENV/bin:/usr/bin:$PATH"

# 3. The catkin workspace, out of tree. Its package folder holds one symlink per top-level entry
#    of the repository except .build and .git (a symlink to the whole repository would contain
#    .build itself, and rosrun/rospack, which follow links, would find everything twice).
PKG_LINKS="$ATOM_WS/src/atom_rviz_calibration"
[ -L "$PKG_LINKS" ] && rm -f "$PKG_LINKS"
mkdir -p "$PKG_LINKS"
find "$PKG_LINKS" -mindepth 1 -maxdepth 1 -type l ! -exec test -e {} \; -delete
for entry in "$ATOM_ROOT"/* "$ATOM_ROOT"/.[!.]*; do
  name=$(basename "$entry")
  case "$name" in .build|.git|'.[!.]*'|'*') continue ;; esac
  [ -e "$entry" ] && ln -sfn "$entry" "$PKG_LINKS/$name"
done
# The venv's python (Debian's /usr/bin/python3 plus the PyPI extras such as xacro) builds the
# workspace, so the devel-space relays of scripts/ (what rosrun and roslaunch start) can import
# everything the nodes need.
say "building the catkin workspace (catkin_make, $(nproc) jobs)"
( cd "$ATOM_WS" && catkin_make -DPYTHON_EXECUTABLE="$ATOM_VENV/bin/python3" -DCMAKE_BUILD_TYPE=Release \
    -j"$(nproc)" >"$ATOM_BUILD/build.log" 2>&1 ) || { tail -40 "$ATOM_BUILD/build.log"; say "build failed (full log: $ATOM_BUILD/build.log)"; exit 1; }

set +u
# shellcheck disable=SC1091
source "$ATOM_WS/devel/setup.bash"
export PATH="$ATOM_VENV/bin:/usr/bin:$PATH"
say "ready: workspace $ATOM_WS (source $ATOM_WS/devel/setup.bash to use rosrun/roslaunch)"
