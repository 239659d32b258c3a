"""Collection and sensor selection strings, parsed safely (replaces ATOM's ``eval()``'d lambdas).

Accepted forms::

    None, "", "all"                      everything
    "0-9,12,!5"                          ranges, single keys, exclusions (``!``); exclusions apply
                                         after inclusions; only exclusions = everything but those
    "lambda name: int(name) < 8"         ATOM's lambda forms, parsed with ``ast`` and interpreted
    "lambda name: 2 < int(name) <= 8 and int(name) % 2 == 0"
    "lambda name: name in ['000', '003']" / "... not in [...]" / "int(name) in range(0, 10)"

Inside a lambda only these are accepted: the argument, ``int(<arg>)``, numbers, strings, lists /
tuples / sets of them, ``range(...)`` with number arguments, comparisons (< <= > >= == != in,
not in, chained), ``and``/``or``/``not``, and ``+ - * // %``. Anything else (other calls,
attributes, subscripts, imports) raises :class:`SelectionError`. Nothing is ever eval'd.
"""
import ast
import functools
import operator
import re

from ..errors import SelectionError

__all__ = ["select_collections", "select_sensors", "compile_lambda", "describe_keys"]

ACCEPTED = ("accepted: 'all', a list such as '0-9,12,!5', or 'lambda name: <expr>' where <expr> "
            "uses name, int(name), numbers, strings, lists, range(), comparisons "
            "(< <= > >= == != in, not in), and/or/not and + - * // %")

_COMPARE = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
            ast.Eq: operator.eq, ast.NotEq: operator.ne,
            ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b}
_ARITH = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
          ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod}


def describe_keys(keys):
    """Compact description of collection keys: ``['000', '001', '002', '005']`` -> ``'000-002, 005'``."""
    keys = sorted(keys, key=_sort_key)
    if not keys:
        return "(none)"
    runs, start, prev = [], keys[0], keys[0]
    for k in keys[1:] + [None]:
        if k is not None and k.isdigit() and prev.isdigit() and int(k) == int(prev) + 1:
            prev = k
            continue
        runs.append(start if start == prev else f"{start}-{prev}")
        start = prev = k
    return ", ".join(runs)


def _source(text, node):
    """The part of ``text`` (as parsed, i.e. stripped) that ``node`` was parsed from."""
    return ast.get_source_segment(text.strip(), node) or type(node).__name__


def _sort_key(key):
    return (0, int(key), key) if str(key).isdigit() else (1, 0, str(key))


class _Interpreter:
    """Evaluates the body of a parsed lambda for one value of its argument."""

    def __init__(self, text, arg):
        self.text, self.arg = text, arg

    def reject(self, node, why=None):
        what = why or f"'{_source(self.text, node)}' ({type(node).__name__}) is not accepted"
        raise SelectionError(f"selection {self.text!r}: {what}; {ACCEPTED}")

    def check(self, node):
        """Static pass over the whole expression: only the accepted subset may appear."""
        if isinstance(node, ast.Call):
            func = node.func.id if isinstance(node.func, ast.Name) else None
            if func not in ("int", "range") or node.keywords:
                self.reject(node, f"'{_source(self.text, node)}': only int({self.arg}) and range(...) "
                                  "may be called")
            children = node.args
        elif isinstance(node, ast.Name):
            if node.id != self.arg:
                self.reject(node, f"unknown name '{node.id}' (the lambda's argument is '{self.arg}')")
            children = []
        elif isinstance(node, ast.Constant):
            if not isinstance(node.value, (int, float, str, bool)):
                self.reject(node)
            children = []
        elif isinstance(node, (ast.List, ast.Tuple, ast.Set)):
            children = node.elts
        elif isinstance(node, ast.Compare):
            children = [node.left] + node.comparators
        elif isinstance(node, ast.BoolOp):
            children = node.values
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub, ast.UAdd)):
            children = [node.operand]
        elif isinstance(node, ast.BinOp) and type(node.op) in _ARITH:
            children = [node.left, node.right]
        else:
            self.reject(node)
        for child in children:
            self.check(child)

    def eval(self, node, name):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str, bool)):
            return node.value
        if isinstance(node, ast.Name):
            if node.id != self.arg:
                self.reject(node, f"unknown name '{node.id}' (the lambda's argument is '{self.arg}')")
            return name
        if isinstance(node, (ast.List, ast.Tuple, ast.Set)):
            return [self.eval(e, name) for e in node.elts]
        if isinstance(node, ast.Call):
            return self.call(node, name)
        if isinstance(node, ast.Compare):
            left = self.eval(node.left, name)
            for op, comparator in zip(node.ops, node.comparators):
                right = self.eval(comparator, name)
                if not self.compare(op, left, right, node):
                    return False
                left = right
            return True
        if isinstance(node, ast.BoolOp):
            values = (bool(self.eval(v, name)) for v in node.values)
            return all(values) if isinstance(node.op, ast.And) else any(values)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub, ast.UAdd)):
            value = self.eval(node.operand, name)
            if isinstance(node.op, ast.Not):
                return not value
            self.number(value, node)
            return -value if isinstance(node.op, ast.USub) else value
        if isinstance(node, ast.BinOp) and type(node.op) in _ARITH:
            left, right = self.eval(node.left, name), self.eval(node.right, name)
            self.number(left, node)
            self.number(right, node)
            if isinstance(node.op, (ast.Mod, ast.FloorDiv)) and right == 0:
                self.reject(node, f"'{_source(self.text, node)}' divides by zero")
            return _ARITH[type(node.op)](left, right)
        self.reject(node)

    def number(self, value, node):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.reject(node, f"'{_source(self.text, node)}' needs numbers, got {value!r}"
                              + (f" (use int({self.arg}))" if isinstance(value, str) else ""))

    def compare(self, op, left, right, node):
        if isinstance(op, (ast.In, ast.NotIn)):
            if not isinstance(right, (list, range)):
                self.reject(node, f"'{_source(self.text, node)}': 'in' needs a list or range on its right")
        elif isinstance(op, (ast.Lt, ast.LtE, ast.Gt, ast.GtE)) and \
                isinstance(left, str) != isinstance(right, str):
            self.reject(node, f"'{_source(self.text, node)}' compares text with a number: "
                              f"{left!r} vs {right!r} (use int({self.arg}))")
        return _COMPARE[type(op)](left, right)

    def call(self, node, name):
        func = node.func.id if isinstance(node.func, ast.Name) else None
        if func not in ("int", "range") or node.keywords:
            self.reject(node, f"'{_source(self.text, node)}': only int({self.arg}) and range(...) may be called")
        args = [self.eval(a, name) for a in node.args]
        if func == "int":
            if len(args) != 1:
                self.reject(node, "int() takes one argument")
            try:
                return int(args[0])
            except (TypeError, ValueError):
                self.reject(node, f"int({args[0]!r}) is not a number")
        if not 1 <= len(args) <= 3 or any(isinstance(a, bool) or not isinstance(a, int) for a in args):
            self.reject(node, "range() takes 1 to 3 integer arguments")
        return range(*args)


#: Deepest expression a lambda may nest (ATOM's own lambdas: about 6); deeper would exhaust the
#: interpreter's recursion. Messages quote at most QUOTED characters of the selection.
MAX_NESTING, QUOTED = 50, 80
#: Longest lambda selection (ATOM's own: under 100 characters); a longer one is refused before
#: parsing. The list form ("0-9,12,!5") has no limit.
MAX_LAMBDA = 10000


def _short_messages(function):
    """Decorator: a SelectionError quotes a long selection shortened to :data:`QUOTED` characters."""
    @functools.wraps(function)
    def wrapper(text, *args, **kw):
        try:
            return function(text, *args, **kw)
        except SelectionError as exc:
            message = str(exc)
            if isinstance(text, str) and len(repr(text)) > QUOTED:
                short = repr(text[:QUOTED - 20] + "...") + f" ({len(text)} characters)"
                message = message.replace(repr(text), short)
            if len(message) > 10 * QUOTED:
                message = message[:10 * QUOTED - 3] + "..."
            raise SelectionError(message) from None
    return wrapper


def _nesting(tree):
    """Depth of an ast tree, counted without recursion."""
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
    return deepest


@_short_messages
def compile_lambda(text):
    """Parse ``'lambda name: <expr>'`` into a predicate ``str -> bool`` (never eval'd).

    Raises
    ------
    SelectionError
        Not a one-argument lambda, or a construct outside the accepted subset.
    """
    if not isinstance(text, str):
        raise SelectionError(f"selection {text!r} is not text; {ACCEPTED}")
    if len(text) > MAX_LAMBDA:
        raise SelectionError(f"selection {text!r} is a lambda of {len(text)} characters (at most {MAX_LAMBDA}); "
                             "list long selections instead, e.g. '0-99,!5'")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (RecursionError, MemoryError):  # the parser's own limits on nesting
        raise SelectionError(f"selection {text!r} is nested too deeply (at most {MAX_NESTING} levels)") from None
    except ValueError as exc:  # e.g. a NUL character
        raise SelectionError(f"selection {text!r} is not valid: {exc}; {ACCEPTED}") from None
    except SyntaxError as exc:
        raise SelectionError(f"selection {text!r} is not valid: {exc.msg}; {ACCEPTED}") from None
    lam = tree.body
    a = lam.args if isinstance(lam, ast.Lambda) else None
    if a is None or len(a.args) != 1 or a.posonlyargs or a.vararg or a.kwonlyargs or a.kwarg \
            or a.defaults:
        raise SelectionError(f"selection {text!r}: expected 'lambda name: <expr>' with one argument; "
                             f"{ACCEPTED}")
    if _nesting(lam.body) > MAX_NESTING:
        raise SelectionError(f"selection {text!r} is nested too deeply (at most {MAX_NESTING} levels)")
    interpreter = _Interpreter(text, a.args[0].arg)
    interpreter.check(lam.body)  # reject every disallowed construct up front, even unevaluated ones
    predicate = lambda value: bool(interpreter.eval(lam.body, value))  # noqa: E731
    predicate.strings = {n.value for n in ast.walk(lam.body)
                         if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    return predicate


def _is_all(text):
    return text is None or (isinstance(text, str) and text.strip().lower() in ("", "all"))


def _tokens(text):
    out = [t.strip() for t in re.split(r"[,\s]+", text.strip()) if t.strip()]
    return [(t.startswith("!"), t[1:].strip() if t.startswith("!") else t) for t in out]


def _apply(text, items, match_token, what):
    """Inclusions first, then exclusions; only exclusions means all minus them."""
    include, exclude = set(), set()
    any_include = False
    for negated, token in _tokens(text):
        if not token:
            raise SelectionError(f"selection {text!r}: '!' must be followed by a {what}; {ACCEPTED}")
        matched = match_token(token)
        (exclude if negated else include).update(matched)
        any_include |= not negated
    base = include if any_include else set(items)
    return [i for i in items if i in base and i not in exclude]


@_short_messages
def select_collections(text, keys):
    """Collection keys chosen by a selection string, in numeric order.

    Parameters
    ----------
    text : str or None
        See the module docstring.
    keys : iterable of str
        Existing collection keys ("000", "001", ...).

    Raises
    ------
    SelectionError
        Not accepted, an explicit key that does not exist, or nothing selected.
    """
    keys = sorted((str(k) for k in keys), key=_sort_key)
    available = describe_keys(keys)
    if _is_all(text):
        chosen = list(keys)
    elif not isinstance(text, str):
        raise SelectionError(f"selection {text!r} is not text; {ACCEPTED}")
    elif text.strip().startswith("lambda"):
        predicate = compile_lambda(text)
        chosen = [k for k in keys if predicate(k)]
    else:
        numbers = {int(k): k for k in keys if k.isdigit()}

        def match(token):
            m = re.fullmatch(r"(\d+)\s*-\s*(\d+)", token)
            if m:
                lo, hi = int(m.group(1)), int(m.group(2))
                if lo > hi:
                    raise SelectionError(f"selection {text!r}: range '{token}' goes backwards")
                return {k for n, k in numbers.items() if lo <= n <= hi}
            if token in keys:
                return {token}
            if token.isdigit() and int(token) in numbers:
                return {numbers[int(token)]}
            raise SelectionError(f"selection {text!r}: collection '{token}' does not exist; "
                                 f"available: {available}")
        chosen = _apply(re.sub(r"\s*-\s*", "-", text), keys, match, "collection")
    if not chosen:
        raise SelectionError(f"selection {text!r} matches no collection; available: {available}")
    return chosen


@_short_messages
def select_sensors(text, names):
    """Sensor names chosen by a selection string, in the order of ``names``.

    Accepts None/""/"all", ``"a,b"``, ``"!a"`` and lambda forms such as
    ``lambda name: name in ["a", "b"]`` / ``name != "a"`` / ``name not in [...]``.

    Raises
    ------
    SelectionError
        Not accepted, unknown sensor (the message lists the valid names), or nothing selected.
    """
    names = [str(n) for n in names]
    valid = ", ".join(names) or "(none)"
    if _is_all(text):
        chosen = list(names)
    elif not isinstance(text, str):
        raise SelectionError(f"sensor selection {text!r} is not text; {ACCEPTED}")
    elif text.strip().startswith("lambda"):
        predicate = compile_lambda(text)
        unknown = sorted(predicate.strings - set(names))
        if unknown:  # a misspelt sensor would silently select the wrong set
            raise SelectionError(f"sensor selection {text!r}: unknown sensor "
                                 f"{', '.join(repr(u) for u in unknown)}; sensors: {valid}")
        chosen = [n for n in names if predicate(n)]
    else:
        def match(token):
            if token not in names:
                raise SelectionError(f"sensor selection {text!r}: unknown sensor '{token}'; "
                                     f"sensors: {valid}")
            return {token}
        chosen = _apply(text, names, match, "sensor")
    if not chosen:
        raise SelectionError(f"sensor selection {text!r} matches no sensor; sensors: {valid}")
    return chosen
