"""Seeded input mutators and the entry points they drive (the fuzz test and ``bench/fuzz``).

Every entry point takes one mutated input and reports ``"accepted"`` or ``"refused"`` (a typed
:class:`AtomError` / exit code 2 with a message). Anything else is a failure, with its detail:
``"traceback"`` (an exception escaped, or a command answered "internal error") or ``"broken"``
(a promise was not kept: a refused save changed the file, no ``-rf`` file, no JSON reply, ...).

Everything runs in-process (no subprocess per case) and is seeded: case ``i`` of entry point
``e`` with seed ``s`` is always the same input.
"""
import contextlib
import copy
import io
import json
import os

ACCEPTED, REFUSED, TRACEBACK, BROKEN = "accepted", "refused", "traceback", "broken"
OUTCOMES = (ACCEPTED, REFUSED, TRACEBACK, BROKEN)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the package
DEMO_URDF = os.path.join(ROOT, "demo", "urdf", "demo_robot.urdf")

# ------------------------------------------------------------------------------ values
EVIL = (None, True, False, 0, -1, 1, 2, 0.5, -0.0, 1e-320, 1e308, -1e308, float("nan"), float("inf"),
        float("-inf"), 10 ** 30, -(10 ** 30), "", " ", "abc", "\x00", "a\x00b", "../../etc/passwd",
        "/x;touch y", "$(rm -rf /)", "~", "1", "nan", "true", "é€\u202e", "x" * 5000, [], {}, [1], [[]],
        {"a": 1}, {"x": 1, "y": 2}, [None], ["a", 1, None], {"": None}, {"x": {"y": {"z": []}}})

YAML_SNIPPETS = ("!!binary aGVsbG8=", "!!set {a, b}", "!!python/name:os.system",
                 "!!python/object/apply:os.system ['ls']",
                 "2001-12-14t21:59:43.10-05:00", "2002-12-14", "!!float nan", "!!float .inf", "!!float -.inf",
                 ".nan", "!!int 0x1F", "0o17", "1_000", "!!omap [a: 1, b: 2]", "!!pairs [a: 1]", "&a [1, 2]",
                 "*undefined_alias", "!!str", "!custom 1", "!!null", "~", "null", "yes", "on", "[", "{",
                 "'unterminated", "\"\\x00\"", "\t", "{? [a, b]: c}", "[[[[[[[[[[]]]]]]]]]]", "!!timestamp 2001-12-14",
                 "!!bool maybe", "!!int 1.5", "- a", "1e999", "-1e999", "!!float 1e-320", "\"\\uD800\"", "@x", "`x")


def _typo(rng, text):
    text = str(text)
    if len(text) < 2:
        return text + "x"
    i = rng.randrange(len(text) - 1)
    return text[:i] + text[i + 1] + text[i] + text[i + 2:]


def deep(rng, depth=None):
    """A list (or dict) nested ``depth`` levels (default 3 000 to 5 000: past Python's recursion limit)."""
    depth = depth or rng.randrange(3000, 5000)
    value = []
    for _ in range(depth):
        value = [value] if rng.random() < 0.7 else {"k": value}
    return value


def evil(rng, old=None):
    """A hostile replacement for ``old``: a value of another type, a bad number, a strange string."""
    r = rng.random()
    if isinstance(old, bool) or not isinstance(old, (int, float, str, list, dict)) or r < 0.45:
        return copy.deepcopy(rng.choice(EVIL))
    if isinstance(old, (int, float)):
        return rng.choice((-old, old * 1e6, old / 1e6, old + 0.5, 0, -1, float("nan"), float("inf"), 1e-320,
                           str(old), [old], True, int(old) if old == old and abs(old) < 1e300 else 0))
    if isinstance(old, str):
        return rng.choice((old + "x", _typo(rng, old), old.upper(), "", old + "\x00", old * 200, " " + old,
                           "/" + old, old + "/", old.replace("_", "-"), "../" + old, [old], 1))
    if isinstance(old, list):
        if old and r < 0.8:
            cut = copy.deepcopy(old)
            rng.shuffle(cut)
            return rng.choice((cut[:1], cut[:-1], cut + cut, cut + [rng.choice(EVIL)], [cut], []))
        return rng.choice(([], [old], {"0": old}, len(old)))
    if old and r < 0.8:
        new = copy.deepcopy(old)
        key = rng.choice(list(new))
        choice = rng.randrange(3)
        if choice == 0:
            new[_typo(rng, key)] = new.pop(key)
        elif choice == 1:
            del new[key]
        else:
            new[key + "_extra"] = rng.choice(EVIL)
        return new
    return rng.choice(({}, [old], list(old)))


def _walk(rng, tree, stop=0.3):
    """(container, key) of a random node of a JSON-like tree, biased towards the upper levels."""
    parent, key, node = None, None, tree
    while isinstance(node, (dict, list)) and node and (parent is None or rng.random() > stop):
        parent, key = node, (rng.choice(list(node)) if isinstance(node, dict) else rng.randrange(len(node)))
        node = parent[key]
    return parent, key


def fast_copy(tree):
    """A deep copy of a JSON tree (through the C JSON coder: ten times faster than copy.deepcopy)."""
    try:
        return json.loads(json.dumps(tree))
    except (TypeError, ValueError, RecursionError):
        return copy.deepcopy(tree)


def mutate_tree(rng, tree, n=None):
    """A copy of ``tree`` with 1-3 random mutations (replace, delete, rename, wrap, nest deep)."""
    tree = fast_copy(tree)
    for _ in range(n or rng.choice((1, 1, 1, 2, 3))):
        parent, key = _walk(rng, tree)
        if parent is None:
            return evil(rng, tree)
        op = rng.random()
        if op < 0.6:
            parent[key] = evil(rng, parent[key])
        elif op < 0.75:
            del parent[key]
        elif op < 0.85 and isinstance(parent, dict):
            parent[_typo(rng, key)] = parent.pop(key)
        elif op < 0.97:
            parent[key] = rng.choice(([parent[key]], {"x": parent[key]}, str(parent[key])[:80]))
        else:  # last: nothing may copy the tree after this (copy.deepcopy recurses)
            parent[key] = deep(rng)
            return tree
    return tree


def mutate_text(rng, text):
    """Text-level damage: truncation, flipped / inserted characters, a NUL, a BOM, non-UTF-8 bytes."""
    r = rng.random()
    if not text:
        return "\x00"
    i = rng.randrange(len(text))
    if r < 0.3:
        return text[:i]
    if r < 0.55:
        return text[:i] + rng.choice("{}[]:,\"'\\\n\t#&*!|>%@`\x00\x7f\ufeff") + text[i + 1:]
    if r < 0.7:
        return "\ufeff" + text if rng.random() < 0.5 else text + rng.choice(("\n}", "\n- x", "\n:", "\x00"))
    if r < 0.85:
        j = rng.randrange(len(text))
        return text[:min(i, j)] + text[max(i, j):]
    return text[:i] + "\udcff" + text[i:]  # written with surrogateescape: an invalid UTF-8 byte


PCD_VALUES = ("-1", "0", "abc", "1e9", "F F F", "4 4", "", "ascii", "binary_compressed", "99999999999", "x y", "U 8")


def mutate_pcd(rng, blob):
    """A damaged binary PCD: truncated, a header line's values replaced, or ascii data that is not numbers."""
    end = blob.index(b"DATA binary\n") + len(b"DATA binary\n")
    lines = blob[:end].decode("ascii").splitlines()
    r = rng.random()
    if r < 0.3:
        return blob[:rng.randrange(len(blob))]
    if r < 0.7:
        k = rng.randrange(len(lines))
        lines[k] = lines[k].split(" ")[0] + " " + rng.choice(PCD_VALUES)
        return ("\n".join(lines) + "\n").encode() + blob[end:]
    lines[-1] = "DATA ascii"
    return ("\n".join(lines) + "\n").encode() + rng.choice((b"1 2 3\n", b"a b c\n", b"1 2\n3 4 5 6\n", b"\x00\xff"))


def yaml_tag_text(rng, text):
    """Replace one ``key: value`` line's value with a YAML tag, timestamp, alias or broken flow."""
    lines = text.splitlines()
    spots = [n for n, line in enumerate(lines) if ":" in line and not line.lstrip().startswith("#")]
    if not spots:
        return text
    n = rng.choice(spots)
    key = lines[n].split(":", 1)[0]
    lines[n] = f"{key}: {rng.choice(YAML_SNIPPETS)}"
    return "\n".join(lines) + "\n"


def write_text(path, text):
    with open(path, "w", encoding="utf-8", errors="surrogateescape") as f:
        f.write(text)


def dump_json(tree):
    try:
        return json.dumps(tree)
    except (RecursionError, ValueError):  # deeper than json can write: build the text by hand
        return "[" * 5000 + "]" * 5000


def dump_yaml_tree(tree):
    """YAML text of a plain tree (flow style for deep values, which a YAML dumper cannot write)."""
    from ruamel.yaml import YAML
    yaml = YAML(typ="safe", pure=True)
    yaml.default_flow_style = False
    out = io.StringIO()
    try:
        yaml.dump(tree, out)
        return out.getvalue()
    except Exception:  # noqa: BLE001 - too deep, or a value the dumper refuses: still YAML text
        return "a: " + "[" * 4000 + "]" * 4000 + "\n"


def _file_bytes(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError:
        return None


@contextlib.contextmanager
def quiet():
    """Capture stdout / stderr of an in-process command; yields ``(out, err)`` StringIOs."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        yield out, err


class Broken(Exception):
    """An entry point did not keep one of its promises (the message says which)."""


def _no_trace(*texts):
    for text in texts:
        if "Traceback (most recent call last)" in text:
            raise Broken("printed a traceback:\n" + text[-2000:])


# ------------------------------------------------------------------------------ generated inputs
def random_changes(rng):
    """A config_tool save request: dotted keys (some hostile) with hostile values, sometimes broken JSON."""
    keys = ["max_duration_between_msgs", "world_link", "sensors.hand_camera.topic_name", "sensors.lidar3d",
            "sensors.lidar2d.throttle", "calibration_patterns.pattern_1.size", "calibration_patterns",
            "calibration_patterns.pattern_1.border_size", "calibration_patterns.pattern_1.dimension.x",
            "anchored_sensor", "description_file", "description_path", "additional_tfs.ee.parent_link",
            "sensors", "", ".", "a..b", "sensors.hand_camera.link.x", "version", "joints.j1"]
    changes = {}
    for _ in range(rng.choice((1, 1, 2, 3))):
        key = rng.choice(keys)
        key = key if rng.random() < 0.7 else evil(rng, key)
        changes[key if isinstance(key, str) else str(key)[:50]] = evil(rng, rng.choice((1.0, "x", {"a": 1})))
    request = {"changes": changes}
    r = rng.random()
    if r < 0.1:
        request = evil(rng, request)
    elif r < 0.15:
        request = {"changes": deep(rng)}
    text = dump_json(request)
    return mutate_text(rng, text) if rng.random() < 0.1 else text


SELECTION_WORDS = ("lambda", "name", "x", ":", "int(name)", "int(x)", "<", "<=", ">", "==", "!=", "in", "not",
                   "and", "or", "+", "-", "*", "//", "%", "(", ")", "[", "]", ",", "range(0, 4)", "'000'",
                   "'hand_camera'",
                   "0", "1", "3", "-2", "1.5", "1e309", "!", "0-2", "5-1", "all", "lidar3d", "__import__('os')",
                   "name.upper()", "name[0]", "eval", "\x00", "'\\x00'", "lambda:", "**", "...", "f'{name}'")


def random_selection(rng):
    """A -csf / -ssf text: accepted forms, word salad, and very long operator chains."""
    r = rng.random()
    if r < 0.05:  # far past any recursion limit: a long chain of one operator
        op = rng.choice(("+", "-", "not ", "(", "or", "<", ","))
        n = rng.randrange(60, 800) if rng.random() < 0.5 else rng.randrange(1000, 60001)  # under / over the cap
        if op == "(":
            return "lambda name: " + "(" * n + "1" + ")" * n
        if op in ("-", "not "):
            return "lambda name: int(name) < " + op * n + "1"
        if op == ",":
            return ",".join(str(i % 7) for i in range(n))
        return "lambda name: " + f" {op} ".join(["int(name)"] * n)
    if r < 0.25:
        return rng.choice(("lambda name: int(name) < 2", "0-2,!1", "lambda name: name in ['000', '003']",
                           "lambda name: int(name) in range(0, 4, 2)", "hand_camera,lidar3d", "!lidar2d"))
    words = [rng.choice(SELECTION_WORDS) for _ in range(rng.randrange(1, 12))]
    text = " ".join(words)
    if rng.random() < 0.5:
        text = "lambda name: " + text
    return text


def random_argv(rng, names):
    """A calibrate command line of flags from ``names`` with hostile values."""
    values = ["nan", "inf", "-inf", "0", "-1", "1", "1e-320", "1e309", "0.5", "abc", "", "/", "/tmp", ".", "x.json",
              "d.json", "--", "-", "1" * 400, "\x00", "lambda name: 1", "huber", "range", "-json"]
    argv = ["-json", "d.json"] if rng.random() < 0.8 else []
    for _ in range(rng.randrange(0, 5)):
        argv.append(rng.choice(names))
        argv += [rng.choice(values) for _ in range(rng.choice((0, 1, 1, 2)))]
    return argv
