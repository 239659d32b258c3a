#!/usr/bin/env bash
# Set up everything on a fresh Debian 12 machine, idempotently:
#   Debian packages (apt-get), a Python venv with PyPI packages, the catkin workspace build.
# Run it (bash tools/setup.sh) to only set up, or source it (. tools/setup.sh) to also get the
# environment (PATH, ROS workspace) in your shell. Sourcing leaves your shell's options alone:
# the steps run in a subshell with errexit, and a failure returns 1 instead of exiting.
# Everything it builds lives under .build/ (git-ignored).
ATOM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ATOM_BUILD="$ATOM_ROOT/.build"
ATOM_WS="$ATOM_BUILD/ws"
ATOM_VENV="$ATOM_BUILD/venv"
export ATOM_ROOT ATOM_BUILD ATOM_WS ATOM_VENV

_atom_say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

_atom_setup_steps() (
  set -eo pipefail
  sudo_() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

  # 1. Debian packages: only when one is missing, so a second run is quick.
  mapfile -t pkgs < <(sed -e 's/#.*//' "$ATOM_ROOT/tools/apt-packages.txt" | awk 'NF {print $1}')
  missing=()
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    _atom_say "installing ${#missing[@]} Debian packages: ${missing[*]}"
    sudo_ apt-get update -qq
    sudo_ env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    _atom_say "Debian packages: all ${#pkgs[@]} present"
  fi

  # 2. The venv: Debian's python with its site packages (ROS, numpy, scipy, OpenCV) plus PyPI extras.
  if [ ! -x "$ATOM_VENV/bin/python3" ]; then
    _atom_say "creating venv $ATOM_VENV"
    /usr/bin/python3 -m venv --system-site-packages "$ATOM_VENV"
  fi
  stamp="$ATOM_VENV/.requirements.sha"
  want=$(sha256sum "$ATOM_ROOT/requirements.txt" | cut -d' ' -f1)
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    _atom_say "installing PyPI packages (requirements.txt)"
    "$ATOM_VENV/bin/pip" install -q --disable-pip-version-check -r "$ATOM_ROOT/requirements.txt"
    echo "$want" > "$stamp"
  else
    _atom_say "PyPI packages: up to date"
  fi

  # ROS needs Debian's python first (the default python3 may be a pyenv that cannot see ROS).
  export PATH="$ATOM_VENV/bin:/usr/bin:$PATH"

  # 3. The catkin workspace, out of tree. Its package folder holds one symlink per top-level
  #    entry of the repository except .build and .git (a symlink to the whole repository would
  #    contain .build itself, and rosrun/rospack, which follow links, would find everything twice).
  pkg_links="$ATOM_WS/src/atom_rviz_calibration"
  [ -L "$pkg_links" ] && rm -f "$pkg_links"
  mkdir -p "$pkg_links"
  find "$pkg_links" -mindepth 1 -maxdepth 1 -type l ! -exec test -e {} \; -delete
  for entry in "$ATOM_ROOT"/* "$ATOM_ROOT"/.[!.]*; do
    name=$(basename "$entry")
    case "$name" in .build|.git|'.[!.]*'|'*') continue ;; esac
    [ -e "$entry" ] && ln -sfn "$entry" "$pkg_links/$name"
  done
  # The venv's python (Debian's /usr/bin/python3 plus the PyPI extras such as xacro) builds the
  # workspace, so the devel-space relays of scripts/ (what rosrun and roslaunch start) can import
  # everything the nodes need.
  _atom_say "building the catkin workspace (catkin_make, $(nproc) jobs)"
  ( cd "$ATOM_WS" && catkin_make -DPYTHON_EXECUTABLE="$ATOM_VENV/bin/python3" -DCMAKE_BUILD_TYPE=Release \
      -j"$(nproc)" >"$ATOM_BUILD/build.log" 2>&1 ) || {
    tail -40 "$ATOM_BUILD/build.log"; _atom_say "build failed (full log: $ATOM_BUILD/build.log)"; exit 1; }
)

# The environment for whoever sourced (or runs) this file: the workspace and Debian's python.
_atom_environment() {
  local had_u=0
  case $- in *u*) had_u=1; set +u ;; esac
  # shellcheck disable=SC1091
  source "$ATOM_WS/devel/setup.bash"
  [ "$had_u" -eq 1 ] && set -u
  export PATH="$ATOM_VENV/bin:/usr/bin:$PATH"
}

# Called as a plain command, not in an `if` or `||` list: bash ignores errexit inside a
# condition, even in a subshell, so a failed step would otherwise go unnoticed.
_atom_setup_steps
_atom_rc=$?
if [ "${BASH_SOURCE[0]}" != "$0" ]; then  # sourced
  if [ "$_atom_rc" -ne 0 ]; then
    _atom_say "set-up failed"
    return 1
  fi
  _atom_environment
  _atom_say "ready: workspace $ATOM_WS (this shell has its environment)"
else
  [ "$_atom_rc" -eq 0 ] || exit 1
  _atom_say "ready: workspace $ATOM_WS (source $ATOM_WS/devel/setup.bash to use rosrun/roslaunch)"
fi
