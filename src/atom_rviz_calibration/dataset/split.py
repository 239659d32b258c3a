"""Read dataset.json one collection at a time: each collection's parsed value and its own JSON text.

The store keeps every collection as its JSON text (about the file's size in memory, instead of the
several times more that parsed Python objects take) and so never holds the whole dataset parsed.
Pure Python; never imports rospy.
"""
import json

from ..errors import DatasetError

__all__ = ["split_dataset"]

_WS = " \t\n\r"
_DECODER = json.JSONDecoder()


def _skip(text, i):
    n = len(text)
    while i < n and text[i] in _WS:
        i += 1
    return i


def _fail(text, pos, file, msg):
    err = json.JSONDecodeError(msg, text, min(pos, len(text)))
    hint = " (the file ends early: truncated?)" if pos >= len(text.rstrip()) or msg.startswith("Unterminated string") \
        else ""
    raise DatasetError(f"{file}: invalid JSON at line {err.lineno}, column {err.colno}: {msg}{hint}") from None


def _value(text, i, file):
    try:
        return _DECODER.raw_decode(text, i)
    except RecursionError:
        raise DatasetError(f"{file}: not a dataset: its JSON is nested too deeply") from None
    except json.JSONDecodeError as exc:
        _fail(text, exc.pos, file, exc.msg)


def _members(text, i, file):
    """Yield ``(key, value start)`` of the object starting at ``text[i] == "{"``; the caller parses
    each value and sends back where it ended. Returns the index after the closing brace."""
    i = _skip(text, i + 1)
    if i < len(text) and text[i] == "}":
        return i + 1
    while True:
        if i >= len(text) or text[i] != '"':
            _fail(text, i, file, "Expecting property name enclosed in double quotes")
        try:
            key, i = json.decoder.scanstring(text, i + 1)
        except json.JSONDecodeError as exc:
            _fail(text, exc.pos, file, exc.msg)
        i = _skip(text, i)
        if i >= len(text) or text[i] != ":":
            _fail(text, i, file, "Expecting ':' delimiter")
        end = yield key, _skip(text, i + 1)
        i = _skip(text, end)
        if i < len(text) and text[i] == "}":
            return i + 1
        if i >= len(text) or text[i] != ",":
            _fail(text, i, file, "Expecting ',' delimiter")
        i = _skip(text, i + 1)


def split_dataset(text, file):
    """The top-level sections of a dataset.json and its collections, one at a time.

    Parameters
    ----------
    text : str
        The file's content.
    file : str
        Named in errors.

    Yields
    ------
    ("section", name, value), ("collections",) or ("collection", key, value, json_text)
        In file order; ``("collections",)`` comes before the collections (when ``collections`` is an
        object). ``json_text`` is the collection's exact text in the file.

    Raises
    ------
    DatasetError
        Invalid or truncated JSON (line and column), or a top level / ``collections`` that is not
        an object.
    """
    i = _skip(text, 0)
    if i >= len(text) or text[i] != "{":
        if i < len(text) and text[i] in '["0123456789-tfn':
            value, _ = _value(text, i, file)
            raise DatasetError(f"{file}: expected a JSON object at the top level, got {type(value).__name__}")
        _fail(text, i, file, "Expecting value")
    gen = _members(text, i, file)
    try:
        key, start = next(gen)
        while True:
            if key == "collections" and text[start:start + 1] == "{":
                yield ("collections",)
                inner = _members(text, start, file)
                try:
                    ckey, cstart = next(inner)
                    while True:
                        value, cend = _value(text, cstart, file)
                        yield "collection", ckey, value, text[cstart:cend]
                        ckey, cstart = inner.send(cend)
                except StopIteration as stop:
                    end = stop.value
            else:
                value, end = _value(text, start, file)
                yield "section", key, value
            key, start = gen.send(end)
    except StopIteration as stop:
        end = stop.value
    if _skip(text, end) != len(text):
        _fail(text, _skip(text, end), file, "Extra data")
