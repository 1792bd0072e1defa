"""The conditions step (docs/conditions.md): tests, the search, requirements, merging."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.errors import BKError
from evolt_cli.knowledge.bk import knowledge_from_terms, load_bk
from evolt_cli.knowledge.engine import Engine
from evolt_cli.knowledge.types import Value
from evolt_cli.pipeline.conditions import (
    ConditionLog,
    ConditionProver,
    condition_relations,
    conditions,
    merge,
    record,
    requirements,
    search,
    truth_table,
)
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, Struct

X, FRONT, BAT = Atom("x"), Atom("front"), Atom("battery")


def num(v):
    return Value(Num(v), "num")


def obj(name):
    return Value(Atom(name), "obj")


def log_of(rows, prover=None):
    """rows: (pre dict, params, features with an effect)."""
    log = ConditionLog()
    for pre, params, eff in rows:
        record(log, pre, params, eff, pre, prover)
    return log


def chosen(log, feature, **kw):
    c = conditions(log, [feature], **kw)[feature]
    return None if c.tests is None else [t.text for t in c.tests]


def test_a_plain_value_test_separates():
    rows = [({FRONT: obj("free"), X: num(1)}, (), {X}),
            ({FRONT: obj("wall"), X: num(2)}, (), set()),
            ({FRONT: obj("free"), X: num(3)}, (), {X})]
    assert chosen(log_of(rows), X) == ["front = free"]


def test_ties_go_to_the_first_text():
    # `front \= wall` and `front = free` separate alike; "=" sorts before "\\"
    rows = [({FRONT: obj("free")}, (), {X}), ({FRONT: obj("wall")}, (), set())]
    log = log_of(rows)
    texts = [t.text for t, _ in truth_table(log)]
    assert texts == sorted(texts)
    assert chosen(log, X) == ["front = free"]


def test_numeric_thresholds():
    rows = [({BAT: num(b)}, (), {X} if b >= 20 else set()) for b in (5, 20, 35, 10, 50)]
    assert chosen(log_of(rows), X) == ["battery >= 20"]


def test_two_tests_when_one_is_not_enough():
    hold, front = Atom("holding"), FRONT
    rows = []
    for h, f in itertools.product(("none", "box"), ("free", "wall")):
        rows.append(({hold: obj(h), front: obj(f)}, (), {X} if (h == "box" and f == "free") else set()))
    log = log_of(rows)
    assert chosen(log, X, max_tests=1) is None
    assert chosen(log, X) == ["front = free", "holding = box"]


def test_present_and_absent():
    ball = Struct("obj_pos", (Atom("ball"),))
    rows = [({ball: obj("a")}, (), {X}), ({}, (), set()), ({ball: obj("b")}, (), {X})]
    assert chosen(log_of(rows), X) == ["present(obj_pos(ball))"]


def test_parameters_are_subjects():
    rows = [({}, (num(p),), {X} if p <= 3 else set()) for p in (1, 3, 5, 7)]
    assert chosen(log_of(rows), X) == ["param(1) =< 3"]


def test_min_support_allows_misclassified_occurrences():
    rows = [({BAT: num(b)}, (), {X} if b >= 20 else set()) for b in (5, 20, 35, 10, 50)]
    rows.append(({BAT: num(40)}, (), set()))  # a blocked move with a full battery
    log = log_of(rows)
    assert chosen(log, X) is None
    c = conditions(log, [X], min_support=0.8)[X]
    assert [t.text for t in c.tests] == ["battery >= 20"] and c.misclassified == 1 and c.budget == 1


def test_always_effects_and_never_effects_need_no_condition():
    rows = [({BAT: num(1)}, (), {X}), ({BAT: num(2)}, (), {X})]
    assert conditions(log_of(rows), [X, BAT]) == {}


ROBOT_BK = """
type(num). type(pos, [num, num]). type(angle, num). type(obj).
clear_ahead(P:pos) :- pre(r_orient, 90), clear_east(P).
clear_east([X, _]:pos) :- pre(wall_x, W), X + 1 < W.
peeks(P:pos) :- post(r_pos, P).
bad(P:num) :- Y is P + foo.
loops(P:num) :- loops(P).
"""


def robot_prover():
    bk = knowledge_from_terms(parse_text(ROBOT_BK, "robot.pl"))
    rel = condition_relations(bk)
    return bk, ConditionProver(Engine(bk, max_steps=200), bk.types, rel)


def pos(x, y):
    from evolt_cli.syntax.terms import mklist

    return Value(mklist([Num(x), Num(y)]), "pos")


def test_condition_relations_are_the_typed_arity_one_predicates():
    bk, prover = robot_prover()
    assert sorted(prover.relations) == [("bad", 1), ("clear_ahead", 1), ("clear_east", 1), ("loops", 1), ("peeks", 1)]
    assert all(k[1] == 1 for k in prover.relations)


def test_condition_relations_read_the_pre_state_and_post_fails():
    bk, prover = robot_prover()
    rp, wall = Atom("r_pos"), Atom("wall_x")
    rows = []
    for x in (1, 5, 9, 10):
        pre = {rp: pos(x, 3), wall: num(11), Atom("r_orient"): Value(Num(90), "angle")}
        rows.append((pre, (), {rp} if x + 1 < 11 else set()))
    log = log_of(rows, prover)
    table = {t.text: b for t, b in truth_table(log)}
    assert table["clear_east(r_pos)"] == 0b0011 | 0b0100  # x = 1, 5, 9 are clear
    assert table["peeks(r_pos)"] == 0  # post/2 fails inside conditions
    assert table["bad(wall_x)"] == 0 and table["loops(wall_x)"] == 0  # errors and loops: not proved
    assert table["clear_ahead(r_pos)"] == table["clear_east(r_pos)"]  # reads r_orient with pre/2
    assert chosen(log, rp) == ["clear_ahead(r_pos)"]
    turned = [({**pre, Atom("r_orient"): Value(Num(0), "angle")}, p, e) for pre, p, e in rows]
    assert chosen(log_of(turned, prover), rp) == ["clear_east(r_pos)"]


def test_an_undeclared_condition_type_is_a_located_error():
    bk = knowledge_from_terms(parse_text("type(pos, [num, num]). type(num).\nok(P:poss) :- true.\n", "c.pl"))
    with pytest.raises(BKError) as err:
        condition_relations(bk)
    assert "poss" in err.value.message and err.value.pos.line == 2
    assert "pos" in (err.value.hint or "")


def test_requirements_are_what_held_every_time():
    grab = Struct("/", (Atom("obj_grab"), Num(1)))
    ball = Struct("obj_pos", (Atom("ball"),))
    rows = [({grab: obj("none"), ball: num(1), BAT: num(9)}, (obj("ball"),), {grab}),
            ({grab: obj("none"), ball: num(2), BAT: num(8)}, (obj("ball"),), {grab})]
    got = [t.text for t in requirements(log_of(rows), lambda f: f == ball)]
    assert got == ["obj_grab/1 = none", "param(1) = ball", "present(obj_pos(ball))"]


# -- the search equals the plain definition -------------------------------------


def brute_force(table, positive, negative, max_tests, allowed):
    """Every conjunction, no cuts: fewest tests, fewest misclassified, text order."""
    for size in range(1, max_tests + 1):
        best = None
        for combo in itertools.combinations(table, size):
            bits = -1
            for _, b in combo:
                bits &= b
            missed = (positive & ~bits).bit_count() + (negative & bits).bit_count()
            if missed <= allowed:
                key = (missed, sorted(t.text for t, _ in combo))
                if best is None or key < best:
                    best = key
        if best is not None:
            return best[1], best[0]
    return None


values = st.sampled_from(["a", "b", "c"])
rows_strategy = st.lists(
    st.tuples(
        st.fixed_dictionaries({}, optional={FRONT: values.map(obj), BAT: st.integers(0, 4).map(num)}),
        st.tuples(st.integers(0, 3).map(num)),
        st.booleans(),
    ),
    min_size=2,
    max_size=12,
)


@settings(deadline=None, max_examples=150)
@given(rows_strategy, st.integers(1, 3), st.sampled_from([1.0, 0.9, 0.75]))
def test_search_equals_brute_force(rows, max_tests, min_support):
    log = log_of([(pre, params, {X} if hit else set()) for pre, params, hit in rows])
    table = truth_table(log)
    positive = sum(1 << i for i, r in enumerate(rows) if r[2])
    negative = ((1 << len(rows)) - 1) & ~positive
    if not positive or not negative:
        return
    allowed = math.floor((1 - min_support) * len(rows) + 1e-9) if min_support < 1 else 0
    found = search(table, positive, negative, max_tests, allowed)
    expected = brute_force(table, positive, negative, max_tests, allowed)
    if expected is None:
        assert found is None
    else:
        assert found is not None
        assert (sorted(t.text for t in found[0]), found[1]) == expected


@settings(deadline=None, max_examples=100)
@given(rows_strategy, st.integers(0, 12))
def test_merge_equals_one_pass(rows, cut):
    full = [(pre, params, {X} if hit else set()) for pre, params, hit in rows]
    cut = min(cut, len(full))
    one = log_of(full)
    two = merge(log_of(full[:cut]), log_of(full[cut:]))
    assert [(t.text, b) for t, b in truth_table(one)] == [(t.text, b) for t, b in truth_table(two)]
    assert conditions(one, [X]) == conditions(two, [X])


def test_std_bk_has_no_condition_relations():
    assert condition_relations(load_bk([])) == {}
