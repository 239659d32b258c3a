"""Read dataset.json one collection at a time: each collection's parsed value and its own JSON text.

The store keeps every collection as its JSON text (about the file's size in memory, instead of the
several times more that parsed Python objects take) and reads the file through a window of a few
megabytes, so it never holds the whole file's text, nor the whole dataset parsed.
Pure Python; never imports rospy.
"""
import json

from ..errors import DatasetError

__all__ = ["split_dataset"]

_WS = " \t\n\r"
_DECODER = json.JSONDecoder()
CHUNK = 4 * 2 ** 20  # characters read at a time


def _skip(text, i):
    n = len(text)
    while i < n and text[i] in _WS:
        i += 1
    return i


class _Window:
    """The part of a JSON text not parsed yet, read from a file (or a whole str) as needed."""

    def __init__(self, source, file):
        self.file, self.i, self.line, self.col = file, 0, 0, 0  # line / col: where the window starts
        if isinstance(source, str):
            self.text, self.f, self.eof = source, None, True
        else:
            self.text, self.f, self.eof = "", source, False

    def fill(self):
        """Drop what was parsed, read more (at least as much again as is held); False at the end."""
        if self.eof:
            return False
        chunk = self.f.read(max(CHUNK, len(self.text) - self.i))
        if not chunk:
            self.eof = True
            return True  # parse once more knowing nothing follows
        done = self.text[:self.i]
        newlines = done.count("\n")
        self.line += newlines
        self.col = len(done) - done.rfind("\n") - 1 if newlines else self.col + len(done)
        self.text, self.i = self.text[self.i:] + chunk, 0
        return True

    def fail(self, pos, msg):
        pos = min(pos, len(self.text))
        before = self.text[:pos]
        nl = before.rfind("\n")
        line = self.line + before.count("\n") + 1
        col = pos - nl if nl >= 0 else self.col + pos + 1
        ends = self.eof and (pos >= len(self.text.rstrip()) or msg.startswith("Unterminated string"))
        hint = " (the file ends early: truncated?)" if ends else ""
        raise DatasetError(f"{self.file}: invalid JSON at line {line}, column {col}: {msg}{hint}") from None

    def peek(self):
        """The next character that is not white space ("" at the end), skipping to it."""
        while True:
            self.i = _skip(self.text, self.i)
            if self.i < len(self.text) or not self.fill():
                return self.text[self.i:self.i + 1]

    def expect(self, char, msg):
        if self.peek() != char:
            self.fail(self.i, msg)
        self.i += 1

    def value(self):
        """``(value, its text)`` of the JSON value at the current position."""
        self.peek()
        while True:
            try:
                value, end = _DECODER.raw_decode(self.text, self.i)
                if end < len(self.text) or self.eof:  # a number might go on in the next chunk
                    text, self.i = self.text[self.i:end], end
                    return value, text
            except RecursionError:
                # the decoder's own limit is far beyond file.MAX_DEPTH (32), which the loader then names
                raise DatasetError(f"{self.file}: not a dataset: its JSON is nested more than 32 levels deep") from None
            except json.JSONDecodeError as exc:
                if self.eof:
                    self.fail(exc.pos, exc.msg)
            self.fill()

    def key(self):
        """The member name at the current position (after the opening quote check)."""
        if self.peek() != '"':
            self.fail(self.i, "Expecting property name enclosed in double quotes")
        while True:
            try:
                key, end = json.decoder.scanstring(self.text, self.i + 1)
                self.i = end
                break
            except json.JSONDecodeError as exc:
                if self.eof:
                    self.fail(exc.pos, exc.msg)
            self.fill()
        self.expect(":", "Expecting ':' delimiter")
        return key

    def members(self):
        """Yield the member names of the object at the current position; the caller reads each value."""
        self.expect("{", "Expecting value")
        if self.peek() == "}":
            self.i += 1
            return
        while True:
            yield self.key()
            c = self.peek()
            self.i += 1
            if c == "}":
                return
            if c != ",":
                self.fail(self.i - 1, "Expecting ',' delimiter")


def split_dataset(source, file):
    """The top-level sections of a dataset.json and its collections, one at a time.

    Parameters
    ----------
    source : str or text file
        The file's content, or the open file (read a few megabytes at a time).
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
        Invalid or truncated JSON (line and column), or a top level that is not an object.
    """
    w = _Window(source, file)
    first = w.peek()
    if first != "{":
        if first and first in '["0123456789-tfn':
            value, _ = w.value()
            raise DatasetError(f"{file}: expected a JSON object at the top level, got {type(value).__name__}")
        w.fail(w.i, "Expecting value")
    for key in w.members():
        if key == "collections" and w.peek() == "{":
            yield ("collections",)
            for ckey in w.members():
                value, text = w.value()
                yield "collection", ckey, value, text
        else:
            value, _ = w.value()
            yield "section", key, value
    if w.peek():
        w.fail(w.i, "Extra data")
