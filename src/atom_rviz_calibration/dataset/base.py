"""dataset.json as the store holds it: the sections, and each collection as its JSON text.

A dataset.json the store compacted carries ``_metadata.journal.crc32``, the CRC-32 of its collections'
text (``key:text`` of each, in file order). When the text read matches it, the collections are
exactly those the store checked when they were saved, so they are not checked again (the slow part
of reading thousands of collections); any other file is checked collection by collection.
Pure Python; never imports rospy.
"""
import json
import os

from ..errors import DatasetError
from .check import MAX_ERRORS, check_collection, check_dataset
from .file import MAX_DEPTH, dumps, too_deep
from .journal import claimed_crc, collection_crc
from .split import split_dataset
from .summary import label_facts

__all__ = ["SECTIONS", "read_base", "refuse_deep", "side_files"]

SECTIONS = ("calibration_config", "sensors", "patterns")


def side_files(collection):
    """The ``data_file`` names of a collection."""
    data = collection.get("data") if isinstance(collection, dict) else None
    if not isinstance(data, dict):
        return []
    return [e["data_file"] for e in data.values() if isinstance(e, dict) and isinstance(e.get("data_file"), str)]


def _errors(key, value, sensors):
    errors = []
    if not key.isdigit():
        errors.append(f"collection '{key}': key must be a zero-padded number such as '000'")
    deep = too_deep(value, MAX_DEPTH - 2) if isinstance(value, (dict, list)) else None
    if deep:
        errors.append(f"collection '{key}': {deep} is nested more than {MAX_DEPTH} levels deep")
        return errors
    return errors + check_collection(key, value, sensors)


def read_base(path):
    """Read and check dataset.json for the store.

    Parameters
    ----------
    path : str
        The dataset.json.

    Returns
    -------
    dict
        ``_metadata`` (dict), ``sections`` ({name: value} of :data:`SECTIONS`), ``other`` (any other
        top-level entry, kept as is), ``collections``: list of ``(key, text bytes, facts, side files)``
        in file order (``facts``: :func:`summary.label_facts`).

    Raises
    ------
    DatasetError
        Unreadable file, invalid JSON (line and column), or structure errors naming the collection
        and key at fault.
    """
    try:
        f = open(path, encoding="utf-8")
    except OSError as exc:
        raise DatasetError(f"cannot read dataset {path}: {exc}") from None
    with f:
        return _read(f, path)


def _read(f, path):
    meta, sections, other, items, later = {}, {}, {}, [], []
    claimed, crc, errors, seen_collections = None, 0, [], False
    try:
        for event in split_dataset(f, path):
            if event[0] == "collections":
                seen_collections = True
                continue
            if event[0] == "section":
                _, name, value = event
                if name == "_metadata":
                    meta, claimed = value, claimed_crc(value)
                elif name in SECTIONS:
                    sections[name] = value
                else:
                    other[name] = value
                continue
            _, key, value, raw = event
            data = raw.encode("utf-8")
            crc = collection_crc(key, data, crc)
            if not isinstance(value, dict):
                errors.append(f"collection '{key}': expected {{data, labels, transforms}}, got {type(value).__name__}")
                continue
            if claimed is None:  # a file the store did not write: every collection is checked
                if isinstance(sections.get("sensors"), dict):
                    errors.extend(_errors(key, value, sections["sensors"]))
                else:
                    later.append(len(items))
            items.append((key, data if "\n" not in raw else dumps(value).encode("utf-8"), label_facts(value),
                          side_files(value)))
            if len(errors) > MAX_ERRORS:
                break
    except DatasetError as exc:
        bak = f"; the previous version is in {path}.bak" if os.path.exists(path + ".bak") else ""
        raise DatasetError(f"{exc}{bak}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"cannot read dataset {path}: {exc}") from None
    head = {"_metadata": meta, **sections}
    if seen_collections:
        head["collections"] = {}
    elif "collections" in other:
        head["collections"] = other.pop("collections")  # not an object: check_dataset names it
    errors = check_dataset(head) + errors
    if not errors and claimed is not None and claimed != crc:
        later = range(len(items))  # changed since the store wrote it: check everything
    sensors = sections.get("sensors") if isinstance(sections.get("sensors"), dict) else {}
    for i in later:
        if len(errors) > MAX_ERRORS:
            break
        key, data = items[i][0], items[i][1]
        errors.extend(_errors(key, json.loads(data.decode("utf-8")), sensors))
    if errors:
        shown = errors[:MAX_ERRORS] + (["... and more"] if len(errors) > MAX_ERRORS else [])
        raise DatasetError(f"{path}: " + ("\n  ".join(shown) if len(shown) > 1 else shown[0]))
    return {"_metadata": meta, "sections": sections, "other": other, "collections": items}


def refuse_deep(parts, path):
    """DatasetError when a top-level part of the dataset is nested deeper than any reader accepts
    (what the store would write back, load_dataset must read)."""
    for name, value in parts.items():
        deep = too_deep(value, MAX_DEPTH - 1) if isinstance(value, (dict, list)) else None
        if deep:
            where = f"{name}{'' if deep.startswith('[') else '.'}{deep}"
            raise DatasetError(f"{path}: not a dataset: {where} is nested more than {MAX_DEPTH} levels deep")

