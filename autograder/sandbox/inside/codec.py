"""A safe serialisation of sympy values for crossing the sandbox boundary.

The child (student) process encodes the values it finds as JSON trees of whitelisted node
types; the grader decodes them into fresh sympy objects.  Nothing is unpickled, no student
text is evaluated, and no method of a student object is called in the grader.  Trees that are
too deep, too large or made of unknown nodes are refused with :class:`CodecError`.

The grader's decoder holds every value to the limits itself, whatever the child claims to
have applied (a student can write a payload of its own into the results channel): at most
``MAX_VALUES`` values per payload, ``MAX_NODES`` nodes per value (and ``MAX_FILE_NODES`` for
all of a file's values, see :class:`Budget`), ``MAX_INT_DIGITS`` digits per integer and
``MAX_TREE_DIGITS`` in all, exponents up to ``MAX_EXPONENT``.  What is over a limit is refused
with a :class:`CodecError` that names the limit.

This module imports only the standard library and sympy, so the child can load it by file path
without the grader's packages being importable there.

Trees are JSON lists whose first item names the node:

    ["Symbol", name, [assumption, ...]]  ["Integer", "12"]  ["Rational", "1", "3"]
    ["Float", "0.5"]  ["Add"|"Mul", arg, ...]  ["Pow", base, exp]  ["Const", "pi"]
    ["Func", "sin", arg, ...]  ["Eq", lhs, rhs]  ["Matrix", rows, cols, [entry, ...]]
    ["List", item, ...]  ["Bool", true]  ["Str", text]
"""

from __future__ import annotations

import ast
from typing import Any

import sympy as sp

MAX_DEPTH = 150
MAX_NODES = 200_000
MAX_INT_DIGITS = 2000
MAX_STR = 20_000
MAX_MATRIX_ENTRIES = 4096
MAX_POW_DIGITS = 20_000
"""Refuse integer powers whose result would have more digits than this."""
MAX_TREE_DIGITS = 20_000  # digits of all the numbers of one value together
MAX_EXPONENT = 1000  # no answer needs x**1001, and x**(10**1999) would stall the judge
MAX_ROOT_DIGITS = 60  # digits of a number under a root (sympy factors it)
MAX_VALUES = 2000  # values per payload
MAX_FILE_NODES = 1_000_000  # nodes of all the values one file sends back

FUNCTIONS = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "cot": sp.cot, "sec": sp.sec, "csc": sp.csc,
    "asin": sp.asin, "acos": sp.acos, "atan": sp.atan, "atan2": sp.atan2,
    "exp": sp.exp, "log": sp.log, "Abs": sp.Abs, "sign": sp.sign,
    "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
}
CONSTANTS = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo, "-oo": -sp.oo, "nan": sp.nan,
             "zoo": sp.zoo}
ASSUMPTIONS = ("positive", "nonnegative", "negative", "real", "integer", "nonzero")


class CodecError(ValueError):
    """A value that cannot (or may not) cross the boundary."""


# --------------------------------------------------------------------------- encode (child)

class Budget:
    """What decoding (or encoding) one value may spend: ``nodes`` (at most ``MAX_NODES``;
    fewer when a file's values together near ``MAX_FILE_NODES``: then ``whole_file``) and
    ``MAX_TREE_DIGITS`` digits."""

    def __init__(self, nodes: int = MAX_NODES, whole_file: bool = False) -> None:
        self.limit, self.whole_file = nodes, whole_file
        self.nodes = self.digits = 0

    def tick(self, depth: int) -> None:
        self.nodes += 1
        if self.nodes > self.limit:
            raise CodecError(f"the file's values have more than {MAX_FILE_NODES} nodes in all "
                             "(the limit)" if self.whole_file else
                             f"value has more than {MAX_NODES} nodes")
        if depth > MAX_DEPTH:
            raise CodecError(f"value is nested deeper than {MAX_DEPTH} levels")

    def spend_digits(self, count: int) -> None:
        self.digits += count
        if self.digits > MAX_TREE_DIGITS:
            raise CodecError(f"value has more than {MAX_TREE_DIGITS} digits in all (the limit)")


def encode(value: Any) -> list:
    """Encode a sympy expression, matrix, number, bool, string, (nested) list/tuple, or a
    numpy array or number (as lists and numbers)."""
    return _encode(value, 0, Budget())


def _int_node(n: int) -> list:
    # measured in bits first: str() of a huge integer is slow, and refused past 4300 digits
    text = str(n) if n.bit_length() <= MAX_INT_DIGITS * 3.33 else ""
    if not text or len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise CodecError(f"an integer with more than {MAX_INT_DIGITS} digits (the limit)")
    return ["Integer", text]


def _encode(value: Any, depth: int, budget: Budget) -> list:
    budget.tick(depth)
    down = depth + 1
    if type(value) is bool or isinstance(value, sp.logic.boolalg.BooleanAtom):
        return ["Bool", bool(value)]
    if isinstance(value, int):
        return _int_node(int(value))
    if isinstance(value, float):
        return ["Float", repr(float(value))]
    if isinstance(value, str):
        if len(value) > MAX_STR:
            raise CodecError(f"string longer than {MAX_STR} characters")
        return ["Str", str(value)]
    if isinstance(value, (list, tuple, sp.Tuple)):
        return ["List", *(_encode(v, down, budget) for v in value)]
    if isinstance(value, sp.MatrixBase):
        rows, cols = sp.MatrixBase.shape.fget(value)
        if rows * cols > MAX_MATRIX_ENTRIES:
            raise CodecError(f"matrix larger than {MAX_MATRIX_ENTRIES} entries")
        entries = [_encode(e, down, budget) for row in sp.MatrixBase.tolist(value) for e in row]
        return ["Matrix", rows, cols, entries]
    if str(type(value).__module__).startswith("numpy"):
        size = getattr(value, "size", 1)  # an array, or a numpy number: read as lists, numbers
        if not isinstance(size, int) or size > MAX_MATRIX_ENTRIES:
            raise CodecError(f"array larger than {MAX_MATRIX_ENTRIES} entries")
        return _encode(value.tolist(), depth, budget)
    if isinstance(value, sp.Basic):
        return _encode_basic(value, down, budget)
    raise CodecError(f"values of type {type(value).__name__} are not read")


def _encode_basic(value: sp.Basic, depth: int, budget: Budget) -> list:
    if isinstance(value, sp.Symbol):
        flags = [a for a in ASSUMPTIONS if value.assumptions0.get(a) is True]
        return ["Symbol", str(value.name), flags]
    if isinstance(value, sp.Integer):
        return _int_node(int(value))
    if isinstance(value, sp.Rational):
        return ["Rational", _int_node(int(value.p))[1], _int_node(int(value.q))[1]]
    if isinstance(value, sp.Float):
        return ["Float", str(value)]
    for name, constant in CONSTANTS.items():
        if value == constant and value.is_Atom:
            return ["Const", name]
    args = [_encode(a, depth, budget) for a in value.args]
    if isinstance(value, sp.Add):
        return ["Add", *args]
    if isinstance(value, sp.Mul):
        return ["Mul", *args]
    if isinstance(value, sp.Pow):
        return ["Pow", *args]
    if isinstance(value, sp.Equality):
        return ["Eq", *args]
    if isinstance(value, sp.Function) and type(value).__name__ in FUNCTIONS:
        return ["Func", type(value).__name__, *args]
    raise CodecError(f"sympy node {type(value).__name__} is not read")


# --------------------------------------------------------------------------- decode (grader)

def decode(tree: Any, budget: Budget | None = None) -> Any:
    """Rebuild a value from :func:`encode`'s tree; symbols come back plain, by name."""
    return _decode(tree, 0, budget or Budget())


def _text_int(text: Any, budget: Budget) -> int:
    if not isinstance(text, str):
        raise CodecError("bad integer")
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise CodecError(f"bad integer (an integer with more than {MAX_INT_DIGITS} digits, "
                         "the limit)")
    budget.spend_digits(len(text))
    try:
        return int(text)
    except ValueError:
        raise CodecError("bad integer") from None


def _digits(n: int) -> int:
    return len(str(abs(n)))


def _safe_pow(base: Any, exp: Any) -> sp.Expr:
    digits = max(_digits(int(base.p)), _digits(int(base.q))) if isinstance(
        base, sp.Rational) and isinstance(exp, sp.Rational) else 0
    if isinstance(exp, sp.Integer) and digits * abs(int(exp)) > MAX_POW_DIGITS:
        raise CodecError("power too large to evaluate")
    if isinstance(exp, sp.Number) and exp.is_finite and (
            abs(exp) > MAX_EXPONENT or isinstance(exp, sp.Rational) and exp.q > MAX_EXPONENT):
        raise CodecError(f"an exponent larger than {MAX_EXPONENT} (the limit)")
    if isinstance(exp, sp.Rational) and exp.q != 1 and digits > MAX_ROOT_DIGITS:
        # (sympy factors the number to simplify its root: a 2,000-digit one took seconds)
        raise CodecError(f"a root of a number with more than {MAX_ROOT_DIGITS} digits "
                         "(the limit)")
    return sp.Pow(base, exp)


def _decode(tree: Any, depth: int, budget: Budget) -> Any:
    budget.tick(depth)
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise CodecError("malformed value tree")
    tag, rest = tree[0], tree[1:]
    down = depth + 1
    if tag == "Symbol":
        if not rest or not isinstance(rest[0], str) or not 0 < len(rest[0]) <= 100:
            raise CodecError("bad symbol name")
        return sp.Symbol(rest[0])
    if tag == "Integer" and len(rest) == 1:
        return sp.Integer(_text_int(rest[0], budget))
    if tag == "Rational" and len(rest) == 2:
        q = _text_int(rest[1], budget)
        if q == 0:
            raise CodecError("zero denominator")
        return sp.Rational(_text_int(rest[0], budget), q)
    if tag == "Float" and len(rest) == 1 and isinstance(rest[0], str) and len(rest[0]) < 400:
        try:
            return sp.Float(rest[0])
        except (ValueError, TypeError):
            raise CodecError("bad float") from None
    if tag == "Const" and len(rest) == 1 and isinstance(rest[0], str) and rest[0] in CONSTANTS:
        return CONSTANTS[rest[0]]
    if tag == "Bool" and len(rest) == 1 and isinstance(rest[0], bool):
        return sp.true if rest[0] else sp.false
    if tag == "Str" and len(rest) == 1 and isinstance(rest[0], str) and len(rest[0]) <= MAX_STR:
        return rest[0]
    if tag == "List":
        return [_decode(item, down, budget) for item in rest]
    if tag == "Matrix" and len(rest) == 3:
        rows, cols, entries = rest
        if not (type(rows) is int and type(cols) is int and isinstance(entries, list)
                and 0 <= rows and 0 <= cols and rows * cols == len(entries)
                and rows * cols <= MAX_MATRIX_ENTRIES):
            raise CodecError("bad matrix shape")
        values = [_scalar(_decode(e, down, budget)) for e in entries]
        return sp.ImmutableMatrix(rows, cols, values)
    if tag == "Func":
        if not rest or not isinstance(rest[0], str) or rest[0] not in FUNCTIONS:
            raise CodecError(f"unknown function {str(rest[0])[:40] if rest else ''!r}")
        return FUNCTIONS[rest[0]](*[_scalar(_decode(a, down, budget)) for a in rest[1:]])
    if tag not in _OPERATORS:
        raise CodecError(f"unknown or malformed node {tag[:40]!r}")
    build, arity = _OPERATORS[tag]
    if (arity is None and not rest) or (arity is not None and len(rest) != arity):
        raise CodecError(f"node {tag!r} with {len(rest)} arguments")
    return build(*[_scalar(_decode(a, down, budget)) for a in rest])


_OPERATORS = {
    "Add": (sp.Add, None),
    "Mul": (sp.Mul, None),
    "Pow": (_safe_pow, 2),
    "Eq": (lambda lhs, rhs: sp.Eq(lhs, rhs, evaluate=False), 2),
}


def _scalar(value: Any) -> sp.Expr:
    if isinstance(value, sp.Expr):
        return value
    raise CodecError("expected a scalar expression here")


# --------------------------------------------------------------------------- answer text

_TEXT_CALLS = {"Matrix": None, "Rational": None, "sqrt": sp.sqrt, "Symbol": None,
               "symbols": None, "Eq": None, **FUNCTIONS}


def parse_text(text: str) -> Any:
    """Read an answer written as text ("Matrix([[1, 0], [0, w]])", "r = w", "[w]").

    Parsed with Python's ``ast`` and rebuilt from a whitelist of node types: names become
    symbols, only the functions above may be called, nothing is evaluated as code.
    """
    if len(text) > MAX_STR:
        raise CodecError("answer text too long")
    source = text.strip()
    lhs, sep, rhs = source.partition("=")
    if sep and "=" not in rhs and not lhs.endswith(("<", ">", "!")):
        source = f"Eq({lhs}, {rhs})"
    try:
        node = ast.parse(source, mode="eval").body
    except (SyntaxError, ValueError):
        raise CodecError("answer text is not an expression") from None
    return _from_ast(node, 0, Budget())


def _from_ast(node: ast.AST, depth: int, budget: Budget) -> Any:
    budget.tick(depth)
    down = depth + 1
    if isinstance(node, ast.Constant) and type(node.value) in (int, float, bool):
        return decode(encode(node.value))
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return sp.Symbol(node.value) if node.value.isidentifier() else _fail(node)
    if isinstance(node, ast.Name):
        return CONSTANTS.get(node.id) or sp.Symbol(node.id)
    if isinstance(node, (ast.List, ast.Tuple)):
        return [_from_ast(e, down, budget) for e in node.elts]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _scalar(_from_ast(node.operand, down, budget))
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.BinOp):
        a = _scalar(_from_ast(node.left, down, budget))
        b = _scalar(_from_ast(node.right, down, budget))
        ops = {ast.Add: sp.Add, ast.Sub: lambda x, y: x - y, ast.Mult: sp.Mul,
               ast.Div: lambda x, y: x / y, ast.Pow: _safe_pow}
        op = ops.get(type(node.op))
        return op(a, b) if op else _fail(node)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        name = node.func.id
        args = [_from_ast(a, down, budget) for a in node.args]
        if name == "Matrix" and len(args) == 1 and isinstance(args[0], list):
            rows = [r if isinstance(r, list) else [r] for r in args[0]]
            if len({len(r) for r in rows}) > 1:
                raise CodecError("matrix rows of different lengths")
            flat = [_scalar(e) for r in rows for e in r]
            if len(flat) > MAX_MATRIX_ENTRIES:
                raise CodecError("matrix too large")
            return sp.ImmutableMatrix(len(rows), len(rows[0]) if rows else 0, flat)
        if name == "Rational" and len(args) == 2:
            return _scalar(args[0]) / _scalar(args[1])
        if name in ("Symbol", "symbols") and len(args) == 1 and isinstance(args[0], sp.Symbol):
            return args[0]
        if name == "Eq" and len(args) == 2:
            return sp.Eq(_scalar(args[0]), _scalar(args[1]), evaluate=False)
        if name in _TEXT_CALLS and _TEXT_CALLS[name] is not None:
            return _TEXT_CALLS[name](*[_scalar(a) for a in args])
    return _fail(node)


def _fail(node: ast.AST) -> Any:
    raise CodecError(f"answer text uses {type(node).__name__}, which is not read")
