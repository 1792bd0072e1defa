"""The parser (docs/logs.md#syntax-of-every-file): what it reads, what it refuses, and how it says so.

* reading: numbers, atoms, variables, lists, operators with the priorities
  and associativity of docs/logs.md#syntax-of-every-file, positions, comments, clause ends;
* robustness: any text and any bytes give a term tuple or a located
  ParseError/ErrorList, never another exception; 100 000-level nesting and
  100 000-long operator chains are refused without a RecursionError;
* messages: each common mistake pinned by message, position and hint.
"""

from __future__ import annotations

import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.errors import ErrorList, EvoltError, ParseError, flatten, format_error
from evolt_cli.syntax.parser import MAX_DEPTH, MAX_ERRORS, parse_file, parse_text, parse_text_collect, read_source
from evolt_cli.syntax.terms import NIL, Atom, Num, Pos, Struct, Var, list_items, mklist

from strategies import prologish_text, strict


def one(text: str):
    clauses = parse_text(text, "t.pl")
    assert len(clauses) == 1
    return clauses[0]


def s(name, *args):
    return Struct(name, tuple(args))


a, b, c = Atom("a"), Atom("b"), Atom("c")


def error_of(text: str) -> ParseError:
    with pytest.raises(ParseError) as info:
        parse_text(text, "t.pl")
    assert not isinstance(info.value, ErrorList), [str(e) for e in flatten(info.value)]
    return info.value


# -- reading -------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, value",
    [("3", 3), ("-3", -3), ("2.5", 2.5), ("-0.25", -0.25), ("1.0e-3", 1.0e-3), ("1e6", 1e6), ("1E6", 1e6),
     ("12345678901234567890123", 12345678901234567890123)],
)
def test_numbers(text, value):
    term = one(f"p({text}).").args[0]
    assert isinstance(term, Num)
    assert type(term.value) is type(value) and term.value == value


def test_three_and_three_point_zero_are_equal_numbers_but_stay_int_and_float():
    three, three_f = one("p(3, 3.0).").args
    assert three == three_f
    assert type(three.value) is int and type(three_f.value) is float


def test_negative_number_versus_minus():
    assert one("q(-3).").args[0] == Num(-3)
    assert one("q(- 3).").args[0] == s("-", Num(3))
    assert one("q(-(3)).").args[0] == s("-", Num(3))
    assert one("q(a-3).").args[0] == s("-", a, Num(3))
    assert one("q(a - -3).").args[0] == s("-", a, Num(-3))
    assert one("X is -3.").args[1] == Num(-3)
    assert one("q(2^ -3).").args[0] == s("^", Num(2), Num(-3))


def test_atoms_and_escapes():
    assert one("p('Huey').").args[0] == Atom("Huey")
    assert one(r"p('it\'s').").args[0] == Atom("it's")
    assert one("p('it''s').").args[0] == Atom("it's")
    assert one(r"p('a\\b').").args[0] == Atom("a\\b")
    assert one(r"p('a\nb').").args[0] == Atom("a\nb")
    assert one("p([]).").args[0] == NIL
    assert one("p('').").args[0] == Atom("")
    assert one("'hello world'(x).") == s("hello world", Atom("x"))


def test_variables_and_anonymous_variables():
    term = one("p(X, X1, _Tmp, _, _).")
    x, x1, tmp, anon1, anon2 = term.args
    assert x == Var("X") and x1 == Var("X1") and tmp == Var("_Tmp")
    assert anon1.name == anon2.name == "_"
    assert anon1 != anon2, "each _ is a fresh variable"
    # serials restart per parse, so equal texts give equal terms
    assert one("p(_, _).") == one("p(_, _).")


def test_lists():
    assert one("p([a, b]).").args[0] == mklist([a, b])
    assert one("p([H|T]).").args[0] == s("[|]", Var("H"), Var("T"))
    assert one("p([a, b|T]).").args[0] == mklist([a, b], Var("T"))
    assert list_items(one("p([1, 2, 3]).").args[0]) == (Num(1), Num(2), Num(3))


@pytest.mark.parametrize(
    "text, expected",
    [
        # docs/logs.md#syntax-of-every-file: ':' binds more loosely than '-', so x-5:num reads (x-5):num
        ("x-5:num", s(":", s("-", Atom("x"), Num(5)), Atom("num"))),
        ("[9, 14]:pos", s(":", mklist([Num(9), Num(14)]), Atom("pos"))),
        ("a:b:c", s(":", a, s(":", b, c))),  # xfy
        ("a - b - c", s("-", s("-", a, b), c)),  # yfx
        ("a - b + c", s("+", s("-", a, b), c)),
        ("a / b * c", s("*", s("/", a, b), c)),
        ("a + b * c", s("+", a, s("*", b, c))),
        ("a * b ** c", s("*", a, s("**", b, c))),
        ("a^b^c", s("^", a, s("^", b, c))),  # xfy
        ("- a ^ b", s("-", s("^", a, b))),  # fy 200 over 200
        ("- - a", s("-", s("-", a))),
        ("a mod b rem c", s("rem", s("mod", a, b), c)),
        ("a // b", s("//", a, b)),
        ("X is Y + 1", s("is", Var("X"), s("+", Var("Y"), Num(1)))),
        ("a =:= b + c", s("=:=", a, s("+", b, c))),
        ("a:b = c", s("=", s(":", a, b), c)),
        ("\\+ a = b", s("\\+", s("=", a, b))),
        ("\\+ \\+ a", s("\\+", s("\\+", a))),
        ("a, b, c", s(",", a, s(",", b, c))),
        ("a ; b , c", s(";", a, s(",", b, c))),
        ("a -> b ; c", s(";", s("->", a, b), c)),
        ("a -> b -> c", s("->", a, s("->", b, c))),
        ("p :- a, b", s(":-", Atom("p"), s(",", a, b))),
        (":- a", s(":-", a)),
        ("(a :- b)", s(":-", a, b)),
        ("f((a, b))", s("f", s(",", a, b))),
        ("f(a, b)", s("f", a, b)),
        ("f((a :- b))", s("f", s(":-", a, b))),
        ("(a = b) = c", s("=", s("=", a, b), c)),
    ]
    + [(f"a {op} b", s(op, a, b)) for op in ("=", "\\=", "==", "\\==", "=:=", "=\\=", "<", ">", "=<", ">=", "is")],
)
def test_operators(text, expected):
    assert strict(one(text + ".")) == strict(expected)


@pytest.mark.parametrize("text", ["a = b = c.", "a ** b ** c.", "a :- b :- c.", "a < b > c."])
def test_xfx_operators_do_not_chain(text):
    with pytest.raises(ParseError):
        parse_text(text)


def test_positions_are_one_based_and_excluded_from_equality():
    clauses = parse_text("p(a).\n  q(X,\n    3:dist).\n", "f.pl")
    assert clauses[0].pos == Pos("f.pl", 1, 1)
    q = clauses[1]
    assert q.pos == Pos("f.pl", 2, 3)
    assert q.args[0].pos == Pos("f.pl", 2, 5)
    typed = q.args[1]
    assert typed.args[0].pos == Pos("f.pl", 3, 5)
    assert typed.args[1].pos == Pos("f.pl", 3, 7)
    assert parse_text("p(a).", "other.pl")[0] == clauses[0]


def test_comments_and_clause_ends():
    text = "% a comment\np(a). % trailing\n/* block\n comment */ q(b).%x\nr(1.5). /* c */s.\n"
    assert parse_text(text) == (s("p", a), s("q", b), s("r", Num(1.5)), Atom("s"))
    with pytest.raises(ParseError):  # '.' then '/*' ends no clause, in SWI-Prolog either (test_swi_reading.py)
        parse_text("r(1.5)./* c */s.\n")
    assert parse_text("p.") == (Atom("p"),)  # '.' at the end of the file
    assert parse_text("") == ()
    assert parse_text("  % only a comment\n") == ()
    assert one("p('a.b').") == s("p", Atom("a.b"))
    assert one("p('%').") == s("p", Atom("%"))


def test_parse_file_and_read_source(tmp_path):
    path = tmp_path / "f.pl"
    path.write_text("p(é).\n".replace("é", "'é'"), encoding="utf-8")
    assert read_source(path) == "p('é').\n"
    assert parse_file(path) == (s("p", Atom("é")),)
    assert parse_file(path)[0].pos.file == str(path)


# -- robustness ----------------------------------------------------------------


def assert_located(error: EvoltError, file: str = "f.pl") -> None:
    for err in flatten(error):
        assert isinstance(err, ParseError)
        assert err.pos is not None and err.pos.file == file
        assert err.pos.line >= 1 and err.pos.column >= 1
        assert err.message
        rendered = format_error(err)
        assert rendered.startswith(f"{file}:{err.pos.line}:{err.pos.column}: error: ")


FUZZ = settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(st.one_of(st.text(), prologish_text))
def test_any_text_gives_terms_or_located_parse_errors(text):
    try:
        clauses = parse_text(text, "f.pl")
    except ParseError as err:  # ErrorList is a ParseError's sibling: both EvoltError
        assert_located(err)
    except ErrorList as err:
        assert_located(err)
    else:
        assert isinstance(clauses, tuple)


@FUZZ
@given(st.one_of(st.text(), prologish_text))
def test_collect_never_raises(text):
    clauses, errors = parse_text_collect(text, "f.pl")
    assert isinstance(clauses, tuple)
    assert len(errors) <= MAX_ERRORS
    for err in errors:
        assert_located(err)


@FUZZ
@given(st.one_of(st.binary(), prologish_text.map(lambda t: t.encode("utf-8", "surrogatepass")),
                 st.binary().map(lambda b: b"p(a).\n" + b)))
def test_any_bytes_from_a_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "f.pl"
    path.write_bytes(data)
    try:
        text = read_source(path)
        parse_text(text, "f.pl")
    except (ParseError, ErrorList) as err:
        for e in flatten(err):
            assert e.pos is not None and e.pos.file in (str(path), "f.pl")
            format_error(e)


N = 100_000


@pytest.mark.parametrize(
    "text",
    [
        pytest.param("p(" + "[" * N + "]" * N + ").", id="nested-lists"),
        pytest.param("p(" + "f(" * N + "a" + ")" * N + ").", id="nested-compounds"),
        pytest.param("p(" + "a + " * N + "a).", id="chain-plus-yfx"),
        pytest.param("p(a" + "^a" * N + ").", id="chain-caret-xfy"),
        pytest.param("p(a" + ":a" * N + ").", id="chain-typed-xfy"),
        pytest.param("p(" + "[" * N + "a|T" + "]" * N + ").", id="nested-lists-with-tails"),
        pytest.param("p :- " + ", ".join(["a"] * N) + ".", id="chain-conjunction"),
        pytest.param("p(" + "- " * N + "a).", id="chain-prefix-minus"),
        pytest.param("p :- " + "\\+ " * N + "a.", id="chain-prefix-not"),
        pytest.param("p(" + "(a + " * N + "a" + ")" * N + ").", id="nested-parenthesised-sums"),
    ],
)
def test_huge_nesting_is_a_parse_error_not_a_recursion_error(text):
    limit = sys.getrecursionlimit()
    with pytest.raises(ParseError) as info:
        parse_text(text, "deep.pl")
    assert sys.getrecursionlimit() == limit
    err = info.value
    assert f"nested more than {MAX_DEPTH} levels deep" in err.message
    assert err.pos.file == "deep.pl" and err.pos.line == 1
    assert err.hint
    format_error(err)


@pytest.mark.parametrize("opener", ["(", "["])
def test_huge_unclosed_brackets(opener):
    err = error_of(opener * N)
    assert err.message == f"missing {')' if opener == '(' else ']'!r} before the end of the file"
    assert err.pos == Pos("t.pl", 1, N + 1)  # just after the last bracket


def test_huge_redundant_parentheses_are_fine():
    """Parentheses add no nesting: p(((...a...))) is just p(a)."""
    assert parse_text("p(" + "(" * N + "a" + ")" * N + ").") == (s("p", a),)


def test_depth_limit_boundary():
    ok = "p(" * (MAX_DEPTH - 1) + "a" + ")" * (MAX_DEPTH - 1) + "."
    assert one(ok).depth == MAX_DEPTH - 1
    too_deep = "p(" * (MAX_DEPTH + 1) + "a" + ")" * (MAX_DEPTH + 1) + "."
    assert "levels deep" in error_of(too_deep).message


def test_long_flat_lists_are_fine():
    """A list's tail is not nesting: a 100 000-element log entry is legal."""
    n = 20_000
    (term,) = parse_text("p([" + ", ".join(["1"] * n) + "]).")
    assert len(list_items(term.args[0])) == n


def test_nested_tails_are_a_flat_list():
    """[a|[a|[a|...]]] is the list [a, a, a, ...]; tails do not count as nesting."""
    n = 10_000
    (term,) = parse_text("p(" + "[a|" * n + "[]" + "]" * n + ").")
    assert list_items(term.args[0]) == (a,) * n


def test_error_count_is_capped():
    clauses, errors = parse_text_collect("p(.\n" * (MAX_ERRORS + 20), "f.pl")
    assert len(errors) == MAX_ERRORS


# -- messages for the common mistakes --------------------------------------------


def test_missing_period_between_clauses():
    err = error_of("p(a)\nq(b).\n")
    assert err.message == "missing '.' at the end of the clause"
    assert err.pos == Pos("t.pl", 1, 5)  # just after p(a)
    assert err.hint == "end every clause with '.'"
    assert err.source_line == "p(a)"


def test_missing_period_at_end_of_file():
    clauses, errors = parse_text_collect("p(a).\nq(b)\n", "t.pl")
    assert clauses == (s("p", a),)
    (err,) = errors
    assert err.message == "missing '.' at the end of the last clause"
    assert err.pos == Pos("t.pl", 2, 5)
    assert err.hint == "end every clause with '.'"


def test_unbalanced_closing_parenthesis():
    err = error_of("p(a)).\n")
    assert err.message == "unbalanced ')'"
    assert err.pos == Pos("t.pl", 1, 5)
    assert err.hint == "this bracket closes nothing that is open here"


def test_unbalanced_closing_square_bracket():
    err = error_of("p([a])].\n")
    assert err.message == "unbalanced ']'"
    assert err.pos == Pos("t.pl", 1, 7)
    assert err.hint == "this bracket closes nothing that is open here"


def test_mismatched_bracket_names_the_open_one():
    err = error_of("p([a)].\n")
    assert err.message == "unbalanced ')': the '[' opened at line 1, column 3 is still open"
    assert err.pos == Pos("t.pl", 1, 5)
    assert err.hint == "close the '[' with ']' first"


def test_missing_closing_parenthesis_at_end_of_file():
    err = error_of("p(a).\nq(a, [b]\n")
    assert err.message == "missing ')' before the end of the file"
    assert err.pos == Pos("t.pl", 2, 9)
    assert err.hint == "the '(' opened at line 2, column 2 is never closed"


def test_missing_closing_parenthesis_before_the_period():
    err = error_of("p(a.\n")
    assert err.message == "missing ')' before the end of the clause"
    assert err.pos == Pos("t.pl", 1, 4)
    assert err.hint == "the '(' opened at line 1, column 2 is never closed"


def test_missing_comma_inside_brackets_points_at_the_open_bracket():
    err = error_of("p(a\nq(b)).\n")
    assert err.message == "unexpected 'q'"
    assert err.pos == Pos("t.pl", 2, 1)
    assert err.hint == "the '(' opened at line 1, column 2 is still open here"


def test_unterminated_quoted_atom():
    err = error_of("p(a).\nq('abc).\n")
    assert err.message == "unterminated quoted atom"
    assert err.pos == Pos("t.pl", 2, 3)
    assert err.hint == "close it with ' on the same line"


def test_unterminated_block_comment():
    clauses, errors = parse_text_collect("p.\n  /* hello\nq.\n", "t.pl")
    assert clauses == (Atom("p"),)
    (err,) = errors
    assert err.message == "unterminated block comment"
    assert err.pos == Pos("t.pl", 2, 3)
    assert err.hint == "close it with */"


def test_period_not_followed_by_whitespace():
    err = error_of("p(a).q(b).\n")
    assert err.message == "'.' must be followed by whitespace to end a clause"
    assert err.pos == Pos("t.pl", 1, 5)
    assert err.hint == "put a space or a newline after the '.'"


def test_double_quotes():
    err = error_of('p("a").\n')
    assert err.message == "double-quoted strings are not supported"
    assert err.pos == Pos("t.pl", 1, 3)
    assert err.hint == "write atoms in 'single quotes'"


def test_unexpected_character():
    err = error_of("p(a) & q.\n")
    assert err.message == "unexpected character '&'"
    assert err.pos == Pos("t.pl", 1, 6)


def test_non_utf8_file(tmp_path):
    path = tmp_path / "bad.pl"
    path.write_bytes(b"p(a).\nq(\xff\xfe).\n")
    with pytest.raises(ParseError) as info:
        read_source(path)
    err = info.value
    assert err.message == "the file is not valid UTF-8 (byte 0xff)"
    assert err.pos == Pos(str(path), 2, 3)
    assert err.hint == "save the file as UTF-8"
    assert err.source_line.startswith("q(")


def test_missing_file(tmp_path):
    path = tmp_path / "nope.pl"
    with pytest.raises(ParseError) as info:
        parse_file(path)
    assert info.value.message == "no such file"
    assert str(info.value.pos) == str(path)
    assert format_error(info.value) == f"{path}: error: no such file"


def test_directory_given_as_a_file(tmp_path):
    with pytest.raises(ParseError) as info:
        read_source(tmp_path)
    assert info.value.message == "is a directory, not a file"
    assert str(info.value.pos) == str(tmp_path)
    assert info.value.hint == "give the .pl files inside it"


def test_every_error_of_a_file_is_reported_and_good_clauses_kept():
    text = "good(1).\np(a\nq(b)).\nr([x])].\ngood(2).\ns('open).\n"
    clauses, errors = parse_text_collect(text, "t.pl")
    assert [e.pos.line for e in errors] == [3, 4, 6]
    assert [e.message for e in errors] == ["unexpected 'q'", "unbalanced ']'", "unterminated quoted atom"]
    assert s("good", Num(1)) in clauses and s("good", Num(2)) in clauses
    with pytest.raises(ErrorList) as info:
        parse_text(text, "t.pl")
    assert len(info.value.errors) == 3


def test_unterminated_quote_keeps_the_next_clause():
    from evolt_cli.syntax.parser import parse_text_collect

    clauses, errors = parse_text_collect("p('abc).\nq.\nr(1).\n", "t.pl")
    assert [str(e) for e in errors] == ["t.pl:1:3: unterminated quoted atom"]
    assert len(clauses) == 2
