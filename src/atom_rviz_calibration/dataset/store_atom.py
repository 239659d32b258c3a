"""The ATOM keys (atom_keys.py) in the store: completed per collection when it is saved, never by
rewriting the whole dataset. A pattern's ``transforms_initial`` (one guess per collection) is kept
beside the ``patterns`` section, journalled with its collection and put back when dataset.json is
written. Pure Python; never imports rospy.
"""
import json

from .atom_keys import complete as complete_atom_keys

__all__ = ["complete_collection", "complete_sections", "split_guesses", "with_guesses"]


def split_guesses(patterns, guesses):
    """``patterns`` without ``transforms_initial``; the guesses go into ``guesses`` {pattern: {key: guess}}."""
    out = {}
    for name, entry in (patterns or {}).items():
        if isinstance(entry, dict):
            entry = dict(entry)
            found = entry.pop("transforms_initial", None)
            if isinstance(found, dict):
                guesses.setdefault(name, {}).update(found)
        out[name] = entry
    return out


def complete_collection(sections, key, collection):
    """Complete one new collection's ATOM keys in place; its pattern guesses {pattern: guess}."""
    mini = {"_metadata": {}, "calibration_config": sections["calibration_config"],
            "sensors": json.loads(json.dumps(sections["sensors"])), "collections": {key: collection},
            "patterns": {n: dict(p) for n, p in sections["patterns"].items() if isinstance(p, dict)}}
    complete_atom_keys(mini)
    return {n: p["transforms_initial"][key] for n, p in mini["patterns"].items()
            if isinstance(p, dict) and key in (p.get("transforms_initial") or {})}


def complete_sections(meta, sections, other):
    """``(meta, sections, other)`` completed with the dataset-wide ATOM keys (copies)."""
    mini = json.loads(json.dumps({**other, **sections, "_metadata": meta, "collections": {}}))
    complete_atom_keys(mini)
    mini.pop("collections")
    meta = mini.pop("_metadata")
    sections = {n: mini.pop(n) for n in sections}
    for entry in sections.get("patterns", {}).values():
        if isinstance(entry, dict):
            entry.pop("transforms_initial", None)
    return meta, sections, mini


def with_guesses(patterns, guesses, keys):
    """``patterns`` with each one's ``transforms_initial`` of the collections ``keys``, in that order."""
    out = {}
    for name, entry in patterns.items():
        if isinstance(entry, dict):
            g = guesses.get(name, {})
            entry = dict(entry, transforms_initial={k: g[k] for k in keys if k in g})
        out[name] = entry
    return out
