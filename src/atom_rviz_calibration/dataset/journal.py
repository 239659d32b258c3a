"""The dataset journal: ``dataset.journal``, an append-only log of the saves and deletes not yet in dataset.json.

Each line is ``<crc32 of the JSON, 8 hex digits> <JSON>\\n``. The first line names the journal and
the dataset.json it extends (``{"journal": "atom_rviz_calibration", "version": 1, "id": ..., "base_seq": S}``);
every other line is one record, numbered from ``S + 1`` on, one per acknowledged save or delete:

- ``{"seq": n, "op": "add", "key": "005", "collection": {...}}``
- ``{"seq": n, "op": "delete", "key": "005"}``

A record may also carry ``"sections"`` (``sensors``, ``calibration_config``, ``patterns``) that
replace the dataset's before the record is applied. dataset.json's ``_metadata.journal`` =
``{"id", "seq", "next"}`` names the journal lineage and the last record it already holds, so records
up to ``seq`` are skipped. A torn last line (a writer killed mid-append) is ignored; a damaged line
before a good one is an error (docs/dataset.md, "On disk: journal and compaction").
"""
import json
import os
import zlib

from ..errors import DatasetError
from ..fileio import atomic_write_bytes

__all__ = ["JOURNAL_FILE", "Journal", "apply", "base_journal", "claimed_crc", "collection_crc", "encode_line", "pending", "read_bytes", "read_journal"]

JOURNAL_FILE = "dataset.journal"
_NAME, _VERSION = "atom_rviz_calibration", 1


def collection_crc(key, text, crc=0):
    """Running CRC-32 over the collections' ``key:text`` (bytes), as ``_metadata.journal.crc32`` holds it."""
    return zlib.crc32(text, zlib.crc32(key.encode("ascii", "replace") + b":", crc))


def claimed_crc(meta):
    """``_metadata.journal.crc32`` of a dataset.json the store compacted, else None."""
    info = meta.get("journal") if isinstance(meta, dict) else None
    crc = info.get("crc32") if isinstance(info, dict) else None
    return crc if isinstance(crc, int) and not isinstance(crc, bool) else None


def encode_line(payload):
    """One journal line of ``payload`` (JSON text as bytes): checksum, space, JSON, newline."""
    return b"%08x %s\n" % (zlib.crc32(payload) & 0xFFFFFFFF, payload)


def header_line(lineage, base_seq):
    return encode_line(json.dumps({"journal": _NAME, "version": _VERSION, "id": lineage,
                                   "base_seq": int(base_seq)}).encode("utf-8"))


def _decode(line):
    """The JSON of one complete line, or None when it is damaged (checksum, JSON)."""
    if len(line) < 10 or line[8:9] != b" ":
        return None
    try:
        crc = int(line[:8], 16)
    except ValueError:
        return None
    payload = line[9:]
    if zlib.crc32(payload) & 0xFFFFFFFF != crc:
        return None
    try:
        value = json.loads(payload.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None
    return value if isinstance(value, dict) else None


def read_journal(data, path):
    """Parse the bytes of a journal file.

    Parameters
    ----------
    data : bytes
        The file's content.
    path : str
        Named in errors.

    Returns
    -------
    (dict, list of dict, int)
        The header, the records in order, and the byte length of the intact part (a torn last
        line, from a writer killed mid-append, is left out).

    Raises
    ------
    DatasetError
        Not a journal, or a damaged line followed by intact ones (not a torn append).
    """
    lines = data.split(b"\n")
    lines.pop()  # after the last newline: empty, or the torn end of an append (never acknowledged)
    good_end, values, damaged = 0, [], None
    for number, line in enumerate(lines, 1):
        value = _decode(line)
        if value is None:
            damaged = damaged or number
            continue
        if damaged:
            raise DatasetError(f"{path}: line {damaged} is damaged (checksum or JSON) and intact records follow "
                               "it; nothing was changed: move the file away to open dataset.json as it is")
        values.append(value)
        good_end += len(line) + 1
    if not values:
        if good_end == 0 and not data.strip(b"\x00"):
            return None, [], 0  # empty (created, never written): nothing to replay
        raise DatasetError(f"{path}: not a dataset journal (no intact header line)")
    header = values[0]
    if header.get("journal") != _NAME or header.get("version") != _VERSION or not isinstance(header.get("id"), str) \
            or not isinstance(header.get("base_seq"), int):
        raise DatasetError(f"{path}: not a dataset journal of this package version (header {str(header)[:80]})")
    records = values[1:]
    previous = header["base_seq"]
    for number, record in enumerate(records, 2):
        seq, op, key = record.get("seq"), record.get("op"), record.get("key")
        if not isinstance(seq, int) or seq != previous + 1 or op not in ("add", "delete") \
                or not isinstance(key, str) or (op == "add" and not isinstance(record.get("collection"), dict)):
            raise DatasetError(f"{path}: line {number}: not a journal record in sequence (expected seq {previous + 1} "
                               f"with op add/delete and a key, got {str(record)[:80]})")
        previous = seq
    return header, records, good_end


def base_journal(dataset):
    """``(lineage id or None, last seq, next key number)`` of a dataset's ``_metadata.journal``."""
    meta = dataset.get("_metadata") if isinstance(dataset, dict) else None
    info = meta.get("journal") if isinstance(meta, dict) else None
    if not isinstance(info, dict) or not isinstance(info.get("id"), str):
        return None, 0, 0
    seq, nxt = info.get("seq"), info.get("next")
    return info["id"], seq if isinstance(seq, int) and seq >= 0 else 0, nxt if isinstance(nxt, int) and nxt >= 0 else 0


def pending(header, records, dataset, path):
    """The records of a journal that ``dataset`` (its dataset.json) does not hold yet.

    Raises
    ------
    DatasetError
        The journal extends another dataset.json (a different lineage), or records are missing
        between dataset.json and the journal.
    """
    if header is None:
        return []
    lineage, seq, _ = base_journal(dataset)
    if header["id"] != lineage:
        raise DatasetError(f"{path} belongs to another dataset.json than the one beside it (journal id "
                           f"{header['id']}, dataset.json {lineage or 'has none'}); nothing was changed: move one "
                           "of the two away")
    if header["base_seq"] > seq:
        raise DatasetError(f"{path} starts after record {header['base_seq']} but dataset.json holds records up "
                           f"to {seq} only: dataset.json is older than its journal (restored from a backup?)")
    return [r for r in records if r["seq"] > seq]


def apply(dataset, records, path, check=None):
    """Apply journal records to a dataset dict in place (see the module docstring); the keys added."""
    collections, added = dataset["collections"], set()
    for record in records:
        sections = record.get("sections")
        if isinstance(sections, dict):
            old = dataset.get("patterns")
            for name in ("sensors", "calibration_config", "patterns"):
                if isinstance(sections.get(name), dict):
                    dataset[name] = sections[name]
            _keep_guesses(dataset, old)
        for entry in (dataset.get("patterns") or {}).values():  # a pattern's guess of each collection
            if isinstance(entry, dict) and isinstance(entry.get("transforms_initial"), dict):
                entry["transforms_initial"].pop(record["key"], None)
        if record["op"] == "delete":
            collections.pop(record["key"], None)
            added.discard(record["key"])
            continue
        for name, guess in (record.get("guesses") or {}).items():
            entry = (dataset.get("patterns") or {}).get(name)
            if isinstance(entry, dict):
                entry.setdefault("transforms_initial", {})[record["key"]] = guess
        if check is not None:
            errors = check(record["key"], record["collection"], dataset.get("sensors", {}))
            if errors:
                raise DatasetError(f"{path}: record {record['seq']}: " + "; ".join(errors[:5]))
        collections[record["key"]] = record["collection"]
        added.add(record["key"])
    return added


def _keep_guesses(dataset, old_patterns):
    """A journalled ``patterns`` section has no ``transforms_initial``: keep the ones read so far."""
    for name, entry in (dataset.get("patterns") or {}).items():
        before = (old_patterns or {}).get(name) if isinstance(old_patterns, dict) else None
        if isinstance(entry, dict) and isinstance(before, dict) and "transforms_initial" in before:
            dataset["patterns"][name] = dict(entry, transforms_initial=before["transforms_initial"])


def read_bytes(path):
    """The bytes of ``path``, or None when it does not exist."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise DatasetError(f"cannot read {path}: {exc.strerror or exc}") from None


class Journal:
    """The writer's handle on ``dataset.journal``: appends records, each fsync'ed before it returns.

    Parameters
    ----------
    folder : str
        Dataset folder.
    """

    def __init__(self, folder):
        self.path = os.path.join(folder, JOURNAL_FILE)
        self._fd = None

    def start(self, lineage, base_seq, tail=b""):
        """Make a new journal (header + ``tail``, the records dataset.json does not hold), atomically."""
        self.close()
        atomic_write_bytes(self.path, header_line(lineage, base_seq) + tail)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def reopen(self, good_end=None):
        """Append to the existing journal, cutting a torn last line (bytes past ``good_end``) first."""
        self.close()
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        if good_end is not None and os.fstat(self._fd).st_size != good_end:
            os.ftruncate(self._fd, good_end)
            os.fsync(self._fd)

    @property
    def open(self):
        return self._fd is not None

    def size(self):
        return os.fstat(self._fd).st_size if self._fd is not None else 0

    def append(self, payload):
        """Append one record (JSON text as bytes) and fsync; on failure the file is cut back and OSError raised."""
        line = encode_line(payload)
        end = os.fstat(self._fd).st_size
        try:
            view = memoryview(line)
            while view:
                view = view[os.write(self._fd, view):]
            os.fsync(self._fd)
        except BaseException:
            try:
                os.ftruncate(self._fd, end)
            except OSError:
                pass
            raise
        return end + len(line)

    def read_from(self, offset):
        """The journal's bytes from ``offset`` to its end (the records appended since then)."""
        with open(self.path, "rb") as f:
            f.seek(offset)
            return f.read()

    def close(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def remove(self):
        self.close()
        try:
            os.remove(self.path)
        except FileNotFoundError:
            pass
