"""Compiled candidate clauses (evolt_cli.sld.compile) against the interpreter.

The differential tests prove every relation of bk/std.pl and bk/robot.pl, and
some hand-written BK, on random typed values, with and without pre-bound
theory constants, once with ``Engine(compile=False)`` and once with the
compiler, and require the same :class:`Outcome`: solutions in order, their
constants, the step-limit flag and the error text.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.knowledge.bk import knowledge_from_terms, load_bk
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, Struct, mklist
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value

ROOT = Path(__file__).resolve().parent.parent
STD = load_bk([])
ROBOT = load_bk([str(ROOT / "bk" / "robot.pl")])

EXTRA_TEXT = """
type(num). type(angle, num). type(pos, [num, num]). type(obj). type(bool).
% must fall back: control constructs
sign_step(X:num, Y:num) :- ( X < Y -> D = 1 ; D = -1 ), Y =:= X + D * C.
either(X:num, Y:num) :- ( Y =:= X + 1 ; Y =:= X - 1 ).
not_same(X:num, Y:num) :- \\+ X =:= Y.
in_list(X:num, Y:num) :- member(Y, [X, 0, 1]).
% compile: helpers, `is`, `=`, pre/post/param, several clauses
via_norm(A:angle, B:angle) :- norm(B - A, N), C =:= N.
norm(X, N) :- N is X - 360 * floor(X / 360).
head_fact(X:num, Y:num) :- pick(K), Y =:= X + K.
pick(1). pick(2). pick(1.0000000001).
two(X:num, Y:num) :- Y =:= X * 2.
two(X:num, Y:num) :- Y =:= X * C.
bound(X:num, Y:num) :- Z is X + 1, Y = Z.
unify_list([X, Y]:pos, P:pos) :- P = [Q, Y], Q =:= X + C.
ratio(X:num, Y:num) :- Y =:= X / C.
inverse(X:num, Y:num) :- Y =:= 1 / X.
with_pre(X:num, Y:num) :- pre(speed, S:num), Y =:= X + S * C.
with_post(X:num, Y:num) :- post(speed, S), Y =:= X + S.
with_param(X:num, Y:num) :- param(1, P), Y =:= X + P.
same_obj(O:obj, P:obj) :- O == P.
diff_obj(O:obj, P:obj) :- O \\== P.
twice_solved(X:num, Y:num) :- Y =:= X + C, Y =:= X + C.
two_unknowns(X:num, Y:num) :- Y =:= X + C * D.
nonlinear(X:num, Y:num) :- Y =:= X + C * C.
sqrt_of(X:num, Y:num) :- Y =:= sqrt(X).
sq(X:num, Y:num) :- Y is X ** 2.
flo(X:num, Y:num) :- Y =:= floor(X) + C.
ordering(X:num, Y:num) :- X =< Y, Y >= X, X =\\= Y + 1.
heading(X:num, Y:num) :- dir(Z), Y =:= X + Z * C.
dir(1) :- pre(orient, 0).
dir(-1) :- pre(orient, 180).
dir(0) :- pre(orient, 90), fail.
out_arg(X:num, Y:num) :- plus_one(X, Z), Y =:= Z.
plus_one(A, B) :- B is A + 1.
unbound_out(X:num, Y:num) :- leave(Z), Y =:= X + Z.
leave(_).
typo(X:num, Y:num) :- Y =:= X + foo.
typo_var(X:num, Y:num) :- Z = foo, Y =:= X + Z.
solve_in_helper(X:num, Y:num) :- add_k(X, Y, K).
add_k(A, B, K) :- B =:= A + K.
unknown_helper(X:num, Y:num) :- nosuch(X, Y).
spin_helper(X:num, Y:num) :- spin(X, Y).
spin(A, B) :- spin(B, A).
"""
EXTRA = knowledge_from_terms(parse_text(EXTRA_TEXT, "extra.pl"))

SMALL_INTS = st.integers(min_value=-4, max_value=4)
NUMBERS = st.one_of(
    SMALL_INTS,
    st.sampled_from([0.0, 0.5, 1.0000000001, 180, 360, 1e300, -1e300, 3.0]),
    st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False),
)
OBJECTS = st.sampled_from(["none", "a", "b"])


def _value(type_name: str, draw) -> Value:
    if type_name == "pos":
        return Value(mklist([Num(draw(NUMBERS)), Num(draw(NUMBERS))]), "pos")
    if type_name == "obj":
        return Value(Atom(draw(OBJECTS)), "obj")
    if type_name == "bool":
        return Value(Num(draw(st.sampled_from([0, 1, 2]))), "bool")
    return Value(Num(draw(NUMBERS)), type_name)


@st.composite
def contexts(draw) -> Context:
    pre = {
        Atom("r_orient"): Value(Num(draw(st.sampled_from([0, 180, 90, 0.0]))), "angle"),
        Atom("orient"): Value(Num(draw(st.sampled_from([0, 180, 90]))), "angle"),
        Atom("speed"): Value(Num(draw(NUMBERS)), draw(st.sampled_from(["num", "angle", "obj"]))),
    }
    post = {Atom("speed"): Value(Num(draw(NUMBERS)), "num")} if draw(st.booleans()) else {}
    params = tuple(Value(Num(draw(NUMBERS)), "num") for _ in range(draw(st.integers(0, 2))))
    return Context(pre=pre, post=post, params=params)


FEATURE_IDS = st.sampled_from([Atom("speed"), Atom("orient"), Atom("r_orient"), Struct("weight", (Atom("a"),))])


def _constants(draw) -> dict | None:
    """Theory constants (numbers) and bindings (feature ids, for F, F1, F2: docs/background-knowledge.md#bindings-which-feature-a-relation-read) to prove with."""
    names = draw(st.lists(st.sampled_from(["C", "CX", "CY", "D", "X", "N", "F", "F1", "F2"]), max_size=3, unique=True))
    return {name: draw(FEATURE_IDS if name.startswith("F") else NUMBERS) for name in names} or None


def _same(a, b) -> None:
    assert a.solutions == b.solutions
    assert [s.constants for s in a.solutions] == [s.constants for s in b.solutions]
    assert [[type(v) for _, v in s.constants] for s in a.solutions] == [
        [type(v) for _, v in s.constants] for s in b.solutions
    ]
    assert a.step_limited == b.step_limited
    assert (a.error is None) == (b.error is None)
    if a.error is not None:
        assert str(a.error) == str(b.error)
        assert a.error.pos == b.error.pos


def _differential(bk, data, max_steps: int = 100_000) -> None:
    tol = data.draw(st.sampled_from([Tolerance(), Tolerance(atol=1e-3, rtol=0.1)]))
    plain = Engine(bk, tol=tol, max_steps=max_steps, compile=False)
    fast = Engine(bk, tol=tol, max_steps=max_steps)
    for _ in range(4):
        key = data.draw(st.sampled_from(sorted(bk.candidates)))
        relation = bk.candidates[key]
        head = data.draw(st.sampled_from(relation.head_types))
        args = tuple(_value(t, data.draw) for t in head)
        ctx = data.draw(contexts())
        constants = _constants(data.draw)
        expected = plain.prove(relation, args, ctx, constants)
        got = fast.prove(relation, args, ctx, constants)
        _same(expected, got)
    assert [str(w) for w in plain.warnings] == [str(w) for w in fast.warnings]


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_std_relations_match_the_interpreter(data):
    _differential(STD, data)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_robot_relations_match_the_interpreter(data):
    _differential(ROBOT, data)


@settings(max_examples=400, deadline=None)
@given(st.data())
def test_extra_bk_matches_the_interpreter(data):
    _differential(EXTRA, data, max_steps=5_000)


@settings(max_examples=150, deadline=None)
@given(st.data(), st.integers(min_value=0, max_value=8))
def test_step_limit_matches_the_interpreter(data, max_steps):
    _differential(data.draw(st.sampled_from([EXTRA, ROBOT, STD])), data, max_steps=max_steps)


def _reasons(bk, key):
    return Engine(bk).compile_report()[f"{key[0]}/{key[1]}"]


COMPILED = [
    "via_norm", "head_fact", "two", "bound", "unify_list", "ratio", "with_pre", "with_post", "with_param",
    "same_obj", "diff_obj", "heading", "out_arg", "ordering", "sq", "flo", "twice_solved", "two_unknowns",
    "nonlinear", "inverse", "unbound_out", "typo_var", "unknown_helper", "solve_in_helper",
]  # fmt: skip
FALLS_BACK = {
    "sign_step": "the control construct ;/2",
    "either": "the control construct ;/2",
    "not_same": "the control construct \\+/1",
    "in_list": "the built-in member/2",
    "spin_helper": "the recursive helper spin/2",
    "typo": "an arithmetic expression that is not evaluable",
}


@pytest.mark.parametrize("name", COMPILED)
def test_simple_clauses_compile(name):
    assert all(reason is None for reason in _reasons(EXTRA, (name, 2)))


@pytest.mark.parametrize("name", sorted(FALLS_BACK))
def test_other_clauses_stay_with_the_interpreter_for_a_named_reason(name):
    assert _reasons(EXTRA, (name, 2)) == (FALLS_BACK[name],)


BINDING_RELATIONS = {
    "plus_feature/2": {"F"}, "minus_feature/2": {"F"}, "set_to_feature/2": {"F"}, "scaled_feature/2": {"F"},
    "plus_product/2": {"F1", "F2"}, "minus_product/2": {"F1", "F2"},
    "offset_feature/2": {"F"},  # bk/std.pl's newest binding relation (docs/std.md)
}


def test_std_compiles_all_but_the_angle_relations_with_if_then_else():
    report = Engine(STD).compile_report()
    left = {name for name, reasons in report.items() if any(reasons)}
    assert left == {"rotated_by/3", "rotated_by_neg/3"} | set(BINDING_RELATIONS)
    assert report["rotated_by/3"] == ("the control construct ;/2",)
    # enumerating a feature is the machine's; proving with the feature bound is compiled
    assert report["plus_feature/2"] == ("pre/2 whose first argument may be unbound (it would enumerate)",)
    bound = Engine(STD).compile_report({k: frozenset(v) for k, v in BINDING_RELATIONS.items()})
    assert all(bound[k] == (None,) for k in BINDING_RELATIONS if k != "offset_feature/2")
    # offset_feature checks that F is the action's own feature with \+ (docs/std.md): the interpreter proves it
    assert bound["offset_feature/2"] == ("the control construct \\+/1",)
    assert Engine(STD).compile_report({"plus_product/2": frozenset({"F1"})})["plus_product/2"] != (None,)


def test_the_report_says_when_compilation_is_off():
    assert set(Engine(STD, compile=False).compile_report()["add_to/3"]) == {"compilation is off"}


def _run(bk, key, args, ctx=Context(), constants=None):
    engine = Engine(bk)
    relation = bk.candidates[key]
    code, fast = engine._relation(relation)
    assert not isinstance(fast[0], str)
    return fast[0].run(engine, tuple(v.term for v in args), ctx, [engine.max_steps], constants or {})


def num(x):
    return Value(Num(x), "num")


def test_the_compiled_form_answers_without_the_interpreter():
    def pos(x, y):
        return Value(mklist([Num(x), Num(y)]), "pos")

    west = Context(pre={Atom("r_orient"): Value(Num(180), "angle")})
    travel = (pos(15, 14), Value(Num(3), "dist"), pos(9, 14))
    assert _run(ROBOT, ("travel_x", 3), travel, west) == [(("C", 2),)]
    assert _run(ROBOT, ("travel_x", 3), travel, west, {"C": 2}) == [(("C", 2),)]
    assert _run(ROBOT, ("travel_x", 3), travel, west, {"C": 3}) == []
    assert _run(STD, ("add_to", 3), (num(2), num(3), num(5))) == [()]
    assert _run(STD, ("scaled", 2), (num(0), num(0))) == [()]  # zero coefficient: C stays unbound
    assert _run(STD, ("scaled", 2), (num(0), num(1))) == []
    assert _run(EXTRA, ("head_fact", 2), (num(1), num(2))) == [(), ()]  # pick(1) and pick(1.0000000001)
    assert _run(STD, ("scaled_add", 3), (num(1), num(0), num(1))) == [()]  # zero coefficient holds
    assert _run(STD, ("scaled_add", 3), (num(1), num(0), num(2))) == []
    assert _run(EXTRA, ("via_norm", 2), (Value(Num(350), "angle"), Value(Num(10), "angle"))) == [(("C", 20),)]
    assert _run(EXTRA, ("unbound_out", 2), (num(0), num(2))) == [(("Z", 2),)]  # a constant through a helper
    assert _run(EXTRA, ("solve_in_helper", 2), (num(1), num(4))) == [(("K", 3),)]


@pytest.mark.parametrize(
    "name, args, words",
    [
        ("two_unknowns", (1, 2), "instantiation error in two_unknowns/2: arguments are not sufficiently instantiated"),
        ("nonlinear", (1, 2), "instantiation error in nonlinear/2"),
        ("ratio", (0, 1), "C is unbound and the expression is not linear in it"),
        ("inverse", (0, 2), "evaluation error in inverse/2: division by zero in `2 =:= 1/0`"),
        ("typo_var", (0, 2), "type error in typo_var/2: evaluable expected, found foo"),
        ("unknown_helper", (0, 2), "existence error in unknown_helper/2: unknown procedure nosuch/2"),
    ],
)
def test_errors_are_reported_by_the_compiled_form_in_the_interpreters_words(name, args, words):
    relation = EXTRA.candidates[(name, 2)]
    values = tuple(num(a) for a in args)
    fast = Engine(EXTRA).prove(relation, values, Context())
    plain = Engine(EXTRA, compile=False).prove(relation, values, Context())
    assert fast.error is not None and words in str(fast.error)
    _same(plain, fast)


def test_the_step_limit_counts_as_the_interpreter_does():
    west = Context(pre={Atom("r_orient"): Value(Num(180), "angle")})
    args = (Value(mklist([Num(15), Num(14)]), "pos"), Value(Num(3), "dist"), Value(mklist([Num(9), Num(14)]), "pos"))
    relation = ROBOT.candidates[("travel_x", 3)]
    for steps in range(8):
        plain = Engine(ROBOT, max_steps=steps, compile=False).prove(relation, args, west)
        fast = Engine(ROBOT, max_steps=steps).prove(relation, args, west)
        assert plain == fast
    # orientation_we(Z), pre (fails), retry of the second clause, pre, =:=: five steps
    assert not Engine(ROBOT, max_steps=5).prove(relation, args, west).step_limited
    assert Engine(ROBOT, max_steps=4).prove(relation, args, west).step_limited


def test_typed_terms_as_data_meet_typed_heads_as_in_the_interpreter():
    from evolt_cli.syntax.terms import Struct

    typed = Value(Struct(":", (Num(1), Atom("num"))), "num")
    other = Value(Struct(":", (Num(1), Atom("obj"))), "num")
    for bk, key in ((STD, ("add_to", 3)), (STD, ("became_true", 2)), (EXTRA, ("unify_list", 2))):
        relation = bk.candidates[key]
        for arg in (typed, other, num(1)):
            args = (arg,) * relation.arity
            expected = Engine(bk, compile=False).prove(relation, args, Context())
            _same(expected, Engine(bk).prove(relation, args, Context()))
