"""The README documents what the code defines, and no product text cites internal documents."""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _read(rel):
    with open(os.path.join(ROOT, rel), encoding="utf-8") as f:
        return f.read()


def test_readme_flag_table_is_the_one_calibrate_defines():
    p = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "flags_table.py"), "--check",
                        os.path.join(ROOT, "README.md")], capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stdout + p.stderr


def test_readme_quick_start_is_the_two_commands_and_ci_runs_the_test_one():
    readme = _read("README.md")
    block = readme.split("```bash", 1)[1].split("```", 1)[0].split()
    assert block == ["./tools/demo.sh", "./tools/test.sh"]
    assert re.search(r"^\./tools/test\.sh$", _read(".ci/run"), re.M)


def _product_files():
    skip_dirs = {".git", ".build", "test", "bench"}
    for top, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if d not in skip_dirs]
        for name in files:
            if name.endswith((".py", ".cpp", ".h", ".ui", ".md", ".launch", ".yml", ".xml", ".sh", ".txt")) \
                    or os.path.basename(top) == "scripts":
                yield os.path.join(top, name)


def test_no_product_text_cites_the_spec_issues_or_the_dissertation():
    pattern = re.compile(r"\bSPEC\b|§\s*\d|(?i:dissertation)|(?i:\bissue\s*#?\d)")
    hits = []
    for path in _product_files():
        try:
            text = open(path, encoding="utf-8").read()
        except UnicodeDecodeError:
            continue
        for i, line in enumerate(text.splitlines(), 1):
            if pattern.search(line):
                hits.append(f"{os.path.relpath(path, ROOT)}:{i}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)
