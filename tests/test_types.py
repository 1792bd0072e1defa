"""The type system (docs/background-knowledge.md#types): matching, aliases, classes, validation, hints."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, mklist
from evolt_cli.knowledge.types import TypeSystem, Value


def term(text: str):
    return parse_text(f"p({text}).")[0].args[0]


def with_decls(*texts: str, base: TypeSystem | None = None) -> TypeSystem:
    ts = base if base is not None else TypeSystem.standard_core()
    for text in texts:
        for clause in parse_text(text):
            assert ts.add_declaration(clause, clause.pos), text
    return ts


@pytest.fixture(scope="module")
def std() -> TypeSystem:
    """The type table as bk/std.pl declares it."""
    return load_bk([], use_std=True).types


def test_std_pl_declares_the_papers_table(std):
    core = TypeSystem.standard_core()
    assert std.known_types() == core.known_types() == (
        "angl", "angle", "bool", "dist", "num", "obj", "pos", "truthVal",
    )
    assert std.classes == core.classes
    assert std.products == {"pos": ("num", "num")}
    assert std.supertype["dist"] == std.supertype["angle"] == "num"


# -- matching ------------------------------------------------------------------


@pytest.mark.parametrize(
    "value_type, declared, expected",
    [
        ("num", "num", True),  # equal
        ("pos", "pos", True),
        ("dist", "num", True),  # subtype
        ("angle", "num", True),
        ("num", "dist", False),  # not the other way round
        ("dist", "angle", False),  # siblings
        ("bool", "num", False),
        ("obj", "num", False),
        ("pos", "num", False),
        ("num", "arith", True),  # class containing the type
        ("dist", "arith", True),
        ("pos", "arith", True),
        ("angle", "arith", True),  # class containing a supertype (num)
        ("bool", "arith", False),
        ("obj", "arith", False),
        ("angle", "spatial", True),
        ("num", "spatial", False),  # a class of subtypes does not contain the supertype
        ("bool", "logic", True),
        ("obj", "comp", True),
        ("dist", "comp", True),
        ("pos", "comp", False),
        ("angl", "angle", True),  # aliases on either side
        ("angle", "angl", True),
        ("angl", "num", True),
        ("truthVal", "logic", True),
        ("truthVal", "bool", True),
        ("num", "nosuchtype", False),
        ("nosuchtype", "num", False),
    ],
)
def test_matching_rule(std, value_type, declared, expected):
    assert std.matches(value_type, declared) is expected


def test_transitive_subtypes_and_user_declarations(std):
    ts = with_decls(
        "type(cm, dist). type(mm, cm). alias(millimetre, mm). class(lengths, [dist]). class(aliased, [angl]).",
        base=TypeSystem.standard_core(),
    )
    assert ts.matches("mm", "cm") and ts.matches("mm", "dist") and ts.matches("mm", "num")
    assert ts.matches("millimetre", "num")
    assert ts.ancestors("millimetre") == ("mm", "cm", "dist", "num")
    assert ts.matches("mm", "arith")  # class containing a supertype, two levels up
    assert ts.matches("mm", "lengths")
    assert not ts.matches("num", "lengths")
    assert ts.matches("angle", "aliased")  # class members are resolved through aliases
    assert not ts.matches("dist", "aliased")


def test_resolve_is_type_is_class(std):
    assert std.resolve("angl") == "angle"
    assert std.resolve("truthVal") == "bool"
    assert std.resolve("arith") == "arith"
    assert std.resolve("dst") is None
    assert std.is_type("angl") and not std.is_class("angl")
    assert std.is_class("spatial") and not std.is_type("spatial")


def test_alias_cycles_and_supertype_cycles_terminate():
    ts = with_decls("alias(a, b). alias(b, a). type(x, y). type(y, x).")
    assert ts.resolve("a") is None
    assert not ts.matches("a", "num")
    assert set(ts.ancestors("x")) == {"x", "y"}
    assert ts.matches("x", "y") and ts.matches("y", "x")
    assert ts.validate(Atom("k"), "x") == Atom("k")


def test_declarations_add_up():
    ts = with_decls("class(arith, [bool]).")
    assert ts.classes["arith"] == {"num", "pos", "dist", "bool"}


@pytest.mark.parametrize(
    "text",
    ["type(3).", "type(p, 3).", "type(p, []).", "type(p, [num, 3]).", "alias(a, 3).", "alias(A, b).",
     "class(c, notalist).", "class(c, [1]).", "class(3, [num])."],
)
def test_malformed_declarations(text):
    ts = TypeSystem.standard_core()
    with pytest.raises(ValueError) as info:
        ts.add_declaration(parse_text(text)[0])
    assert str(info.value)


@pytest.mark.parametrize("text", ["key(obj_pos, 1).", "type(a, b, c).", "foo(num).", "types(num)."])
def test_other_facts_are_not_declarations(text):
    assert TypeSystem.standard_core().add_declaration(parse_text(text)[0]) is False


# -- validation ----------------------------------------------------------------


@pytest.mark.parametrize(
    "text, type_name, normal",
    [
        ("3", "num", Num(3)),
        ("-2.5", "num", Num(-2.5)),
        ("1.0e-3", "dist", Num(1.0e-3)),
        ("90", "angle", Num(90)),
        ("90", "angl", Num(90)),
        ("0", "bool", Num(0)),
        ("1", "bool", Num(1)),
        ("1", "truthVal", Num(1)),
        ("ball", "obj", Atom("ball")),
        ("[ball]", "obj", Atom("ball")),  # a one-atom list is the same object
        ("'Huey'", "obj", Atom("Huey")),
        ("[9, 14]", "pos", mklist([Num(9), Num(14)])),
        ("[9.5, -14]", "pos", mklist([Num(9.5), Num(-14)])),
    ],
)
def test_valid_values(std, text, type_name, normal):
    assert std.validate(term(text), type_name) == normal


def test_bool_is_normalised_to_an_integer(std):
    value = std.validate(Num(1.0), "bool")
    assert value == Num(1) and type(value.value) is int


@pytest.mark.parametrize(
    "text, type_name, message",
    [
        ("a", "num", "a num value must be a number"),
        ("[1]", "num", "a num value must be a number"),
        ("X", "dist", "a dist value must be a number"),
        ("2", "bool", "a bool value must be 0 or 1"),
        ("-1", "truthVal", "a truthVal value must be 0 or 1"),
        ("0.5", "bool", "a bool value must be 0 or 1"),
        ("yes", "bool", "a bool value must be 0 or 1"),
        ("3", "obj", "an obj value must be an atom (an object identifier)"),
        ("[a, b]", "obj", "an obj value must be an atom (an object identifier)"),
        ("f(a)", "obj", "an obj value must be an atom (an object identifier)"),
        ("[1, 2, 3]", "pos", "a pos value is a list of 2 (num, num)"),
        ("[1]", "pos", "a pos value is a list of 2 (num, num)"),
        ("7", "pos", "a pos value is a list of 2 (num, num)"),
        ("[1|T]", "pos", "a pos value is a list of 2 (num, num)"),
        ("[a, 2]", "pos", "a num value must be a number"),
        ("3", "dst", "unknown type 'dst'"),
        ("3", "arith", "unknown type 'arith'"),  # a class is not a type of values
    ],
)
def test_invalid_values(std, text, type_name, message):
    with pytest.raises(ValueError) as info:
        std.validate(term(text), type_name)
    assert str(info.value) == message


def test_user_product_types_and_subtypes_of_products():
    ts = with_decls(
        "type(pos3, [num, num, num]). type(seg, [pos, pos]). type(grid, pos). type(color). "
        "type(steps, [dist, angl])."
    )
    assert ts.validate(term("[1, 2, 3]"), "pos3") == mklist([Num(1), Num(2), Num(3)])
    with pytest.raises(ValueError, match="a pos3 value is a list of 3"):
        ts.validate(term("[1, 2]"), "pos3")
    seg = ts.validate(term("[[0, 0], [3, 4]]"), "seg")
    assert seg == mklist([mklist([Num(0), Num(0)]), mklist([Num(3), Num(4)])])
    with pytest.raises(ValueError, match="a pos value is a list of 2"):
        ts.validate(term("[[0, 0], 3]"), "seg")
    assert ts.validate(term("[1, 2]"), "grid") == mklist([Num(1), Num(2)])  # a subtype of a product
    with pytest.raises(ValueError):
        ts.validate(term("[1, 2, 3]"), "grid")
    assert ts.validate(term("[2, 90]"), "steps") == mklist([Num(2), Num(90)])
    with pytest.raises(ValueError, match="must be a number"):
        ts.validate(term("[2, left]"), "steps")
    # a user's own base type takes any ground term, but no variables
    assert ts.validate(term("rgb(1, 2, 3)"), "color") == term("rgb(1, 2, 3)")
    with pytest.raises(ValueError, match="must not contain variables"):
        ts.validate(term("rgb(1, X, 3)"), "color")


@given(st.one_of(st.integers(), st.floats(allow_nan=False, allow_infinity=False)))
def test_every_number_is_a_num_a_dist_and_an_angle(value):
    ts = TypeSystem.standard_core()
    for type_name in ("num", "dist", "angle", "angl"):
        assert ts.validate(Num(value), type_name) == Num(value)


@given(st.integers(), st.integers())
def test_pos_accepts_exactly_two_numbers(x, y):
    ts = TypeSystem.standard_core()
    assert ts.validate(mklist([Num(x), Num(y)]), "pos") == mklist([Num(x), Num(y)])
    with pytest.raises(ValueError):
        ts.validate(mklist([Num(x), Num(y), Num(x)]), "pos")


def test_values_compare_by_type_and_content():
    assert Value(Num(3), "dist") == Value(Num(3.0), "dist")
    assert Value(Num(3), "dist") != Value(Num(3), "num")
    assert Value(Atom("ball"), "obj") == Value(Atom("ball"), "obj")


# -- hints ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "typo, closest",
    [("dst", "dist"), ("distance", "dist"), ("pso", "pos"), ("bol", "bool"), ("nmu", "num"),
     ("Num", "num"), ("objs", "obj"), ("arithm", "arith"), ("logik", "logic"), ("truthval", "truthVal")],
)
def test_closest_type(std, typo, closest):
    assert std.closest(typo) == closest
    assert std.unknown_type_hint(typo).startswith(f"did you mean '{closest}'? known types: ")


def test_closest_never_suggests_the_name_itself(std):
    assert std.closest("arith") != "arith"
    assert std.closest("num") != "num"


def test_hint_without_a_close_type_lists_the_known_types(std):
    assert std.closest("xyzzy") is None
    assert std.unknown_type_hint("xyzzy") == (
        "known types: angl, angle, bool, dist, num, obj, pos, truthVal; declare new ones with type/1 or type/2"
    )


def test_user_types_are_suggested():
    ts = with_decls("type(velocity, num).")
    assert ts.closest("velocty") == "velocity"
    assert "velocity" in ts.known_types()
