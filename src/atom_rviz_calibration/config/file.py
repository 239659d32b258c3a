"""Load, validate, edit and save the calibration ``config.yml`` (ATOM version 3, and version 2).

Pure Python (ruamel.yaml round-trip mode); never imports rospy.

Normalised data (``CalibrationConfig.data``, the contract every other module uses) is a plain
dict in the version-3 form with these keys, always present:

=============================  ==================================================================
``version``                    int, 2 or 3 (as the file says; a file without ``version`` and with a
                               singular ``calibration_pattern`` is version 2, else version 3)
``description_file``           str, as written
``description_path``           str, absolute (resolved, see :func:`resolve_path`), or None
``bag_file`` / ``bag_path``    str as written / resolved absolute path; None when not set
``world_link``                 str
``anchored_sensor``            str or None (``""`` in the file means None)
``max_duration_between_msgs``  float, **seconds**. Version-3 files state seconds; version-2 files
                               (ATOM's older configs) state **milliseconds**, which are divided by
                               1000 here and multiplied back when saving.
``package_name``               str or None
``sensors``                    ``{name: {link, parent_link, child_link, topic_name, modality,
                               throttle}}``; modality is one of rgb, depth, lidar3d, lidar2d
                               (inferred when the file has none), throttle a float (Hz) or None
``calibration_patterns``       ``{name: {link, parent_link, fixed, pattern_type, dictionary,
                               mesh_file, border_size {x, y} (m), dimension {x, y} (inner corners,
                               int), size (m), inner_size (m or None)}}``; a version-2 file's single
                               ``calibration_pattern`` becomes ``"pattern_1"``
``additional_tfs`` / ``joints``  dicts, as written (empty when absent)
=============================  ==================================================================

A value that has a problem is kept as written (None when missing); ``cfg.problems`` says which.
"""
import copy
import difflib
import io
import os
import re
from dataclasses import dataclass, field
from typing import Any, Callable, List, Optional

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, MarkedYAMLFutureWarning, YAMLError
from ruamel.yaml.scalarstring import DoubleQuotedScalarString, SingleQuotedScalarString

from .limits import MAX_DEPTH, shape_problem, text_shape_problem
from .paths import find_package, resolve_path
from .schema import V2_PATTERN_NAME, plain
from .crosscheck import check, validate
from ..errors import ConfigError, Problem
from ..fileio import atomic_write_bytes

__all__ = ["CalibrationConfig", "load_config", "save_config", "apply_changes", "resolve_path",
           "validate", "find_package", "find_package_config", "dump_yaml"]


def _yaml(indent=(2, 2, 0)):
    yaml = YAML()  # round-trip: keeps comments, key order, flow style and quotes
    yaml.preserve_quotes = True
    yaml.width = 4096  # never re-wrap the user's long strings
    yaml.indent(mapping=indent[0], sequence=indent[1], offset=indent[2])
    return yaml


@dataclass
class CalibrationConfig:
    """A loaded config.yml.

    Attributes
    ----------
    path : str
        Absolute path of the file.
    raw : ruamel.yaml.comments.CommentedMap
        The file as parsed (round-trip), saved back by :func:`save_config`.
    data : dict
        Normalised plain-Python data (see the module docstring).
    problems : list of Problem
        Validation problems (loading does not raise on them; :meth:`check` does).
    """

    path: str
    raw: Any
    data: dict
    problems: List[Problem] = field(default_factory=list)
    indent: tuple = (2, 2, 0)
    msg_type_lookup: Optional[Callable] = None
    package_resolver: Optional[Callable] = None
    links: Optional[set] = None
    text: str = ""  # the file as read, so unchanged lines are written back byte for byte

    @property
    def version(self):
        """int: 2 or 3."""
        return self.data["version"]

    @property
    def singular_pattern(self):
        """bool: True for a version-2 file with one ``calibration_pattern`` (kept that way on save)."""
        return "calibration_pattern" in self.raw and "calibration_patterns" not in self.raw

    def check(self):
        """Raise :class:`ConfigError` listing every problem, if there is any."""
        if self.problems:
            raise ConfigError(self.problems)
        return self


def _guess_indent(text):
    """``(mapping, sequence, offset)`` indentation of a YAML text, so saving keeps its layout.

    Mapping indent: the smallest step from a ``key:`` line to the deeper line that follows it;
    sequence offset: how far a block ``- `` sits right of its parent key.
    """
    mapping, offset = None, None
    lines = [(len(l) - len(l.lstrip(" ")), l.strip()) for l in text.splitlines()]
    lines = [(i, l) for i, l in lines if l and not l.startswith("#")]
    for (ind, line), (nxt, next_line) in zip(lines, lines[1:]):
        if not line.endswith(":") or nxt <= ind:
            continue
        if next_line.startswith("- "):
            offset = nxt - ind if offset is None else min(offset, nxt - ind)
        else:
            mapping = nxt - ind if mapping is None else min(mapping, nxt - ind)
    mapping = mapping or 2
    offset = offset or 0
    return mapping, max(mapping, offset + 2), offset


def _parse(text, path):
    shape = text_shape_problem(text)
    if shape:
        raise ConfigError(Problem(path, f"not a calibration config: the YAML {shape}"))
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise ConfigError(Problem(path, f"invalid YAML at line {line}: the file holds a NUL character"))
    try:
        raw = _yaml().load(text)
    except (MarkedYAMLError, MarkedYAMLFutureWarning) as exc:  # ruamel.yaml < 0.17: duplicate keys are the latter
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        raise ConfigError(Problem(path, f"invalid YAML at {where}{exc.problem or exc}")) from None
    except YAMLError as exc:
        raise ConfigError(Problem(path, f"invalid YAML: {exc}")) from None
    except RecursionError:
        raise ConfigError(Problem(path, f"invalid YAML: nested more than {MAX_DEPTH} levels deep")) from None
    except Exception as exc:  # noqa: BLE001 - ruamel fails on some tagged values with its own errors
        raise ConfigError(Problem(path, f"invalid YAML: the parser could not read it ({type(exc).__name__}: "
                                        f"{str(exc)[:200]}); check tags such as !!float and quoting")) from None
    shape = shape_problem(raw)
    if shape:
        raise ConfigError(Problem(path, f"not a calibration config: the YAML {shape}"))
    if raw is None:
        raise ConfigError(Problem(path, "the file is empty; expected a calibration config mapping"))
    if not isinstance(raw, CommentedMap):
        raise ConfigError(Problem(path, f"expected a mapping at the top level, got {type(raw).__name__}"))
    return raw, _guess_indent(text)


def load_config(path, msg_type_lookup=None, package_resolver=None, links=None):
    """Read and validate a config.yml (version 2 or 3).

    Parameters
    ----------
    path : str
        The config file.
    msg_type_lookup : callable, optional
        ``topic -> "sensor_msgs/Image" | "sensor_msgs/PointCloud2" | ... | None``, tried first to
        infer a sensor's missing modality (ROS nodes pass one that asks the master).
    package_resolver : callable, optional
        ``pkg -> folder or None`` for ``package://`` paths; default rospkg.
    links : set of str, optional
        Link names of the robot description, if the caller has them (else read from the file).

    Returns
    -------
    CalibrationConfig
        With ``problems`` filled; validation problems do not raise.

    Raises
    ------
    ConfigError
        The file cannot be read, is not YAML (the message names the file and line), is empty
        or is not a mapping.
    """
    path = os.path.abspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(Problem(path, f"cannot read the config file: {exc}")) from None
    raw, indent = _parse(text, path)
    data, problems = check(raw, links, os.path.dirname(path), msg_type_lookup, package_resolver)
    return CalibrationConfig(path, raw, data, problems, indent, msg_type_lookup, package_resolver, links,
                             text)


def find_package_config(package, package_resolver=None):
    """``<package folder>/calibration/config.yml`` of ROS package ``package``.

    Raises
    ------
    ConfigError
        The package is not found, or has no calibration/config.yml.
    """
    folder = (package_resolver or find_package)(package)
    if not folder:
        raise ConfigError(Problem("package", f"ROS package '{package}' not found"))
    path = os.path.join(folder, "calibration", "config.yml")
    if not os.path.isfile(path):
        raise ConfigError(Problem("package", f"ROS package '{package}' has no calibration/config.yml "
                                             f"(looked for {path})"))
    return path


def _to_yaml_value(value, old):
    """A JSON-ish value as a ruamel node, in the style of the value it replaces."""
    if isinstance(value, dict):
        node = CommentedMap((k, _to_yaml_value(v, None)) for k, v in value.items())
        if all(not isinstance(v, (dict, list)) for v in value.values()):
            node.fa.set_flow_style()
        return node
    if isinstance(value, (list, tuple)):
        node = CommentedSeq(_to_yaml_value(v, None) for v in value)
        if all(not isinstance(v, (dict, list)) for v in value):
            node.fa.set_flow_style()
        return node
    quoted = isinstance(old, (DoubleQuotedScalarString, SingleQuotedScalarString))
    if value is None and quoted:
        return type(old)("")
    if isinstance(value, str) and quoted:
        return type(old)(value)
    if isinstance(value, float) and isinstance(old, int) and not isinstance(old, bool) \
            and value.is_integer():
        return int(value)
    return value


def _set(node, key, value):
    old = node.get(key)
    if isinstance(value, dict) and isinstance(old, CommentedMap):  # edit in place: keep comments
        for k in [k for k in old if k not in value]:
            del old[k]
        for k, v in value.items():
            _set(old, k, v)
        return
    node[key] = _to_yaml_value(value, old)


def _file_parts(dotted, value, version, singular):
    """Map a normalised dotted key (and value) to the file's own form."""
    parts = str(dotted).split(".")
    if not all(parts) or len(parts) > MAX_DEPTH:
        raise ConfigError(Problem(str(dotted)[:80], "not a dotted key such as 'sensors.cam.topic_name'"))
    if parts[0] in ("description_path", "bag_path"):
        raise ConfigError(Problem(dotted, f"is derived; change {parts[0][:-5]}_file instead"))
    if singular and parts[0] == "calibration_patterns":
        if len(parts) == 1:
            if not isinstance(value, dict) or set(value) != {V2_PATTERN_NAME}:
                raise ConfigError(Problem(dotted, f"this version-2 file holds one pattern, "
                                                  f"'{V2_PATTERN_NAME}'"))
            value = value[V2_PATTERN_NAME]
        elif parts[1] != V2_PATTERN_NAME:
            raise ConfigError(Problem(dotted, f"this version-2 file holds one pattern, "
                                              f"'{V2_PATTERN_NAME}', not '{parts[1]}'"))
        parts = ["calibration_pattern"] + parts[2:]
    if parts == ["max_duration_between_msgs"] and version == 2 and isinstance(value, (int, float)) \
            and not isinstance(value, bool):
        value = value * 1000.0  # changes are in seconds; version-2 files hold milliseconds
    return parts, value


#: The named collections whose entries a change may add (a mapping) or remove (``None``).
REMOVABLE = ("sensors", "calibration_patterns", "additional_tfs", "joints")


def _remove_entry(raw, dotted, parts):
    section, name = parts
    entries = raw.get(section)
    if not isinstance(entries, dict) or name not in entries:
        have = ", ".join(map(str, entries)) if isinstance(entries, dict) and entries else "none"
        raise ConfigError(Problem(dotted, f"there is no '{name}' in {section} to remove (have: {have})"))
    del entries[name]


def apply_changes(raw, changes, version=3, singular=False):
    """Apply ``{dotted_key: value}`` (normalised keys, seconds) onto a round-trip mapping in place.

    Missing intermediate mappings are created; existing comments, key order and quoting are kept.
    A whole entry of a named collection (``sensors.<name>``, ``calibration_patterns.<name>``,
    ``additional_tfs.<name>``, ``joints.<name>``) set to ``None`` is removed; set to a mapping it is
    added (or replaced). Either is then validated like any other change.
    For a version-2 file (``singular=True``) ``calibration_patterns.pattern_1.<k>`` is written to
    ``calibration_pattern.<k>`` and ``max_duration_between_msgs`` is converted to milliseconds.

    Raises
    ------
    ConfigError
        A key that cannot be applied (it names the key).
    """
    for dotted, value in (changes or {}).items():
        parts, value = _file_parts(dotted, value, version, singular)
        if value is None and len(parts) == 2 and parts[0] in REMOVABLE:
            _remove_entry(raw, dotted, parts)
            continue
        node = raw
        for i, part in enumerate(parts[:-1]):
            child = node.get(part)
            if child is None:
                child = node[part] = CommentedMap()
            elif not isinstance(child, dict):
                raise ConfigError(Problem(dotted, f"'{'.'.join(parts[:i + 1])}' is {child!r}, "
                                                  "not a mapping"))
            node = child
        _set(node, parts[-1], value)
    return raw


def dump_yaml(raw, indent=(2, 2, 0)):
    """The round-trip mapping as YAML text."""
    out = io.StringIO()
    _yaml(indent).dump(raw, out)
    return out.getvalue()


_LOOSE = re.compile(r"(?<=[{\[])[ \t]+|[ \t]+(?=[}\]])|[ \t]+(?=#)")


def _keep_unchanged_lines(original, dumped, raw):
    """``dumped`` with every line that only differs from ``original`` in ruamel's re-spacing
    (``{ x: 1 }`` -> ``{x: 1}``, comment columns) replaced by the original line.

    The result is re-parsed and used only if it holds exactly the same data, so this can never
    change a value; otherwise ``dumped`` is returned as is.
    """
    if not original:
        return dumped
    old, new = original.splitlines(keepends=True), dumped.splitlines(keepends=True)
    matcher = difflib.SequenceMatcher(None, [_LOOSE.sub("", l) for l in old],
                                      [_LOOSE.sub("", l) for l in new], autojunk=False)
    out = []
    for op, i1, i2, j1, j2 in matcher.get_opcodes():
        out.extend(old[i1:i2] if op == "equal" else new[j1:j2])
    text = "".join(out)
    try:
        same = YAML(typ="safe").load(text) == plain(raw)  # libyaml: fast, plain types
    except Exception:  # noqa: BLE001 - any failure to re-read it: keep ruamel's own dump
        same = False
    return text if same else dumped


def save_config(cfg, path=None, changes=None):
    """Apply changes, validate, and write the config atomically.

    Parameters
    ----------
    cfg : CalibrationConfig
        As loaded; updated in place (``raw``, ``data``, ``problems``, ``path``) on success only.
    path : str, optional
        Destination; default ``cfg.path``. Relative paths in the file are checked against its folder.
    changes : dict, optional
        ``{dotted_key: value}`` in the normalised form (see :func:`apply_changes`).

    Returns
    -------
    str
        The absolute path written.

    Raises
    ------
    ConfigError
        A change cannot be applied, or the result is invalid (every problem listed). Nothing is
        written then; the existing file is never truncated (temp file + fsync + ``os.replace``).
    """
    target = os.path.abspath(path or cfg.path)
    raw = copy.deepcopy(cfg.raw)
    apply_changes(raw, changes, cfg.data.get("version", 3), cfg.singular_pattern)
    shape = shape_problem(raw)
    if shape:
        raise ConfigError(Problem(target, f"the changed config {shape}"))
    data, problems = check(raw, cfg.links, os.path.dirname(target), cfg.msg_type_lookup,
                           cfg.package_resolver)
    if problems:
        raise ConfigError(problems)
    text = _keep_unchanged_lines(cfg.text, dump_yaml(raw, cfg.indent), raw)
    mode = None
    if not os.path.exists(target) and os.path.exists(cfg.path):
        mode = os.stat(cfg.path).st_mode & 0o7777
    atomic_write_bytes(target, text.encode("utf-8"), mode=mode)
    cfg.raw, cfg.data, cfg.problems, cfg.path, cfg.text = raw, data, [], target, text
    return target
