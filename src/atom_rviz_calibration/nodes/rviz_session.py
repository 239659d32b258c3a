"""``rviz_session LAYOUT [rviz arguments]``: start RViz on a copy of a layout under ``$ROS_HOME``.

The copy is ``$ROS_HOME/atom_rviz_calibration/<layout name>`` (``~/.ros`` when ROS_HOME is not
set), so RViz's File → Save keeps your changes there and never writes into the package. It is made
when missing or with ``--fresh``, and replaced when the package's layout changed while the copy was
never saved over (a ``.source`` file next to it holds the hash of the layout it was copied from);
a copy you saved is kept (a note says how to take the package's). The process then becomes RViz (exec, same
node name and remappings), so roslaunch sees RViz itself.
"""
import hashlib
import os
import shutil
import sys

from ..fileio import atomic_write_bytes

RVIZ = "rviz"


def _digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def layout_copy(layout, ros_home=None, fresh=False, note=None):
    """Path of the copy of ``layout`` under ``ros_home`` (see the module docstring).

    ``note(text)`` is told when a saved copy is kept although the package's layout changed.
    """
    home = ros_home or os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    dest = os.path.join(home, "atom_rviz_calibration", os.path.basename(layout))
    stamp = dest + ".source"
    source = _digest(layout)
    copied_from = open(stamp, encoding="utf-8").read().strip() if os.path.isfile(stamp) else None
    if os.path.isfile(dest) and not fresh and copied_from != source:
        if copied_from is not None and _digest(dest) != copied_from:  # saved over: keep it
            if note:
                note(f"rviz_session: keeping your saved layout {dest}; the package's {layout} changed since "
                     "(fresh_layout:=true, or --fresh, takes the package's)")
            return dest
        fresh = True  # never saved over: follow the package
    if fresh or not os.path.isfile(dest):
        with open(layout, "rb") as f:
            data = f.read()
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        atomic_write_bytes(dest, data)
        atomic_write_bytes(stamp, source.encode())
    return dest


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    fresh = "--fresh" in argv
    argv = [a for a in argv if a != "--fresh"]
    if not argv or not os.path.isfile(argv[0]):
        sys.stderr.write(f"rviz_session: give the path of an RViz layout (got {argv[0] if argv else 'nothing'!r})\n")
        return 2
    try:
        dest = layout_copy(argv[0], fresh=fresh, note=lambda text: sys.stderr.write(text + "\n"))
    except OSError as exc:
        sys.stderr.write(f"rviz_session: cannot copy the layout {argv[0]} under ROS_HOME: {exc}\n")
        return 2
    rviz = shutil.which(RVIZ)
    if rviz is None:
        sys.stderr.write("rviz_session: rviz is not on PATH (install ros-noetic-rviz / rviz)\n")
        return 2
    os.execv(rviz, [rviz, "-d", dest] + argv[1:])
    return 0  # not reached
