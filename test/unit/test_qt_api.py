"""The panel uses no Qt API newer than Qt 5.12 (Ubuntu 20.04 / ROS Noetic) without a
QT_VERSION_CHECK guard (tools/qt_api_check.py; the APIs and their versions from the Qt docs)."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import qt_api_check as qc  # noqa: E402


def test_the_panel_uses_no_unguarded_newer_qt():
    files = list(qc.source_files(qc.DEFAULT))
    assert len(files) > 20 and any(f.endswith("calibration_panel.cpp") for f in files)
    assert qc.check() == []


def test_the_check_finds_unguarded_uses_and_honours_guards():
    text = "\n".join([
        "auto a = s.split(',', Qt::SkipEmptyParts);",                       # 1: 5.14, unguarded
        "#if QT_VERSION >= QT_VERSION_CHECK(5, 14, 0)",
        "connect(c, &QComboBox::textActivated, f);",                        # 3: guarded
        "#else",
        "connect(c, &QComboBox::textActivated, f);",                        # 5: the 5.12 branch
        "#endif",
        "#if QT_VERSION >= QT_VERSION_CHECK(5, 14, 0)",
        "connect(g, &QButtonGroup::idClicked, f);",                         # 8: needs 5.15
        "#endif",
        "// Qt::endl in a comment",
        "#ifdef X",
        "out << Qt::endl;",                                                  # 12: unguarded
        "#endif",
    ])
    assert [(n, v) for n, _, v in qc.offences_in(text)] == [(1, (5, 14)), (5, (5, 14)), (8, (5, 15)), (12, (5, 14))]
