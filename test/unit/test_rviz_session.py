"""rviz_session's copy of the layout under ROS_HOME: made once, kept when saved over, follows the
package's layout while never saved over, replaced with --fresh."""
from atom_rviz_calibration.nodes.rviz_session import layout_copy, main


def test_layout_copy_lifecycle(tmp_path):
    pkg = tmp_path / "pkg" / "demo.rviz"
    pkg.parent.mkdir()
    pkg.write_text("v1")
    home = tmp_path / "home"
    dest = layout_copy(str(pkg), str(home))
    assert dest == str(home / "atom_rviz_calibration" / "demo.rviz") and open(dest).read() == "v1"
    pkg.write_text("v2")  # the package's layout changed, the copy was never saved over: follow it
    assert open(layout_copy(str(pkg), str(home))).read() == "v2"
    open(dest, "w").write("mine")  # File > Save in RViz
    notes = []
    assert open(layout_copy(str(pkg), str(home), note=notes.append)).read() == "mine"
    assert notes == []  # the package did not change since: nothing to say
    pkg.write_text("v3")
    assert open(layout_copy(str(pkg), str(home), note=notes.append)).read() == "mine"
    assert len(notes) == 1 and "fresh_layout:=true" in notes[0]
    assert open(layout_copy(str(pkg), str(home), fresh=True)).read() == "v3"
    assert pkg.read_text() == "v3"  # the package's file is never written


def test_missing_layout_is_one_line_exit_2(capsys):
    assert main(["/nonexistent/demo.rviz"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
