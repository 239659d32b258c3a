"""``rviz_session LAYOUT [rviz arguments]``: start RViz on a copy of a layout under ``$ROS_HOME``.

The copy is ``$ROS_HOME/atom_rviz_calibration/<layout name>`` (``~/.ros`` when ROS_HOME is not
set); it is made when missing or when ``--fresh`` is given, so RViz's File → Save keeps your
changes there and never writes into the package. The process then becomes RViz (exec, same
node name and remappings), so roslaunch sees RViz itself.
"""
import os
import shutil
import sys

from ..fileio import atomic_write_bytes

RVIZ = "rviz"


def layout_copy(layout, ros_home=None, fresh=False):
    """Path of the copy of ``layout`` under ``ros_home`` (made when missing, or ``fresh``)."""
    home = ros_home or os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    dest = os.path.join(home, "atom_rviz_calibration", os.path.basename(layout))
    if fresh or not os.path.isfile(dest):
        with open(layout, "rb") as f:
            data = f.read()
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        atomic_write_bytes(dest, data)
    return dest


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    fresh = "--fresh" in argv
    argv = [a for a in argv if a != "--fresh"]
    if not argv or not os.path.isfile(argv[0]):
        sys.stderr.write(f"rviz_session: give the path of an RViz layout (got {argv[0] if argv else 'nothing'!r})\n")
        return 2
    try:
        dest = layout_copy(argv[0], fresh=fresh)
    except OSError as exc:
        sys.stderr.write(f"rviz_session: cannot copy the layout {argv[0]} under ROS_HOME: {exc}\n")
        return 2
    rviz = shutil.which(RVIZ)
    if rviz is None:
        sys.stderr.write("rviz_session: rviz is not on PATH (install ros-noetic-rviz / rviz)\n")
        return 2
    os.execv(rviz, [rviz, "-d", dest] + argv[1:])
    return 0  # not reached
