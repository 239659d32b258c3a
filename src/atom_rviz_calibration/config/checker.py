"""Reading values out of a parsed config while collecting every problem (the config's checks share it)."""
import datetime
import difflib
import math

from ..errors import Problem
from .names import frame_problem, topic_problem

__all__ = ["Checker", "describe", "suggest", "is_number", "is_finite"]


def _kind(value):
    """What a value is, in words (YAML tags named, so a person knows what to change)."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, (bytes, bytearray)):
        return "binary data (a !!binary value)"
    if isinstance(value, (datetime.date, datetime.time)):
        return "a date/time (YAML reads an unquoted date as a timestamp: quote it to mean text)"
    if isinstance(value, (set, frozenset)) or type(value).__name__ == "CommentedSet":
        return "a set (a !!set value)"
    tag = getattr(getattr(value, "tag", None), "value", None) or getattr(value, "tag", None)
    if isinstance(tag, str) and tag:
        return f"a value tagged {tag} (tags other than the plain types are not accepted)"
    return f"a {type(value).__name__}"


def describe(value, limit=60):
    """``repr`` of a value (shortened to ``limit`` characters) and its kind, for a message."""
    if value is None:
        return "nothing"
    try:
        text = repr(value)
    except (RecursionError, ValueError, TypeError):  # nested too deeply, or a broken object
        text = "..."
    if len(text) > limit:
        text = text[:limit - 3] + "..."
    return f"{text} ({_kind(value)})"


def suggest(word, choices):
    """`` (did you mean 'x'?)`` for the choice closest to ``word``, or "" when none is close."""
    close = difflib.get_close_matches(str(word)[:200], [str(c) for c in choices], n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def is_number(v):
    """int or float, not bool."""
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def is_finite(v):
    """A finite int or float (not bool); an int too large for a float is not."""
    if not is_number(v):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


class Checker:
    """Collects problems while reading values out of one mapping."""

    def __init__(self, problems):
        self.problems = problems

    def add(self, key, message):
        self.problems.append(Problem(key, message))

    def unknown(self, mapping, allowed, prefix):
        for k in mapping:
            if k not in allowed:
                self.add(f"{prefix}{k}", f"unknown key{suggest(k, allowed)}; expected one of: "
                                         + ", ".join(a for a in allowed if a != "calibration_pattern"))

    def string(self, mapping, name, key, required=True):
        """Non-empty string, or None when absent/empty and not required."""
        value = mapping.get(name)
        if value is None or value == "":
            if required:
                self.add(key, "missing required key; expected a non-empty string"
                         if name not in mapping else f"expected a non-empty string, got {describe(value)}")
            return None
        if not isinstance(value, str):
            self.add(key, f"expected a string, got {describe(value)}")
        elif "\x00" in value:
            self.add(key, f"{describe(value)} holds a NUL character")
        return value

    def topic(self, mapping, name, key):
        """A ROS topic name (see :func:`.names.topic_problem`)."""
        value = self.string(mapping, name, key)
        if isinstance(value, str) and "\x00" not in value:
            why = topic_problem(value)
            if why:
                self.add(key, why)
        return value

    def frame(self, mapping, name, key, required=True):
        """A TF frame / URDF link name (see :func:`.names.frame_problem`)."""
        value = self.string(mapping, name, key, required)
        if isinstance(value, str) and "\x00" not in value:
            why = frame_problem(value)
            if why:
                self.add(key, why)
        return value

    def number(self, mapping, name, key, required=True, minimum=None, strict=False):
        """Finite number (int or float, not bool) >= / > minimum; None when absent."""
        value = mapping.get(name)
        if value is None or value == "":
            if required:
                self.add(key, "missing required key; expected a number" if name not in mapping
                         else f"expected a number, got {describe(value)}")
            return None
        if not is_finite(value):
            self.add(key, f"expected a finite number, got {describe(value)}")
            return value
        if minimum is not None and (value <= minimum if strict else value < minimum):
            self.add(key, f"expected a number {'>' if strict else '>='} {minimum}, got {value}")
        return float(value)

    def mapping(self, parent, name, key, required=True):
        value = parent.get(name)
        if value is None:
            if required:
                self.add(key, "missing required key; expected a mapping")
            return {}
        if not isinstance(value, dict):
            self.add(key, f"expected a mapping, got {describe(value)}")
            return {}
        return value
