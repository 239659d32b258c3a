#!/usr/bin/env python3
"""Summarise JUnit XML result files: one closing line ``N passed, M failed, K skipped``.

    tools/junit_summary.py FILE_OR_FOLDER...

Counts every ``<testcase>`` of pytest, gtest and rosunit files once. rostest also writes a
wrapper file per ``.test`` (``rostest-*.xml``, one case that says whether the test process ran
and produced results); a wrapper adds a failure only when it failed (a test that crashed
before writing its own results), never a pass, so no test is counted twice. Every skipped test
is listed with its reason. Exit status: 0 when nothing failed and at least one test ran.
"""
import os
import sys
import xml.etree.ElementTree as ET


def result_files(paths):
    """Every ``*.xml`` under the given files / folders, sorted."""
    out = []
    for p in paths:
        if os.path.isdir(p):
            for root, _dirs, files in os.walk(p):
                out += [os.path.join(root, f) for f in files if f.endswith(".xml")]
        elif os.path.isfile(p):
            out.append(p)
    return sorted(out)


def outcome(case):
    """``(state, detail)``: state is "passed", "failed", "skipped"; detail the message."""
    for tag in ("failure", "error"):
        el = case.find(tag)
        if el is not None:
            return "failed", (el.get("message") or el.text or tag).strip()
    el = case.find("skipped")
    if el is not None:
        return "skipped", (el.get("message") or el.text or "no reason given").strip()
    if case.get("status") == "notrun" or case.get("result") == "skipped":  # gtest DISABLED_ / GTEST_SKIP
        return "skipped", "disabled or skipped in gtest"
    return "passed", ""


def summarise(files):
    """Counts and the failed / skipped cases of ``files``; unreadable files count as failures."""
    counts = {"passed": 0, "failed": 0, "skipped": 0}
    listed = {"failed": [], "skipped": []}
    for path in files:
        wrapper = os.path.basename(path).startswith("rostest-")
        try:
            cases = ET.parse(path).getroot().iter("testcase")
        except (ET.ParseError, OSError) as exc:
            counts["failed"] += 1
            listed["failed"].append((path, f"unreadable result file: {exc}"))
            continue
        for case in cases:
            state, detail = outcome(case)
            if wrapper and state != "failed":
                continue
            counts[state] += 1
            if state in listed:
                name = ".".join(x for x in (case.get("classname"), case.get("name")) if x)
                listed[state].append((name, detail.splitlines()[0][:300] if detail else ""))
    return counts, listed


def main(argv):
    files = result_files(argv[1:])
    counts, listed = summarise(files)
    for name, why in listed["failed"]:
        print(f"FAILED  {name}: {why}")
    for name, why in listed["skipped"]:
        print(f"SKIPPED {name}: {why}")
    if not files:
        print("no result files found in: " + " ".join(argv[1:]))
    print(f"{counts['passed']} passed, {counts['failed']} failed, {counts['skipped']} skipped")
    return 0 if files and counts["failed"] == 0 and counts["passed"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
