"""The printer is the parser's inverse (docs/logs.md#syntax-of-every-file; docs/DESIGN.md).

Property: for every term the parser can produce, ``parse(term_to_text(t) + ".")``
gives back exactly ``t`` -- same atoms, same int/float kinds, same anonymous
variables.  Plus a few pinned renderings and text -> parse -> print -> parse
stability on every shipped data and background knowledge file.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evolt_cli.syntax.parser import parse_file, parse_text
from evolt_cli.syntax.printer import format_float, quote_atom, term_to_text
from evolt_cli.syntax.terms import NIL, Atom, Num, Struct, Var

from strategies import atom_names, floats, operator_terms, strict, terms

REPO = Path(__file__).resolve().parent.parent
SETTINGS = settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def roundtrip(term):
    text = term_to_text(term)
    clauses = parse_text(text + ".", "rt.pl")
    assert len(clauses) == 1, text
    return text, clauses[0]


@SETTINGS
@given(terms)
@example(Struct("[]", (Var("_", -1),)))  # a functor named [] must be quoted: '[]'(_)
@example(Struct("-", (Struct("**", (Num(3), Num(2))),)))  # - (3**2), not (-3)**2
@example(Struct("-", (Struct("^", (Num(0), Atom("a"))),)))
def test_print_parse_roundtrip(term):
    text, back = roundtrip(term)
    assert strict(back) == strict(term), f"{text!r} read back as {term_to_text(back)!r}"


@settings(max_examples=1500, deadline=None)
@given(operator_terms)
def test_operator_nests_roundtrip(term):
    """Every docs/logs.md#syntax-of-every-file operator nested in random priorities, with the fewest parentheses."""
    text, back = roundtrip(term)
    assert strict(back) == strict(term), f"{text!r} read back as {term_to_text(back)!r}"


@SETTINGS
@given(terms)
def test_printing_is_idempotent(term):
    text, back = roundtrip(term)
    assert term_to_text(back) == text


@SETTINGS
@given(atom_names)
def test_atoms_roundtrip(name):
    _, back = roundtrip(Atom(name))
    assert back == Atom(name)
    _, back = roundtrip(Struct(name, (Atom("x"),)))
    assert back == Struct(name, (Atom("x"),))


@SETTINGS
@given(floats)
def test_floats_stay_floats(value):
    text = format_float(value)
    assert "." in text
    (back,) = parse_text(text + ".")
    assert isinstance(back.value, float) and (back.value == value)
    assert math.copysign(1, back.value) == math.copysign(1, value)


@given(st.integers())
def test_ints_stay_ints(value):
    (back,) = parse_text(term_to_text(Num(value)) + ".")
    assert type(back.value) is int and back.value == value


@pytest.mark.parametrize(
    "term, text",
    [
        (Atom("foo"), "foo"),
        (Atom("Huey"), "'Huey'"),
        (Atom("it's"), "'it\\'s'"),
        (Atom("a\\b"), "'a\\\\b'"),
        (Atom("two\nlines"), "'two\\nlines'"),
        (Atom(""), "''"),
        (NIL, "[]"),
        (Atom("-"), "'-'"),
        (Atom("is"), "'is'"),
        (Num(-3), "-3"),
        (Num(3.0), "3.0"),
        (Num(1e-5), "1.0e-5"),
        (Num(1e16), "1.0e16"),
        (Struct("-", (Num(3),)), "- 3"),
        (Struct("-", (Atom("a"), Num(-3))), "a - -3"),
        (Struct(":", (Atom("x"), Num(-3))), "x: -3"),
        (Struct(":", (Struct("-", (Atom("x"), Num(5))), Atom("num"))), "x - 5:num"),
        (Struct("-", (Atom("x"), Struct(":", (Num(5), Atom("num"))))), "x - (5:num)"),
        (Struct("*", (Struct("+", (Atom("a"), Atom("b"))), Atom("c"))), "(a + b) * c"),
        (Struct("-", (Atom("a"), Struct("-", (Atom("b"), Atom("c"))))), "a - (b - c)"),
        (Struct("-", (Struct("-", (Atom("a"), Atom("b"))), Atom("c"))), "a - b - c"),
        (Struct("^", (Atom("a"), Struct("^", (Atom("b"), Atom("c"))))), "a^b^c"),
        (Struct("**", (Struct("**", (Atom("a"), Atom("b"))), Atom("c"))), "(a**b)**c"),
        (Struct("f", (Struct(",", (Atom("a"), Atom("b"))),)), "f((a, b))"),
        (Struct("[]", (Atom("a"),)), "'[]'(a)"),
        (Struct("[|]", (Atom("a"), Var("T"))), "[a|T]"),
        (Struct(":-", (Atom("p"), Struct(",", (Atom("q"), Struct("\\+", (Atom("r"),)))))), "p :- q, \\+ r"),
        (Struct("mod", (Var("X"), Num(360))), "X mod 360"),
    ],
)
def test_pinned_renderings(term, text):
    assert term_to_text(term) == text
    (back,) = parse_text(text + ".")
    assert strict(back) == strict(term)


def test_quote_atom():
    assert quote_atom("move_forward") == "move_forward"
    assert quote_atom("Move") == "'Move'"
    assert quote_atom("mod") == "'mod'"
    assert quote_atom("a b") == "'a b'"


SHIPPED = sorted(
    p for p in list((REPO / "data").glob("*/*.pl")) + list((REPO / "bk").glob("*.pl"))
)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(REPO)))
def test_shipped_files_are_stable(path):
    """text -> parse -> print -> parse gives the same clauses, and printing is a fixed point."""
    first = parse_file(path)
    assert first, f"{path} has no clauses"
    printed = "".join(term_to_text(c) + ".\n" for c in first)
    second = parse_text(printed, "printed.pl")
    assert [strict(c) for c in second] == [strict(c) for c in first]
    assert "".join(term_to_text(c) + ".\n" for c in second) == printed


def test_std_bk_is_among_shipped_files():
    assert REPO / "bk" / "std.pl" in SHIPPED
