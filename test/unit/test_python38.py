"""Every Python file parses as Python 3.8 (Noetic's, Ubuntu 20.04) and calls no standard-library
function added later, so code paths the tests do not run (the ROS nodes) stay 3.8-clean too.
The compatibility matrix runs the tests themselves under 3.8 when an interpreter is present."""
import ast
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FOLDERS = ("src", "scripts", "bench", "tools", "test", "setup.py")

# attribute / name -> the Python version that added it
NEWER_ATTRIBUTES = {
    "unparse": "3.9 (ast.unparse)", "removeprefix": "3.9", "removesuffix": "3.9", "is_relative_to": "3.9",
    "with_stem": "3.9", "randbytes": "3.9", "lcm": "3.9",
    "bit_count": "3.10", "pairwise": "3.10", "aiter": "3.10", "anext": "3.10", "batched": "3.12",
    "cache": "3.9 (functools.cache)",
}
PAREN_WITH = re.compile(r"^[ \t]*(?:async[ \t]+)?with[ \t]*\((?:[^()]|\([^()]*\))*?\bas\b", re.M)
NEWER_MODULES = {"zoneinfo": "3.9", "graphlib": "3.9", "tomllib": "3.11"}
ATTRIBUTE_OWNERS = {"cache": {"functools"}, "lcm": {"math"}, "pairwise": {"itertools"},
                    "batched": {"itertools"}, "unparse": {"ast"}}


def python_files():
    out = []
    for entry in FOLDERS:
        top = os.path.join(ROOT, entry)
        if os.path.isfile(top):
            out.append(top)
            continue
        for folder, dirs, files in os.walk(top):
            dirs[:] = [d for d in dirs if d not in ("data", "__pycache__")]
            for f in files:
                path = os.path.join(folder, f)
                if f.endswith(".py"):
                    out.append(path)
                elif "." not in f:
                    with open(path, "rb") as fh:
                        if b"python" in fh.readline():
                            out.append(path)
    return sorted(out)


FILES = python_files()


def _subscripted_builtin_annotations(tree):
    """``list[int]``-style annotations outside ``from __future__ import annotations``: 3.9+ at run time."""
    future = any(isinstance(n, ast.ImportFrom) and n.module == "__future__" and any(a.name == "annotations"
                                                                                    for a in n.names)
                 for n in tree.body)
    if future:
        return []
    found = []
    for node in ast.walk(tree):
        annotations = []
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args.posonlyargs + node.args.args + node.args.kwonlyargs
            args += [a for a in (node.args.vararg, node.args.kwarg) if a is not None]
            annotations = [a.annotation for a in args if a.annotation is not None]
            annotations += [node.returns] if node.returns is not None else []
        elif isinstance(node, ast.AnnAssign):
            annotations = [node.annotation]
        for ann in annotations:
            for sub in ast.walk(ann):
                if isinstance(sub, ast.Subscript) and isinstance(sub.value, ast.Name) \
                        and sub.value.id in ("list", "dict", "tuple", "set", "frozenset", "type"):
                    found.append((sub.lineno, f"{sub.value.id}[...] annotation (3.9)"))
                if isinstance(sub, ast.BinOp) and isinstance(sub.op, ast.BitOr):
                    found.append((sub.lineno, "X | Y annotation (3.10)"))
    return found


def offences(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        tree = ast.parse(text, path, feature_version=(3, 8))
    except SyntaxError as exc:
        return [(exc.lineno, f"not Python 3.8 syntax: {exc.msg}")]
    found = _subscripted_builtin_annotations(tree)
    # parenthesised context managers (3.9+): newer parsers accept them even with feature_version
    for match in PAREN_WITH.finditer(text):
        found.append((text.count("\n", 0, match.start()) + 1, "with (... as ...) is Python 3.9"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and NEWER_ATTRIBUTES.get(node.attr):
            owners = ATTRIBUTE_OWNERS.get(node.attr)
            owner = node.value.id if isinstance(node.value, ast.Name) else None
            if owners is None or owner in owners:
                found.append((node.lineno, f".{node.attr} is Python {NEWER_ATTRIBUTES[node.attr]}"))
        elif isinstance(node, ast.ImportFrom) and node.module in ("functools", "itertools", "math") \
                and any(NEWER_ATTRIBUTES.get(a.name) for a in node.names):
            found.append((node.lineno, f"from {node.module} import {', '.join(a.name for a in node.names)}"))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for n in names:
                if n.split(".")[0] in NEWER_MODULES:
                    found.append((node.lineno, f"module {n} is Python {NEWER_MODULES[n.split('.')[0]]}"))
    return found


def test_the_files_are_found():
    rel = {os.path.relpath(p, ROOT) for p in FILES}
    assert "src/atom_rviz_calibration/cvcompat.py" in rel and "scripts/calibrate" in rel
    assert "bench/accuracy_speed" in rel and len(rel) > 100


def test_every_file_is_python_3_8():
    found = {os.path.relpath(p, ROOT): offences(p) for p in FILES}
    assert {k: v for k, v in found.items() if v} == {}


def test_the_checker_finds_newer_python(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("import ast, functools\nfrom zoneinfo import ZoneInfo\n"
                   "def f(x: list[int]) -> dict[str, int] | None:\n    return ast.unparse(x)\n"
                   "@functools.cache\ndef g(s):\n    return s.removeprefix('a')\n"
                   )
    found = " ".join(m for _, m in offences(str(bad)))
    for what in ("zoneinfo", "list[...]", "dict[...]", "X | Y", ".unparse", ".cache", ".removeprefix"):
        assert what in found, what
    # the parser rejects this with feature_version on some Pythons; the text check on every one
    bad.write_text("with (open('a') as a,\n      open('b') as b):\n    pass\n")
    found = " ".join(m for _, m in offences(str(bad)))
    assert "with (... as" in found or "not Python 3.8 syntax" in found
    assert PAREN_WITH.search(bad.read_text())
    bad.write_text("match x:\n    case 1:\n        pass\n")
    assert "not Python 3.8 syntax" in offences(str(bad))[0][1]
    good = tmp_path / "good.py"
    good.write_text("from __future__ import annotations\ndef f(x: list[int]):\n    if (n := len(x)) > 1:\n"
                    "        return n\n    with (open(x)) as f, open(x):\n        pass\n    cache = {}\n"
                    "    return cache.get(1)\n")
    assert offences(str(good)) == []
