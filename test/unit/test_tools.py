"""The set-up and test tools: setup.sh is safe to source; the closing summary comes from JUnit."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SUMMARY = os.path.join(ROOT, "tools", "junit_summary.py")


def _summary(tmp_path, files):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    return subprocess.run([sys.executable, SUMMARY, str(tmp_path)], capture_output=True, text=True, check=False)


def test_summary_counts_each_case_once_and_names_skipped_tests(tmp_path):
    p = _summary(tmp_path, {
        "pytest.xml": '<testsuites><testsuite><testcase classname="t" name="a"/>'
                      '<testcase classname="t" name="b"><skipped message="needs python3.8"/></testcase>'
                      '</testsuite></testsuites>',
        "rosunit-x.xml": '<testsuite><testcase classname="X" name="c"/><testcase classname="X" name="d"/></testsuite>',
        "rostest-x.xml": '<testsuite><testcase classname="rostest.runner.RosTest" name="testx"/></testsuite>',
        "gtest-y.xml": '<testsuites><testsuite><testcase name="e" status="notrun" classname="Y"/></testsuite>'
                       '</testsuites>'})
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.splitlines()[-1] == "3 passed, 0 failed, 2 skipped"
    assert "SKIPPED t.b: needs python3.8" in p.stdout
    assert "SKIPPED Y.e:" in p.stdout


def test_summary_fails_on_a_failure_a_crashed_rostest_or_an_unreadable_file(tmp_path):
    p = _summary(tmp_path, {
        "pytest.xml": '<testsuite><testcase classname="t" name="a"><failure message="assert 1 == 2"/></testcase>'
                      '<testcase classname="t" name="ok"/></testsuite>',
        "rostest-z.xml": '<testsuite><testcase classname="rostest.runner.RosTest" name="testz">'
                         '<failure message="test [z] did not generate test results"/></testcase></testsuite>',
        "broken.xml": "<testsuite><testcase"})
    assert p.returncode == 1
    assert p.stdout.splitlines()[-1] == "1 passed, 3 failed, 0 skipped"
    assert "FAILED  t.a: assert 1 == 2" in p.stdout
    assert "did not generate test results" in p.stdout
    assert "unreadable result file" in p.stdout


def test_summary_with_no_results_is_a_failure(tmp_path):
    p = _summary(tmp_path, {})
    assert p.returncode == 1
    assert "no result files found" in p.stdout


@pytest.mark.skipif(not os.path.isfile(os.path.join(ROOT, ".build", "ws", "devel", "setup.bash")),
                    reason="the workspace is not built yet (tools/setup.sh builds it)")
def test_sourcing_setup_leaves_the_callers_shell_options_alone():
    script = (f'set +e +u; set +o pipefail; before="$-:$(set -o | grep -c "pipefail.*on")"; '
              f'. "{ROOT}/tools/setup.sh" >/dev/null 2>&1; rc=$?; '
              f'after="$-:$(set -o | grep -c "pipefail.*on")"; '
              f'echo "rc=$rc before=$before after=$after ws=$ATOM_WS"; false; echo "still running"')
    p = subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=False, timeout=900)
    out = p.stdout
    assert "rc=0" in out, out + p.stderr
    before = out.split("before=")[1].split()[0]
    after = out.split("after=")[1].split()[0]
    assert before == after, f"sourcing changed the shell's options: {before} -> {after}"
    assert "e" not in after.split(":")[0]
    assert f"ws={ROOT}/.build/ws" in out
    assert "still running" in out  # a failing command after sourcing does not end the shell
