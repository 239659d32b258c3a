"""Collection names as clients send them: ATOM's RViz panel shows ``collection 0`` and asks to
delete ``"0"``, while the dataset's key is the zero-padded ``"000"``. Pure Python."""
from .selection import describe_keys

__all__ = ["resolve_collection_name"]


def resolve_collection_name(name, keys):
    """The collection key a request names.

    Parameters
    ----------
    name : str
        As sent: an exact key (``"007"``), or a number without its zero padding (``"7"``).
    keys : iterable of str
        The dataset's collection keys.

    Returns
    -------
    (str, None) or (None, str)
        The key, or None and a message naming what was wrong: no name, no such collection (with
        the existing keys), or a number that matches several keys (``"0"`` with both ``"000"`` and
        ``"0000"``).
    """
    keys = list(keys)
    text = (name or "").strip() if isinstance(name, str) else ""
    if not text:
        return None, "no collection name given (expected a key such as '001')"
    if text in keys:
        return text, None
    if text.isdigit() and text.isascii():
        matches = sorted(k for k in keys if k.isdigit() and k.isascii() and int(k) == int(text))
        if len(matches) == 1:
            return matches[0], None
        if matches:
            return None, (f"collection '{text}' is ambiguous: it matches {', '.join(repr(m) for m in matches)}; "
                          "give the full key")
    return None, f"collection '{text}' does not exist; existing: {describe_keys(keys)}"
