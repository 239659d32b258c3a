#!/usr/bin/env python3
"""Qt APIs newer than Qt 5.12 (Ubuntu 20.04 / ROS Noetic) used without a QT_VERSION_CHECK guard.

    tools/qt_api_check.py [FILE_OR_FOLDER ...]     (default: the panel's C++ and its tests)

Scans C++ sources for the Qt 5.13 / 5.14 / 5.15 additions listed in NEWER (each from the Qt
documentation's "introduced in Qt 5.x" note) and prints ``file:line: API (Qt 5.x)`` for every use
that is not inside ``#if QT_VERSION >= QT_VERSION_CHECK(5, x, 0)`` (or a later version). Exit
status 1 when it finds any. The compiler does the rest: the panel builds with
CMAKE_CXX_STANDARD 17, so no newer C++ slips in, and gcc 9 has all of C++17's language.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT = ("src/panel", "include", "test/panel", "test/e2e")

# regex of the use -> (Qt version that introduced it, name)
NEWER = [
    (r"\bswapItemsAt\s*\(", (5, 13), "QList::swapItemsAt"),
    (r"\bconvertTo\s*\(\s*QImage::", (5, 13), "QImage::convertTo"),
    (r"\bQt::(SkipEmptyParts|KeepEmptyParts)\b", (5, 14), "Qt::SplitBehavior (Qt::SkipEmptyParts)"),
    (r"&QComboBox::text(Activated|Highlighted)\b", (5, 14), "QComboBox::textActivated / textHighlighted"),
    (r"\bQt::(endl|flush|hex|dec|fixed|scientific)\b", (5, 14), "Qt::endl and the other Qt:: stream manipulators"),
    (r"\bQRecursiveMutex\b", (5, 14), "QRecursiveMutex"),
    (r"\b(startOfDay|endOfDay)\s*\(", (5, 14), "QDate::startOfDay / endOfDay"),
    (r"\b(grownBy|shrunkBy)\s*\(", (5, 14), "QSize::grownBy / shrunkBy"),
    (r"\bQt::MarkdownText\b|\b(setMarkdown|toMarkdown)\s*\(", (5, 14), "Markdown text"),
    (r"\bQCalendar\b", (5, 14), "QCalendar"),
    (r"\bQColorSpace\b", (5, 14), "QColorSpace"),
    (r"\bqExchange\s*\(", (5, 14), "qExchange"),
    (r"\bsetHighDpiScaleFactorRoundingPolicy\s*\(", (5, 14), "QGuiApplication::setHighDpiScaleFactorRoundingPolicy"),
    (r"&QButtonGroup::id(Clicked|Pressed|Released|Toggled)\b", (5, 15), "QButtonGroup::idClicked and co."),
    (r"\b(setTabVisible|isTabVisible)\s*\(", (5, 15), "QTabWidget / QTabBar::setTabVisible"),
    (r"\bQProcess::splitCommand\b", (5, 15), "QProcess::splitCommand"),
    (r"\bmoveToTrash\s*\(", (5, 15), "QFile::moveToTrash"),
    (r"\bQMetaType::fromType\b", (5, 15), "QMetaType::fromType"),
    (r"\bisValidUtf16\s*\(", (5, 15), "QString::isValidUtf16"),
    (r"\bQt::SplitBehaviorFlags\b", (5, 15), "Qt::SplitBehaviorFlags"),
]
GUARD = re.compile(r"^\s*#\s*if\s+QT_VERSION\s*>=\s*QT_VERSION_CHECK\s*\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)")


def offences_in(text):
    """``[(line, name, version)]`` of unguarded uses in one C++ source text."""
    found, stack = [], []  # stack: per #if level, the version it guarantees (or None), and whether in #else
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        m = GUARD.match(line)
        if m:
            stack.append([tuple(int(x) for x in m.groups()[:2]), False])
            continue
        if re.match(r"#\s*(if|ifdef|ifndef)\b", stripped):
            stack.append([None, False])
            continue
        if re.match(r"#\s*(else|elif)\b", stripped) and stack:
            stack[-1][1] = True
            continue
        if re.match(r"#\s*endif\b", stripped) and stack:
            stack.pop()
            continue
        code = line.split("//")[0]
        guaranteed = max([v for v, in_else in stack if v is not None and not in_else], default=(5, 12))
        for pattern, version, name in NEWER:
            if version > guaranteed and re.search(pattern, code):
                found.append((number, name, version))
    return found


def source_files(paths):
    for p in paths:
        p = os.path.join(ROOT, p) if not os.path.isabs(p) else p
        if os.path.isfile(p):
            yield p
        for folder, _, files in os.walk(p):
            for f in sorted(files):
                if f.endswith((".cpp", ".h", ".hpp", ".cc")):
                    yield os.path.join(folder, f)


def check(paths=DEFAULT):
    """``[(relative path, line, name, version)]`` over the given files / folders."""
    out = []
    for path in source_files(paths):
        with open(path, encoding="utf-8") as f:
            out += [(os.path.relpath(path, ROOT), n, name, v) for n, name, v in offences_in(f.read())]
    return out


def main(argv):
    found = check(argv[1:] or DEFAULT)
    for path, line, name, version in found:
        print(f"{path}:{line}: {name} (Qt {version[0]}.{version[1]}) without a QT_VERSION_CHECK guard")
    print(f"{len(found)} use(s) of Qt newer than 5.12 without a guard ({len(NEWER)} APIs checked)")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
