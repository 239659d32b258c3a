"""Size limits of a parsed config (and of config_tool's JSON requests): nesting depth and value count."""

__all__ = ["MAX_DEPTH", "MAX_VALUES", "shape_problem", "text_shape_problem"]

#: Deepest nesting and most values a config may hold (a real one: depth 4, a few hundred values);
#: beyond them the file is garbage or an alias bomb (``&a [*b, *b, ...]``), refused before use.
MAX_DEPTH, MAX_VALUES = 32, 100000


def shape_problem(raw):
    """Why ``raw`` is too deep or too big (aliases expanded), or None; iterative, never recursive."""
    stack, count = [(raw, 1)], 0
    while stack:
        node, depth = stack.pop()
        count += 1
        if count > MAX_VALUES:
            return f"holds more than {MAX_VALUES} values (repeated aliases?)"
        if depth > MAX_DEPTH:
            return f"is nested more than {MAX_DEPTH} levels deep"
        if isinstance(node, dict):
            stack.extend((v, depth + 1) for v in node.values())
            stack.extend((k, depth + 1) for k in node if isinstance(k, (tuple, list)))
        elif isinstance(node, (list, tuple, set, frozenset)) or type(node).__name__ == "CommentedSet":
            stack.extend((v, depth + 1) for v in node)
    return None


def text_shape_problem(text):
    """Why the YAML text is nested too deeply to parse (flow brackets or indentation), or None.

    A quick scan before parsing: the YAML parser recurses once per level and slows down long
    before Python's recursion limit, so a 4000-level ``[[[[...`` is refused here.
    """
    depth, quote, comment, column, line_start = 0, None, False, 0, True
    for ch in text:
        if ch == "\n":
            comment, line_start, column = False, True, 0
            continue
        if line_start:
            if ch == " ":
                column += 1
                if column > 8 * MAX_DEPTH:
                    return f"is indented more than {8 * MAX_DEPTH} columns"
                continue
            line_start = False
        if comment:
            continue
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#":
            comment = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return f"is nested more than {MAX_DEPTH} levels deep"
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return None
