"""The ``calibration_patterns.<name>`` entries of a config.yml: types, ranges and the rules that tie
their values together (ChArUco border and marker count). Pure Python.
"""
from .checker import describe, is_finite, is_number, suggest

__all__ = ["ARUCO_DICTIONARIES", "PATTERN_KEYS", "MIN_LENGTH", "MAX_LENGTH", "MIN_CORNERS",
           "MAX_CORNERS", "dictionary_size", "check_pattern"]

# OpenCV's predefined ArUco dictionaries (cv2.aruco.DICT_*), in OpenCV's order; present in every
# OpenCV from 3.4 on, so a config valid here detects with the user's OpenCV.
ARUCO_DICTIONARIES = tuple(f"DICT_{s}X{s}_{n}" for s in (4, 5, 6, 7) for n in (50, 100, 250, 1000)) + (
    "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10",
    "DICT_APRILTAG_36h11")
_OTHER_SIZES = {"DICT_ARUCO_ORIGINAL": 1024, "DICT_APRILTAG_16h5": 30, "DICT_APRILTAG_25h9": 35,
                "DICT_APRILTAG_36h10": 2320, "DICT_APRILTAG_36h11": 587}
PATTERN_KEYS = ("link", "parent_link", "fixed", "pattern_type", "dictionary", "mesh_file",
                "border_size", "dimension", "size", "inner_size")
#: Lengths (size, inner_size, a non-zero border) in metres: below 0.1 mm nothing is detectable,
#: above 100 m nothing is a calibration board (and the LiDAR border sampling would explode).
MIN_LENGTH, MAX_LENGTH = 1e-4, 100.0
#: Inner corners per axis: OpenCV's chessboard detector needs at least 3, a ChArUco board 2.
MIN_CORNERS = {"chessboard": 3, "charuco": 2}
MAX_CORNERS = 1000


def dictionary_size(name):
    """Number of markers of an OpenCV ArUco dictionary name (``DICT_4X4_50`` -> 50)."""
    return _OTHER_SIZES.get(name) or int(name.rsplit("_", 1)[1])


def _length(c, value, key, allow_zero=False):
    """A length in metres within [MIN_LENGTH, MAX_LENGTH] (or exactly 0 when allowed); float or None."""
    if not is_finite(value):
        c.add(key, f"expected a finite number (metres), got {describe(value)}")
        return None
    if (value == 0 and allow_zero) or MIN_LENGTH <= value <= MAX_LENGTH:
        return float(value)
    low = "0 or " if allow_zero else ""
    c.add(key, f"expected {low}a length between {MIN_LENGTH:g} and {MAX_LENGTH:g} m, got {value!r}")
    return None


def _xy(c, value, key, kind):
    """Read {x, y}: ``kind`` "corners" (positive integers) or "border" (lengths, 0 allowed)."""
    out = {}
    for axis in ("x", "y"):
        v = value.get(axis)
        if kind == "corners":
            ok = is_finite(v) and float(v).is_integer() and v > 0
            if not ok:
                c.add(f"{key}.{axis}", f"expected a positive integer (inner corners), got {describe(v)}")
            elif v > MAX_CORNERS:
                c.add(f"{key}.{axis}", f"expected at most {MAX_CORNERS} inner corners, got {int(v)}")
            out[axis] = int(v) if ok else v
        else:
            if is_finite(v) and v < 0:
                c.add(f"{key}.{axis}", f"expected a number >= 0 (metres), got {v!r}")
                out[axis] = v
                continue
            length = _length(c, v, f"{key}.{axis}", allow_zero=True)
            out[axis] = v if length is None else length
    extra = [k for k in value if k not in ("x", "y")]
    if extra:
        c.add(key, f"unknown keys {[str(e)[:40] for e in extra[:5]]}; expected only x and y")
    return out


def _charuco_rules(c, p, out):
    """A ChArUco board's border includes its outer squares (>= size), and its dictionary must hold
    a marker for every white square."""
    size, border, dim = out["size"], out["border_size"], out["dimension"]
    if isinstance(size, float) and size > 0 and isinstance(border, dict):
        for axis in ("x", "y"):
            b = border.get(axis)
            if isinstance(b, float) and b < size:
                c.add(f"{p}border_size.{axis}", f"{b:g} m is smaller than the square (size {size:g} m): the border "
                      "runs from the outermost inner corner to the board's edge, so it includes the outer row of "
                      f"squares (a board with a {b:g} m margin beyond its squares has border_size {b + size:g})")
    name = out["dictionary"]
    if isinstance(name, str) and name in ARUCO_DICTIONARIES and isinstance(dim, dict) \
            and all(isinstance(dim.get(a), int) for a in ("x", "y")):
        squares = (dim["x"] + 1) * (dim["y"] + 1)
        if squares // 2 > dictionary_size(name):
            c.add(f"{p}dictionary", f"a ChArUco board of {dim['x'] + 1} x {dim['y'] + 1} squares has "
                  f"{squares // 2} markers, but {name} holds only {dictionary_size(name)}; choose a larger "
                  "dictionary")


def check_pattern(c, name, raw, pattern_types):
    """The normalised ``calibration_patterns.<name>`` entry; problems go to Checker ``c``.

    ``pattern_types`` is the schema's one list of pattern types.

    A value with a problem is kept as written (None when missing).
    """
    p = f"calibration_patterns.{name}."
    if not isinstance(raw, dict):
        c.add(p[:-1], f"expected a mapping of {', '.join(PATTERN_KEYS)}, got {describe(raw)}")
        raw = {}
    c.unknown(raw, PATTERN_KEYS, p)
    out = {k: c.frame(raw, k, p + k) for k in ("link", "parent_link")}
    out["fixed"] = raw.get("fixed")
    if not isinstance(out["fixed"], bool):
        c.add(p + "fixed", ("missing required key; " if "fixed" not in raw else "")
              + f"expected true or false, got {describe(out['fixed'])}")
    ptype = out["pattern_type"] = raw.get("pattern_type")
    if not isinstance(ptype, str) or ptype not in pattern_types:
        c.add(p + "pattern_type", f"expected one of: {', '.join(pattern_types)}, got {describe(ptype)}"
              + (suggest(ptype, pattern_types) if isinstance(ptype, str) else ""))
    charuco = ptype == "charuco"
    out["dictionary"] = c.string(raw, "dictionary", p + "dictionary", required=charuco)
    if charuco and isinstance(out["dictionary"], str) and out["dictionary"] not in ARUCO_DICTIONARIES:
        c.add(p + "dictionary", f"unknown ArUco dictionary {out['dictionary'][:60]!r}"
              f"{suggest(out['dictionary'], ARUCO_DICTIONARIES)}; expected one of: "
              + ", ".join(ARUCO_DICTIONARIES))
    out["mesh_file"] = c.string(raw, "mesh_file", p + "mesh_file", required=False)
    border = raw.get("border_size")
    if is_number(border):
        border = {"x": border, "y": border}
    if isinstance(border, dict):
        out["border_size"] = _xy(c, border, p + "border_size", "border")
    else:
        c.add(p + "border_size", ("missing required key; " if border is None else "")
              + f"expected a number or {{x: .., y: ..}} in metres, got {describe(border)}")
        out["border_size"] = border
    dim = raw.get("dimension")
    if isinstance(dim, dict):
        out["dimension"] = _xy(c, dim, p + "dimension", "corners")
        least = MIN_CORNERS.get(ptype, 1) if isinstance(ptype, str) else 1
        for axis in ("x", "y"):
            n = out["dimension"].get(axis)
            if isinstance(n, int) and 0 < n < least:
                c.add(f"{p}dimension.{axis}", f"a {ptype} needs at least {least} inner corners per axis, got {n}")
    else:
        c.add(p + "dimension", ("missing required key; " if dim is None else "")
              + f"expected {{x: <int>, y: <int>}} (inner corners), got {describe(dim)}")
        out["dimension"] = dim
    out["size"] = _optional_length(c, raw, "size", p, required=True)
    out["inner_size"] = _optional_length(c, raw, "inner_size", p, required=charuco)
    if charuco and isinstance(out["size"], float) and isinstance(out["inner_size"], float) \
            and 0 < out["size"] <= out["inner_size"]:
        c.add(p + "inner_size", f"the marker ({out['inner_size']}) must be smaller than the "
                                f"square (size {out['size']})")
    if charuco:
        _charuco_rules(c, p, out)
    return out


def _optional_length(c, raw, name, p, required):
    value = raw.get(name)
    if value is None or value == "":
        if required:
            c.add(p + name, "missing required key; expected a number" if name not in raw
                  else f"expected a number, got {describe(value)}")
        return None
    if is_finite(value) and value <= 0:
        c.add(p + name, f"expected a number > 0 (metres), got {value!r}")
        return value
    length = _length(c, value, p + name)
    return value if length is None else length

