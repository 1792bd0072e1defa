"""bk/std.pl: every docs/std.md relation on values where it must hold and where it must not."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.syntax.terms import Num
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from values import ang, b, n, o, pos  # noqa: F401

BK = load_bk([])
ENGINE = Engine(BK)

SPEC9 = [
    ("add_to", 3), ("sub_from", 3), ("mult_by", 3), ("set_to", 3), ("scaled_add", 3),
    ("rotated_by", 3), ("rotated_by_neg", 3), ("travel_x", 3), ("travel_y", 3), ("obj_set_to", 3),
    ("incremented", 2), ("decremented", 2), ("offset", 2), ("scaled", 2), ("increased", 2),
    ("decreased", 2), ("rotated", 2), ("shifted", 2), ("moved_along_x", 2), ("moved_along_y", 2),
    ("became_true", 2), ("became_false", 2), ("toggled", 2), ("acquired", 2), ("released", 2),
    ("left_of", 2),
]  # fmt: skip


def prove(name: str, *args: Value):
    outcome = ENGINE.prove(BK.candidates[(name, len(args))], args, Context())
    assert outcome.error is None and not outcome.step_limited
    return outcome.solutions


def holds(name: str, *args: Value) -> bool:
    return bool(prove(name, *args))


def constants(name: str, *args: Value):
    return [s.constants for s in prove(name, *args)]


def test_every_spec9_relation_is_a_candidate():
    for key in SPEC9:
        assert key in BK.candidates, key
    assert ENGINE.warnings == []


def test_type_table():
    ts = BK.types
    assert ts.resolve("angl") == "angle" and ts.resolve("truthVal") == "bool"
    assert ts.matches("dist", "num") and ts.matches("angle", "num") and not ts.matches("num", "dist")
    assert ts.matches("pos", "arith") and ts.matches("obj", "comp") and ts.matches("angle", "spatial")
    assert ts.matches("bool", "logic") and not ts.matches("pos", "logic")


CASES = [
    # relation, args, must hold
    ("add_to", (n(2), n(3), n(5)), True),
    ("add_to", (n(0.1), n(0.2), n(0.3)), True),
    ("add_to", (n(2), n(3), n(6)), False),
    ("add_to", (n(2), n(3), n(5.001)), False),
    ("sub_from", (n(5), n(3), n(2)), True),
    ("sub_from", (n(5), n(3), n(8)), False),
    ("sub_from", (n(0.3), n(0.1), n(0.2)), True),
    ("mult_by", (n(4), n(2.5), n(10)), True),
    ("mult_by", (n(0.1), n(3), n(0.3)), True),
    ("mult_by", (n(4), n(2), n(6)), False),
    ("set_to", (n(1), n(7), n(7)), True),
    ("set_to", (n(1), n(7), n(7.0000000001)), True),
    ("set_to", (n(1), n(7), n(1)), False),
    ("rotated_by", (ang(90), ang(90), ang(180)), True),
    ("rotated_by", (ang(270), ang(180), ang(90)), True),
    ("rotated_by", (ang(300), ang(60), ang(0)), True),
    ("rotated_by", (ang(300), ang(60), ang(359.9999999999)), True),
    ("rotated_by", (ang(299.9999999999), ang(60), ang(0)), True),
    ("rotated_by", (ang(300.0000000001), ang(60), ang(0)), True),
    ("rotated_by", (ang(0.1), ang(0.2), ang(0.3)), True),
    ("rotated_by", (ang(90), ang(90), ang(90)), False),
    ("rotated_by", (ang(300), ang(60), ang(1)), False),
    ("rotated_by", (ang(300), ang(60), ang(359)), False),
    ("rotated_by_neg", (ang(90), ang(90), ang(0)), True),
    ("rotated_by_neg", (ang(0), ang(90), ang(270)), True),
    ("rotated_by_neg", (ang(10), ang(10.0000000001), ang(0)), True),
    ("rotated_by_neg", (ang(10), ang(10.0000000001), ang(359.9999999999)), True),
    ("rotated_by_neg", (ang(0), ang(90), ang(90)), False),
    ("travel_x", (pos(9, 14), n(3), pos(15, 14)), True),
    ("travel_x", (pos(9, 14), n(3), pos(15, 15)), False),
    ("travel_y", (pos(9, 14), n(2), pos(9, 10)), True),
    ("travel_y", (pos(9, 14), n(2), pos(8, 10)), False),
    ("obj_set_to", (o("none"), o("ball"), o("ball")), True),
    ("obj_set_to", (o("none"), o("ball"), o("cup")), False),
    ("incremented", (n(4), n(5)), True),
    ("incremented", (n(0.1), n(1.1)), True),
    ("incremented", (n(4), n(6)), False),
    ("decremented", (n(4), n(3)), True),
    ("decremented", (n(4), n(5)), False),
    ("offset", (n(4), n(10)), True),
    ("scaled", (n(4), n(10)), True),
    ("increased", (n(4), n(4.5)), True),
    ("increased", (n(4), n(4)), False),
    ("increased", (n(4), n(3)), False),
    ("increased", (n(0.3), n(0.1 + 0.2)), True),  # exact: 0.30000000000000004 > 0.3
    ("decreased", (n(4), n(3)), True),
    ("decreased", (n(4), n(4)), False),
    ("decreased", (n(4), n(5)), False),
    ("rotated", (ang(90), ang(180)), True),
    ("shifted", (pos(1, 2), pos(4, 0)), True),
    ("moved_along_x", (pos(1, 2), pos(4, 2)), True),
    ("moved_along_x", (pos(1, 2), pos(4, 2.0000000001)), True),
    ("moved_along_x", (pos(1, 2), pos(4, 3)), False),
    ("moved_along_x", (pos(1, 2), pos(1.0000000001, 2)), False),
    ("moved_along_y", (pos(1, 2), pos(1, 5)), True),
    ("moved_along_y", (pos(1, 2), pos(2, 5)), False),
    ("moved_along_y", (pos(1, 2), pos(1, 2)), False),
    ("became_true", (b(0), b(1)), True),
    ("became_true", (b(1), b(0)), False),
    ("became_true", (b(1), b(1)), False),
    ("became_false", (b(1), b(0)), True),
    ("became_false", (b(0), b(1)), False),
    ("toggled", (b(0), b(1)), True),
    ("toggled", (b(1), b(0)), True),
    ("toggled", (b(1), b(1)), False),
    ("acquired", (o("none"), o("ball")), True),
    ("acquired", (o("cup"), o("ball")), False),
    ("acquired", (o("none"), o("none")), False),
    ("released", (o("ball"), o("none")), True),
    ("released", (o("ball"), o("cup")), False),
    ("left_of", (pos(1, 5), pos(2, 0)), True),
    ("left_of", (pos(2, 5), pos(2, 0)), False),
    ("left_of", (pos(3, 5), pos(2, 0)), False),
]


@pytest.mark.parametrize("name, args, expected", CASES, ids=lambda v: v if isinstance(v, str) else None)
def test_std_relation(name, args, expected):
    assert holds(name, *args) is expected


def test_subtypes_fit_num_relations():
    assert holds("add_to", Value(Num(2), "dist"), n(1), n(3))
    assert holds("travel_x", pos(0, 0), Value(Num(3), "dist"), pos(6, 0))


def test_relations_do_not_match_other_types():
    assert not holds("add_to", pos(1, 2), n(1), pos(2, 3))
    assert not holds("rotated", n(10), n(20))  # num is not an angle


@pytest.mark.parametrize(
    "name, args, expected",
    [
        ("scaled_add", (n(1), n(3), n(7)), [(("C", 2),)]),
        ("travel_x", (pos(9, 14), n(3), pos(15, 14)), [(("C", 2),)]),
        ("travel_x", (pos(15, 14), n(3), pos(9, 14)), [(("C", -2),)]),
        ("travel_y", (pos(9, 14), n(2), pos(9, 10)), [(("C", -2),)]),
        ("offset", (n(4), n(10)), [(("C", 6),)]),
        ("scaled", (n(4), n(10)), [(("C", 2.5),)]),
        ("scaled", (n(0), n(0)), [()]),
        ("rotated", (ang(90), ang(180)), [(("C", 90),)]),
        ("rotated", (ang(90), ang(0)), [(("C", 270),)]),
        ("rotated", (ang(350), ang(20)), [(("C", 30),)]),
        ("shifted", (pos(1, 2), pos(4, 0)), [(("CX", 3), ("CY", -2))]),
    ],
)
def test_theory_constants_of_std(name, args, expected):
    assert constants(name, *args) == expected


def test_rotated_constant_tolerates_noise_and_wrap():
    ((c,),) = constants("rotated", ang(350), ang(19.9999999999))
    assert c[0] == "C" and Tolerance().eq(c[1], 30)
    rel = BK.candidates[("rotated", 2)]
    again = ENGINE.prove(rel, (ang(340.0000000001), ang(10)), Context(), constants={"C": 30})
    assert again.solutions


def test_scaled_add_with_constant_bound():
    rel = BK.candidates[("scaled_add", 3)]
    assert ENGINE.prove(rel, (n(1), n(5), n(11)), Context(), constants={"C": 2}).solutions
    assert not ENGINE.prove(rel, (n(1), n(5), n(12)), Context(), constants={"C": 2}).solutions


angles = st.floats(min_value=0, max_value=359.999, allow_nan=False)
noise = st.floats(min_value=-1e-10, max_value=1e-10)


@given(angles, angles, noise)
def test_rotated_by_holds_for_the_wrapped_sum(a, g, eps):
    target = (a + g) % 360 + eps
    assert holds("rotated_by", ang(a), ang(g), ang(target))
    assert not holds("rotated_by", ang(a), ang(g), ang((a + g + 1) % 360))


@given(angles, angles, noise)
def test_rotated_by_neg_holds_for_the_wrapped_difference(a, g, eps):
    assert holds("rotated_by_neg", ang(a), ang(g), ang((a - g) % 360 + eps))
    assert not holds("rotated_by_neg", ang(a), ang(g), ang((a - g + 0.5) % 360))
