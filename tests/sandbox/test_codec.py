"""The safe serialisation: exact round trips, and clean refusals of hostile trees."""

import pytest
import sympy as sp

from autograder.sandbox.inside import codec
from autograder.sandbox.inside.codec import CodecError, decode, encode, parse_text


def test_reference_answers_survive_the_round_trip(expected):
    for value in expected.answers.values():
        assert decode(encode(value)) == value


def test_symbols_come_back_by_name_without_assumptions():
    w = sp.Symbol("w", positive=True)
    tree = encode(sp.Matrix([[w, sp.Rational(1, 3)], [sp.pi, sp.Float("0.25")]]))
    assert tree[3][0] == ["Symbol", "w", ["positive", "nonnegative", "real", "nonzero"]]
    back = decode(tree)
    assert back[0, 0] == sp.Symbol("w") and back[0, 1] == sp.Rational(1, 3)
    assert back[1, 0] is sp.pi


def test_python_containers_numbers_and_equations_are_read():
    w, r = sp.symbols("w r")
    assert decode(encode([[1, True], (2.5, "r = w")])) == [[1, sp.true], [sp.Float(2.5), "r = w"]]
    assert decode(encode(sp.Eq(r, w))) == sp.Eq(r, w)
    assert decode(encode(sp.sin(w) ** 2)) == sp.sin(w) ** 2


@pytest.mark.parametrize("tree, message", [
    (["Pow", ["Integer", "10"], ["Integer", "100000000"]], "power too large"),
    (["Integer", "9" * 5000], "bad integer"),
    (["Func", "__import__", ["Str", "os"]], "unknown function"),
    (["Eval", ["Str", "1+1"]], "unknown or malformed"),
    (["Matrix", 2, 2, [["Integer", "1"]]], "bad matrix shape"),
    (["Rational", "1", "0"], "zero denominator"),
    ("Symbol", "malformed"),
    (["Symbol", "x" * 500], "bad symbol name"),
])
def test_hostile_trees_are_refused(tree, message):
    with pytest.raises(CodecError, match=message):
        decode(tree)


def test_too_deep_and_too_big_trees_are_refused():
    deep = ["Integer", "1"]
    for _ in range(codec.MAX_DEPTH + 5):
        deep = ["Add", deep, ["Integer", "1"]]
    with pytest.raises(CodecError, match="deeper"):
        decode(deep)
    with pytest.raises(CodecError, match="deeper"):
        encode(_nested_list(codec.MAX_DEPTH + 5))
    with pytest.raises(CodecError, match="larger than"):
        encode(sp.zeros(100, 100))


def _nested_list(depth):
    value = []
    for _ in range(depth):
        value = [value]
    return value


def test_unknown_student_objects_are_not_encoded():
    class Sneaky:
        def __eq__(self, other):
            return True

    with pytest.raises(CodecError, match="not read"):
        encode(Sneaky())
    with pytest.raises(CodecError, match="not read"):
        encode(sp.Function("f")(sp.Symbol("x")))


@pytest.mark.parametrize("text, value", [
    ("Matrix([[1, 0], [0, w**2/2]])", sp.ImmutableMatrix([[1, 0], [0, sp.Symbol("w") ** 2 / 2]])),
    ("r = w", sp.Eq(sp.Symbol("r"), sp.Symbol("w"), evaluate=False)),
    ("[w]", [sp.Symbol("w")]),
    ("-2*fn*(r - w)", -2 * sp.Symbol("fn") * (sp.Symbol("r") - sp.Symbol("w"))),
    ("sqrt(2)*pi", sp.sqrt(2) * sp.pi),
])
def test_answer_text_is_parsed_by_the_whitelist(text, value):
    assert parse_text(text) == value


@pytest.mark.parametrize("text", [
    "__import__('os').system('true')", "open('x').read()", "(lambda: 1)()", "w.subs(w, 1)",
    "[x for x in range(3)]", "Matrix([[1, 2], [3]])", "not an expression at all",
])
def test_answer_text_never_runs_code(text):
    with pytest.raises(CodecError):
        parse_text(text)


# ------------------------------------------------------------------ properties (hypothesis)

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

SYMBOLS = [sp.Symbol(n) for n in ("w", "link", "ka", "kq", "fn", "r")]
leaves = st.one_of(
    st.sampled_from(SYMBOLS),
    st.integers(-10**6, 10**6).map(sp.Integer),
    st.tuples(st.integers(-99, 99), st.integers(1, 99)).map(lambda pq: sp.Rational(*pq)),
    st.sampled_from([sp.pi, sp.E, sp.I]),
)
expressions = st.recursive(leaves, lambda inner: st.one_of(
    st.tuples(inner, inner).map(lambda ab: ab[0] + ab[1]),
    st.tuples(inner, inner).map(lambda ab: ab[0] * ab[1]),
    st.tuples(inner, st.integers(-3, 3)).map(lambda be: be[0] ** be[1] if be[0] != 0 else be[0]),
    inner.map(sp.sin), inner.map(sp.cos),
), max_leaves=12)


@settings(max_examples=150, deadline=None)
@given(expressions)
def test_random_sympy_trees_survive_the_round_trip_exactly(expr):
    assert decode(encode(expr)) == rebuilt(expr)


def rebuilt(value):
    """``value`` as sympy's own constructors build it from its parts, as decoding does: the
    same, but where sympy kept a number times a sum that its multiplication would multiply
    out (1/(1 + I) is kept as (1 - I)/2)."""
    if isinstance(value, sp.MatrixBase):
        return value.applyfunc(rebuilt)
    return value.func(*map(rebuilt, value.args)) if value.args else value


@settings(max_examples=40, deadline=None)
@given(st.lists(expressions, min_size=1, max_size=4).flatmap(
    lambda row: st.lists(st.just(row), min_size=1, max_size=3)))
def test_random_matrices_survive_the_round_trip_exactly(rows):
    matrix = sp.ImmutableMatrix(rows)
    assert decode(encode(matrix)) == rebuilt(matrix)


json_trees = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False),
              st.text(max_size=20)),
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.tuples(st.sampled_from(["Add", "Mul", "Pow", "Symbol", "Integer", "Rational", "Float",
                                   "Const", "Func", "Eq", "Matrix", "List", "Bool", "Str",
                                   "Eval"]), st.lists(inner, max_size=3))
        .map(lambda tagged: [tagged[0], *tagged[1]])),
    max_leaves=15)


@settings(max_examples=300, deadline=None)
@given(json_trees)
def test_hostile_json_trees_are_decoded_or_refused_never_crash(tree):
    try:
        decode(tree)
    except CodecError:
        pass


@pytest.mark.parametrize("value", [1 / (1 + sp.I), (1 - sp.I) ** -1,
                                   sp.ImmutableMatrix([[1 / (1 + sp.I), 1]])])
def test_a_number_times_a_sum_comes_back_equal_and_multiplied_out(value):
    """(Found by hypothesis.)  sympy keeps 1/(1 + I) as (1 - I)/2, a product, which its
    multiplication turns into 1/2 - I/2: decoding rebuilds values with sympy's own
    constructors (a value kept unevaluated would print one way here and another after any
    substitution), so the value comes back equal, multiplied out."""
    decoded = decode(encode(value))
    assert decoded == rebuilt(value) != value
    assert sp.simplify(decoded - value) == 0 if not isinstance(value, sp.MatrixBase) else \
        (decoded - value).applyfunc(sp.simplify).is_zero_matrix


@pytest.mark.parametrize("shape", [[False, 0], [True, 1], [0, False]])
def test_a_matrix_shape_of_booleans_is_refused(shape):
    """(Found by hypothesis.)  A bool is an int to Python, but no matrix has False rows."""
    with pytest.raises(CodecError, match="bad matrix shape"):
        decode(["Matrix", *shape, [] if 0 in shape or False in shape else [["Integer", 1]]])


def test_numpy_arrays_and_numbers_come_back_as_lists_and_numbers_within_the_limits():
    import numpy as np

    assert decode(encode(np.array([[1.5, 2.0], [3.0, 4.0]]))) == [[sp.Float(1.5), sp.Float(2)],
                                                                  [sp.Float(3), sp.Float(4)]]
    assert decode(encode(np.float64(1.12))) == sp.Float(1.12)
    assert decode(encode(np.int64(7))) == 7
    with pytest.raises(CodecError, match="array larger than 4096 entries"):
        encode(np.zeros(5000))
