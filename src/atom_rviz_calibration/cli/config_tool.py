"""``config_tool``: load / validate / save / find a config.yml, answering with ONE JSON object.

The RViz panel runs it as a child process (no shell) and parses stdout; nothing else is ever
printed there (diagnostics go to stderr). Commands::

    config_tool load PATH        {"ok": true, "path", "version", "config", "problems": [{key, message}]}
    config_tool validate PATH    same as load (problems are not fatal: exit 0)
    config_tool save PATH        stdin {"changes": {dotted_key: value}} (normalised keys, seconds)
                                 -> {"ok": true, "path", "version", "config", "problems": []}
                                 invalid -> {"ok": false, "error", "problems": [...]}, exit 1,
                                 nothing written
    config_tool find PACKAGE     {"ok": true, "path": "<pkg>/calibration/config.yml"}
    config_tool schema           {"ok": true, "modalities": [...], "pattern_types": [...],
                                  "dictionaries": [...]} (the lists a config editor offers)
    config_tool links PATH       {"ok": true, "links": [...], "joints": [{name, parent, child, type}]}
                                 of the config's robot description
    config_tool target PATH [--out DIR] [--dpi 300]
                                 {"ok": true, "targets": [{name, type, pdf, png, width_mm, height_mm,
                                  paper, dpi, caption}]}: every pattern at true scale (default DIR:
                                  the config's folder)

``save`` adds a sensor (or pattern, additional transform, joint) given as a whole mapping
(``"sensors.new_cam": {...}``) and removes one set to null (``"sensors.old_cam": null``); the
result is validated like any other change.

Exit codes: 0 success, 1 invalid config on save, 2 unreadable / unparsable input, unknown package,
bad arguments, 3 internal error. Failures are ``{"ok": false, "error": "..."}``.
"""
import argparse
import contextlib
import json
import math
import os
import sys
import traceback

from ..config import MAX_DEPTH, find_package_config, load_config, save_config, schema_lists, shape_problem
from ..errors import AtomError, ConfigError

__all__ = ["main", "run"]


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # never print usage to stdout or exit behind our back
        raise _UsageError(f"{message} ({self.format_usage().strip()})")


def _parser():
    parser = _Parser(prog="config_tool", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, what in (("load", "PATH"), ("validate", "PATH"), ("save", "PATH"), ("find", "PACKAGE")):
        sub.add_parser(name).add_argument("target", metavar=what)
    sub.add_parser("schema")
    sub.add_parser("links").add_argument("target", metavar="PATH")
    t = sub.add_parser("target")
    t.add_argument("target", metavar="PATH")
    t.add_argument("--out", default=None, metavar="DIR")
    t.add_argument("--dpi", default=300, type=int)
    return parser


def _links(cfg):
    """The description's links and joints (exit 2 when it cannot be read)."""
    from ..geometry import load_description  # noqa: PLC0415
    robot = load_description(cfg.data)[0]
    joints = [{"name": j.name, "parent": j.parent, "child": j.child, "type": j.type} for j in robot.joints.values()]
    return {"ok": True, "path": cfg.path, "links": list(robot.links), "joints": joints}


def _targets(cfg, out, dpi):
    from ..config.target import write_target  # noqa: PLC0415
    from ..geometry import Pattern  # noqa: PLC0415
    patterns = cfg.data.get("calibration_patterns") or {}
    if not patterns:
        raise _UsageError(f"{cfg.path}: calibration_patterns: no pattern to print")
    bad = [p for p in cfg.problems if p.key.startswith("calibration_patterns")]
    if bad:
        raise _UsageError(f"{cfg.path}: fix the pattern first: {bad[0].key}: {bad[0].message}")
    folder = out or os.path.dirname(os.path.abspath(cfg.path))
    return {"ok": True, "targets": [write_target(Pattern(p, n), n, folder, dpi) for n, p in patterns.items()]}


def _jsonable(value, depth=0):
    """The reply as plain JSON: NaN / inf as text (a config may hold .nan, already reported as a
    problem), and values YAML tags made (binary, sets, timestamps, tagged scalars) as their text."""
    if depth > MAX_DEPTH + 4:
        return "..."
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, dict):
        return {str(k): _jsonable(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, depth + 1) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return "!!binary " + value[:60].hex()
    if isinstance(value, (set, frozenset)) or type(value).__name__ == "CommentedSet":
        return sorted(str(v) for v in value)
    tag = getattr(getattr(value, "tag", None), "value", None)
    text = getattr(value, "value", None)
    if isinstance(tag, str):
        return f"{tag} {text}" if text is not None else tag
    return str(value)


def _loaded(cfg):
    return {"ok": True, "path": cfg.path, "version": cfg.version, "config": cfg.data,
            "problems": [p.as_dict() for p in cfg.problems]}


def _read_changes(stdin):
    try:
        request = json.load(stdin)
    except RecursionError:
        raise _UsageError(f"stdin is nested more than {MAX_DEPTH} levels deep") from None
    except ValueError as exc:  # JSONDecodeError, and UnicodeDecodeError of a non-UTF-8 stdin
        raise _UsageError(f"stdin is not JSON: {exc}") from None
    if not isinstance(request, dict) or not isinstance(request.get("changes", {}), dict):
        raise _UsageError('stdin must be {"changes": {"dotted.key": value, ...}}')
    shape = shape_problem(request)
    if shape:
        raise _UsageError(f"stdin {shape}")
    return request.get("changes", {})


def run(argv, stdin=None):
    """Execute one command; return ``(exit_code, reply_dict)``. Never raises on bad input."""
    code, reply = _run(argv, stdin)
    return code, _jsonable(reply)


def _run(argv, stdin):
    try:
        args = _parser().parse_args(argv)
        if args.command == "schema":
            return 0, dict({"ok": True}, **schema_lists())
        if args.command == "find":
            try:
                return 0, {"ok": True, "path": find_package_config(args.target)}
            except ConfigError as exc:
                return 2, {"ok": False, "error": "; ".join(p.message for p in exc.problems)}
        if args.command in ("load", "validate"):
            return 0, _loaded(load_config(args.target))
        if args.command == "links":
            return 0, _links(load_config(args.target))
        if args.command == "target":
            return 0, _targets(load_config(args.target), args.out, args.dpi)
        changes = _read_changes(stdin if stdin is not None else sys.stdin)
        cfg = load_config(args.target)
    except (ConfigError, _UsageError) as exc:
        return 2, {"ok": False, "error": str(exc)}
    except (AtomError, ValueError) as exc:  # a description that does not parse, a bad --dpi
        return 2, {"ok": False, "error": str(exc)}
    except OSError as exc:
        return 2, {"ok": False, "error": f"cannot write: {exc}"}
    try:
        save_config(cfg, changes=changes)
    except ConfigError as exc:
        return 1, {"ok": False, "error": str(exc), "problems": [p.as_dict() for p in exc.problems]}
    except OSError as exc:
        return 2, {"ok": False, "error": f"{cfg.path}: cannot write: {exc}"}
    return 0, _loaded(cfg)


def main(argv=None):
    """Command-line entry point (scripts/config_tool). Prints one JSON object; returns via exit."""
    out = sys.stdout
    with contextlib.redirect_stdout(sys.stderr):  # stray prints (xacro, ...) must not reach stdout
        try:
            code, reply = run(sys.argv[1:] if argv is None else argv)
            text = json.dumps(reply, allow_nan=False)
        except Exception as exc:  # a bug: still answer in JSON, with the trace on stderr
            traceback.print_exc()
            code, text = 3, json.dumps({"ok": False, "error": f"internal error: {type(exc).__name__}: {exc}"})
    out.write(text + "\n")
    out.flush()
    sys.exit(code)


if __name__ == "__main__":  # python3 -m atom_rviz_calibration.cli.config_tool
    main()
