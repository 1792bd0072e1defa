"""The resolution engine: built-ins, control, cut, limits, errors, theory constants."""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from evolt_cli.knowledge.bk import knowledge_from_terms
from evolt_cli.knowledge.engine import Context, Engine, Outcome, StepLimitExceeded
from evolt_cli.errors import BKError
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, Struct, Term, Var, list_items, mklist
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value


def engine_for(text: str = "", **kwargs) -> Engine:
    return Engine(knowledge_from_terms(parse_text(text, "test.pl"), "test.pl"), **kwargs)


def goal(text: str) -> Term:
    (term,) = parse_text(f"{text}.", "query.pl")
    return term


def answers(engine: Engine, query: str, var: str | None = None, ctx: Context | None = None) -> list:
    """All solutions of ``query``: values of ``var`` resolved, or the count."""
    sols = list(engine.solve(goal(query), {}, ctx or Context()))
    if var is None:
        return [True] * len(sols)
    return [_resolve(s, Var(var)) for s in sols]


def _resolve(subst, term):
    while isinstance(term, Var) and term in subst:
        term = subst[term]
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_resolve(subst, a) for a in term.args))
    return term


def holds(engine: Engine, query: str, ctx: Context | None = None) -> bool:
    return bool(answers(engine, query, ctx=ctx))


def nums(*values) -> list[Num]:
    return [Num(v) for v in values]


E = engine_for()


# -- control ----------------------------------------------------------------


def test_true_fail_conjunction():
    assert holds(E, "true")
    assert not holds(E, "fail")
    assert not holds(E, "false")
    assert holds(E, "true, true")
    assert not holds(E, "true, fail")
    assert answers(E, "X = 1, Y = X", "Y") == [Num(1)]


def test_disjunction_gives_both_branches_in_order():
    assert answers(E, "( X = 1 ; X = 2 ; X = 3 )", "X") == nums(1, 2, 3)


def test_if_then_else_commits_to_first_solution_of_condition():
    # the condition has two solutions; only the first is used, the else branch is dropped
    assert answers(E, "( member(X, [1, 2]) -> Y = X ; Y = none )", "Y") == [Num(1)]
    assert answers(E, "( fail -> Y = then ; Y = else )", "Y") == [Atom("else")]


def test_then_branch_stays_backtrackable():
    assert answers(E, "( true -> member(X, [a, b]) ; X = c )", "X") == [Atom("a"), Atom("b")]


def test_if_then_without_else_fails_when_condition_fails():
    assert not holds(E, "( fail -> true )")
    assert answers(E, "( X = 1 -> Y = 2 )", "Y") == [Num(2)]


def test_if_then_else_inside_a_clause_does_not_cut_the_clause_alternatives():
    e = engine_for("p(X) :- ( X > 0 -> true ; fail ). p(0). q(a). q(b).")
    assert answers(e, "member(X, [1, 0, -1]), p(X)", "X") == nums(1, 0)
    assert answers(e, "q(X), ( X == a -> true ; true )", "X") == [Atom("a"), Atom("b")]


def test_nested_if_then_else_chain():
    e = engine_for("s(X, S) :- ( X < 0 -> S = neg ; X =:= 0 -> S = zero ; S = pos ).")
    assert [answers(e, f"s({x}, S)", "S") for x in (-2, 0, 5)] == [[Atom("neg")], [Atom("zero")], [Atom("pos")]]


def test_negation_as_failure():
    assert holds(E, "\\+ fail")
    assert not holds(E, "\\+ true")
    assert not holds(E, "\\+ member(x, [a, x])")
    # \+ never binds
    assert answers(E, "\\+ \\+ X = 1, var(X)", "X") == [Var("X")]


def test_cut_in_clause_body_prunes_later_clauses_and_goals():
    e = engine_for("first(X, [X|_]) :- '!'. first(X, [_|T]) :- first(X, T). m(X) :- member(X, [1, 2, 3]), '!'.")
    assert answers(e, "first(X, [a, b])", "X") == [Atom("a")]
    assert answers(e, "m(X)", "X") == [Num(1)]


def test_cut_inside_condition_is_local():
    e = engine_for("r(X) :- ( member(X, [1, 2]), '!' -> true ; X = 3 ). r(9).")
    assert answers(e, "r(X)", "X") == nums(1, 9)


def test_call_is_opaque_to_cut():
    assert answers(E, "call((member(X, [1, 2]), '!')) ; X = 3", "X") == nums(1, 3)


def test_calling_an_unbound_goal_is_an_instantiation_error():
    with pytest.raises(BKError, match="instantiation"):
        list(E.solve(goal("call(G)"), {}, Context()))


def test_error_message_for_a_very_deep_goal_does_not_crash():
    e = engine_for("deep(0, a). deep(N, f(T)) :- N > 0, M is N - 1, deep(M, T).", max_steps=10**6)
    with pytest.raises(BKError, match="type error"):
        list(e.solve(goal("deep(5000, T), length(T, _)"), {}, Context()))


def test_unknown_predicate_is_an_error():
    with pytest.raises(BKError, match="unknown procedure nope/1"):
        list(E.solve(goal("nope(1)"), {}, Context()))


# -- unification and comparison ---------------------------------------------------


def test_unify_and_not_unify():
    assert answers(E, "f(X, b) = f(a, Y), Z = X-Y", "Z") == [Struct("-", (Atom("a"), Atom("b")))]
    assert not holds(E, "f(a) = f(b)")
    assert holds(E, "f(a) \\= f(b)")
    assert not holds(E, "f(X) \\= f(b)")
    assert answers(E, "f(X) \\= f(b) ; X = z", "X") == [Atom("z")]  # \= never binds


def test_unification_of_numbers_is_tolerant():
    assert holds(E, "0.30000000000000004 = 0.3")
    assert holds(E, "3 = 3.0")
    assert not holds(E, "3 = 3.001")
    assert holds(E, "[1, 2.0000000000001] = [1.0, 2]")


def test_identity_is_exact_but_numeric():
    assert holds(E, "3 == 3.0")
    assert not holds(E, "0.30000000000000004 == 0.3")
    assert not holds(E, "X == Y")
    assert holds(E, "X == X")
    assert holds(E, "X \\== Y")
    assert holds(E, "f(a, [1]) == f(a, [1])")
    assert not holds(E, "f(a) \\== f(a)")


def test_arithmetic_comparison():
    assert holds(E, "1 + 2 =:= 3")
    assert holds(E, "0.1 + 0.2 =:= 0.3")
    assert not holds(E, "1 =:= 1.001")
    assert holds(E, "1 =\\= 2")
    assert not holds(E, "0.1 + 0.2 =\\= 0.3")
    assert holds(E, "1 < 2") and not holds(E, "2 < 1")
    assert holds(E, "2 > 1") and not holds(E, "1 > 1")
    assert holds(E, "1 =< 1") and not holds(E, "2 =< 1")
    assert holds(E, "1 >= 1") and not holds(E, "1 >= 2")
    # ordering is exact: float noise does not make 0.1+0.2 equal-or-less than 0.3
    assert not holds(E, "0.1 + 0.2 =< 0.3")


def test_unbound_comparison_is_an_instantiation_error():
    for q in ("X < 1", "X =\\= 1", "1 >= X", "Y is X + 1", "X =:= Y"):
        with pytest.raises(BKError, match="instantiation"):
            list(E.solve(goal(q), {}, Context()))


# -- arithmetic -----------------------------------------------------------------


@pytest.mark.parametrize(
    "expr, expected",
    [
        ("1 + 2", 3),
        ("5 - 7", -2),
        ("3 * 4", 12),
        ("7 / 2", 3.5),
        ("6 / 2", 3),
        ("7.0 / 2", 3.5),
        ("-7 // 2", -3),
        ("7 // 2", 3),
        ("-7 mod 3", 2),
        ("7 mod -3", -2),
        ("5.5 mod 2", 1.5),
        ("-7 rem 3", -1),
        ("abs(-3)", 3),
        ("sign(-2.5)", -1.0),
        ("sign(4)", 1),
        ("min(2, 3)", 2),
        ("max(2, 3.5)", 3.5),
        ("sqrt(16)", 4.0),
        ("sin(0)", 0.0),
        ("cos(0)", 1.0),
        ("tan(0)", 0.0),
        ("asin(1)", math.pi / 2),
        ("acos(1)", 0.0),
        ("atan(1)", math.pi / 4),
        ("atan(1, 1)", math.pi / 4),
        ("atan2(0, -1)", math.pi),
        ("exp(0)", 1.0),
        ("log(e)", 1.0),
        ("log(2, 8)", 3.0),
        ("2 ** 3", 8),
        ("2 ** -1", 0.5),
        ("2.0 ** 2", 4.0),
        ("2 ^ 10", 1024),
        ("pi", math.pi),
        ("round(2.5)", 3),
        ("round(-2.5)", -3),
        ("floor(-0.5)", -1),
        ("ceiling(0.2)", 1),
        ("truncate(-2.7)", -2),
        ("float(3)", 3.0),
        ("integer(2.5)", 3),
        ("-(3)", -3),
        ("2 + 3 * 4 - 1", 13),
    ],
)
def test_arithmetic_functions(expr, expected):
    (value,) = answers(E, f"X is {expr}", "X")
    assert type(value.value) is type(expected)
    assert value.value == pytest.approx(expected)


@pytest.mark.parametrize("expr", ["1 / 0", "1 // 0", "1 mod 0", "sqrt(-1)", "log(0)", "foo + 1", "f(1)", "2.5 // 2", "1.5 rem 1", "exp(1000000)"])
def test_arithmetic_errors(expr):
    with pytest.raises(BKError):
        list(E.solve(goal(f"X is {expr}"), {}, Context()))


def test_is_with_bound_left_side_compares_tolerantly():
    assert holds(E, "0.3 is 0.1 + 0.2")
    assert not holds(E, "4 is 2 + 1")
    assert not holds(E, "a is 2 + 1")


def test_deep_arithmetic_expression_is_evaluated_without_recursion():
    e = engine_for("sum([], 0). sum([X|T], S + X) :- sum(T, S).", max_steps=10**6)
    items = mklist([Num(1)] * 20000)
    sols = list(e.solve(Struct(",", (Struct("sum", (items, Var("S"))), Struct("is", (Var("N"), Var("S"))))), {}, Context()))
    assert _resolve(sols[0], Var("N")) == Num(20000)


# -- lists and between ------------------------------------------------------------


def test_member():
    assert answers(E, "member(X, [a, b, c])", "X") == [Atom("a"), Atom("b"), Atom("c")]
    assert holds(E, "member(2.0, [1, 2])")
    assert not holds(E, "member(x, [])")
    assert len(answers(E, "member(a, [a, b, a])")) == 2
    # a partial list grows
    (grown,) = answers(E, "member(a, L), length(L, 2), '!'", "L")
    items = list_items(grown)
    assert items[0] == Atom("a") and isinstance(items[1], Var)


def test_nth0_nth1():
    assert answers(E, "nth0(1, [a, b, c], X)", "X") == [Atom("b")]
    assert answers(E, "nth1(1, [a, b, c], X)", "X") == [Atom("a")]
    assert not holds(E, "nth0(3, [a, b, c], _)")
    assert not holds(E, "nth1(0, [a, b, c], _)")
    assert answers(E, "nth0(I, [a, b, a], a)", "I") == nums(0, 2)
    assert answers(E, "nth1(I, [a, b], X), Y = I-X", "Y") == [
        Struct("-", (Num(1), Atom("a"))),
        Struct("-", (Num(2), Atom("b"))),
    ]
    with pytest.raises(BKError, match="type"):
        list(E.solve(goal("nth0(a, [x], _)"), {}, Context()))


def test_length():
    assert answers(E, "length([a, b, c], N)", "N") == nums(3)
    assert holds(E, "length([], 0)")
    assert not holds(E, "length([a], 2)")
    (lst,) = answers(E, "length(L, 2)", "L")
    assert list_items(lst) is not None and len(list_items(lst)) == 2
    assert answers(E, "length(L, N), N >= 2, '!'", "N") == nums(2)
    with pytest.raises(BKError, match="domain"):
        list(E.solve(goal("length(_, -1)"), {}, Context()))
    with pytest.raises(BKError, match="type"):
        list(E.solve(goal("length(foo, _)"), {}, Context()))


def test_between():
    assert answers(E, "between(1, 3, X)", "X") == nums(1, 2, 3)
    assert holds(E, "between(1, 3, 3)")
    assert not holds(E, "between(1, 3, 4)")
    assert not holds(E, "between(3, 1, _)")
    assert answers(E, "between(5, inf, X), X > 6, '!'", "X") == nums(7)
    with pytest.raises(BKError):
        list(E.solve(goal("between(1, a, _)"), {}, Context()))


def test_type_tests():
    assert holds(E, "var(X), nonvar(a), number(1), integer(2), float(2.0), atom(a), atomic(1), compound(f(x))")
    assert holds(E, "is_list([a]), \\+ is_list([a|_])")
    assert not holds(E, "integer(2.0)")


# -- context built-ins --------------------------------------------------------------


CTX = Context(
    pre={Atom("r_orient"): Value(Num(90), "angle"), Struct("obj_pos", (Atom("obst"),)): Value(mklist(nums(1, 2)), "pos")},
    post={Atom("r_orient"): Value(Num(180), "angle")},
    params=(Value(Num(3), "dist"), Value(Atom("ball"), "obj")),
)


def test_pre_post_plain_and_typed():
    e = engine_for()  # knowledge_from_terms assumes the paper's type table
    assert answers(e, "pre(r_orient, A)", "A", CTX) == [Num(90)]
    assert answers(e, "post(r_orient, A)", "A", CTX) == [Num(180)]
    assert answers(e, "pre(r_orient, A:angle)", "A", CTX) == [Num(90)]
    assert answers(e, "pre(r_orient, A:num)", "A", CTX) == [Num(90)]  # angle is a num
    assert answers(e, "pre(r_orient, A:angl)", "A", CTX) == [Num(90)]  # alias
    assert not holds(e, "pre(r_orient, A:pos)", CTX)
    assert answers(e, "pre(r_orient, _:T)", "T", CTX) == [Atom("angle")]
    assert answers(e, "pre(obj_pos(obst), [X, _])", "X", CTX) == [Num(1)]
    assert not holds(e, "pre(nothing, _)", CTX)
    assert not holds(e, "post(obj_pos(obst), _)", CTX)
    assert len(answers(e, "pre(F, _)", "F", CTX)) == 2
    assert holds(e, "pre(r_orient, 90.0000000001)", CTX)


def test_param():
    assert answers(E, "param(1, D)", "D", CTX) == [Num(3)]
    assert answers(E, "param(2, O)", "O", CTX) == [Atom("ball")]
    assert not holds(E, "param(3, _)", CTX)
    assert answers(E, "param(N, ball)", "N", CTX) == [Num(2)]


# -- the machine ----------------------------------------------------------------


def test_solve_never_changes_the_given_substitution():
    start = {Var("Y"): Num(1)}
    sols = list(E.solve(goal("member(X, [Y, 2])"), start, Context()))
    assert start == {Var("Y"): Num(1)}
    assert [_resolve(s, Var("X")) for s in sols] == nums(1, 2)
    assert sols[0] is not sols[1] and Var("Y") in sols[1]


def test_variables_are_renamed_apart_per_call():
    e = engine_for("p(X, X). pair(A, B) :- p(A, _), p(B, _).")
    assert answers(e, "pair(1, 2)") == [True]


def test_serials_come_from_the_engine_instance():
    e1, e2 = engine_for("p(X) :- X = f(_Y)."), engine_for("p(X) :- X = f(_Y).")
    (a,) = answers(e1, "p(X)", "X")
    (b,) = answers(e2, "p(X)", "X")
    assert a == b  # the same fresh serial: no global counter


def test_typed_head_called_with_plain_arguments():
    e = engine_for("inc(X:num, Y:num) :- Y =:= X + 1. use(Y) :- member(Y, [1, 2, 3]), inc(2, Y). p(A) :- inc(A:num, 4:num).")
    assert holds(e, "inc(1, 2)")
    assert holds(e, "inc(1:num, 2:num)")
    assert not holds(e, "inc(1, 3)")
    assert answers(e, "use(Y)", "Y") == [Num(3)]
    # a typed call meets a typed head as an ordinary term: A stays unbound in =:=
    with pytest.raises(BKError, match="instantiation"):
        answers(e, "p(A)", "A")


def test_deep_recursion_hits_the_step_limit_not_the_python_stack():
    e = engine_for("loop(N) :- N1 is N + 1, loop(N1).", max_steps=100_000)
    with pytest.raises(StepLimitExceeded):
        list(e.solve(goal("loop(0)"), {}, Context()))


def test_deep_non_tail_recursion_succeeds():
    e = engine_for(
        "count(0, []) :- '!'. count(N, [N|T]) :- M is N - 1, count(M, T). len([], 0). len([_|T], N) :- len(T, M), N is M + 1.",
        max_steps=1_000_000,
    )
    assert answers(e, "count(50000, L), len(L, N)", "N") == nums(50000)


def test_million_deep_recursion_through_a_candidate_warns_once_naming_it():
    e = engine_for(
        "down(X:num, Y:num) :- deep(1000000), Y =:= X. deep(0). deep(N) :- N > 0, M is N - 1, deep(M).",
        max_steps=100_000,
    )
    rel = e.bk.candidates[("down", 2)]
    args = (Value(Num(1), "num"), Value(Num(1), "num"))
    out = e.prove(rel, args, Context())
    assert out == Outcome((), True, None)
    e.prove(rel, args, Context())
    assert len(e.warnings) == 1
    assert "down/2" in e.warnings[0].message and "step limit" in e.warnings[0].message
    assert isinstance(e.warnings[0], StepLimitExceeded)
    assert e.warnings[0].kind == "warning"


def test_step_limit_discards_solutions_found_before_it():
    e = engine_for("r(X:num, Y:num) :- Y =:= X. r(X:num, _:num) :- loop(X). loop(X) :- loop(X).", max_steps=500)
    out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(1), "num"), Value(Num(1), "num")), Context())
    assert out.solutions == () and out.step_limited


def test_step_limit_is_per_proof():
    e = engine_for("r(X:num, Y:num) :- count(50), Y =:= X. count(0). count(N) :- N > 0, M is N - 1, count(M).", max_steps=400)
    rel = e.bk.candidates[("r", 2)]
    args = (Value(Num(1), "num"), Value(Num(1), "num"))
    for _ in range(5):
        assert e.prove(rel, args, Context()).solutions
    assert e.warnings == []


def test_bk_error_reports_clause_file_and_line_once_per_relation():
    text = "\n".join(
        [
            "bad(X:num, Y:num) :-",
            "    helper(X, Y).",
            "helper(X, Y) :-",
            "    Y > X + W.",
        ]
    )
    e = Engine(knowledge_from_terms(parse_text(text, "my.pl"), "my.pl"))
    rel = e.bk.candidates[("bad", 2)]
    args = (Value(Num(1), "num"), Value(Num(3), "num"))
    first = e.prove(rel, args, Context())
    second = e.prove(rel, args, Context())
    assert first.solutions == () and isinstance(first.error, BKError)
    assert second.error is not None
    assert len(e.warnings) == 1
    err = e.warnings[0]
    assert (err.pos.file, err.pos.line) == ("my.pl", 3)
    assert "instantiation" in err.message and "helper/2" in err.message
    assert err.related and err.related[0].pos.line == 4


def test_errors_of_different_relations_are_reported_separately():
    e = engine_for("a(X:num, Y:num) :- Y > Z. b(X:num, Y:num) :- Y > Z.")
    args = (Value(Num(1), "num"), Value(Num(3), "num"))
    for key in (("a", 2), ("b", 2), ("a", 2)):
        e.prove(e.bk.candidates[key], args, Context())
    assert [w.pos.line for w in e.warnings] == [1, 1]
    assert len(e.warnings) == 2


# -- theory constants ---------------------------------------------------------------

ROBOT = """
travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :-
    orientation_we(Z),
    X2 =:= X1 + Z * C * D.
orientation_we(1) :- pre(r_orient, 0).
orientation_we(-1) :- pre(r_orient, 180).
"""


def pos(x, y) -> Value:
    return Value(mklist([Num(x), Num(y)]), "pos")


def heading(deg) -> Context:
    return Context(pre={Atom("r_orient"): Value(Num(deg), "angle")})


def test_travel_x_solves_c_east_and_west():
    e = engine_for(ROBOT)
    rel = e.bk.candidates[("travel_x", 3)]
    east = e.prove(rel, (pos(9, 14), Value(Num(3), "dist"), pos(15, 14)), heading(0))
    west = e.prove(rel, (pos(15, 14), Value(Num(3), "dist"), pos(9, 14)), heading(180))
    assert [s.constants for s in east.solutions] == [(("C", 2),)]
    assert [s.constants for s in west.solutions] == [(("C", 2),)]
    assert e.warnings == []


def test_prebound_constants_must_hold_again():
    e = engine_for(ROBOT)
    rel = e.bk.candidates[("travel_x", 3)]
    d3 = Value(Num(3), "dist")
    assert e.prove(rel, (pos(0, 1), d3, pos(6, 1)), heading(0), constants={"C": 2}).solutions[0].constants == (("C", 2),)
    assert e.prove(rel, (pos(0, 1), d3, pos(6.000000001, 1)), heading(0), constants={"C": 2}).solutions
    assert not e.prove(rel, (pos(0, 1), d3, pos(7, 1)), heading(0), constants={"C": 2}).solutions
    assert not e.prove(rel, (pos(0, 1), d3, pos(6, 2)), heading(0), constants={"C": 2}).solutions


def test_y_is_checked_by_the_head():
    e = engine_for(ROBOT)
    rel = e.bk.candidates[("travel_x", 3)]
    assert not e.prove(rel, (pos(9, 14), Value(Num(3), "dist"), pos(15, 13)), heading(0)).solutions
    assert not e.prove(rel, (pos(9, 14), Value(Num(3), "dist"), pos(15, 14)), heading(90)).solutions


def test_zero_coefficient_succeeds_only_when_the_equation_holds():
    e = engine_for("s(X:num, D:num, Z:num) :- Z =:= X + C * D.")
    rel = e.bk.candidates[("s", 3)]
    same = e.prove(rel, (Value(Num(5), "num"), Value(Num(0), "num"), Value(Num(5), "num")), Context())
    other = e.prove(rel, (Value(Num(5), "num"), Value(Num(0), "num"), Value(Num(6), "num")), Context())
    assert [s.constants for s in same.solutions] == [()]
    assert other.solutions == ()


def test_constant_on_either_side_and_with_is():
    e = engine_for(
        "a(X:num, Y:num) :- X * C =:= Y. b(X:num, Y:num) :- Y is X - C / 2. c(X:num, Y:num) :- Y =:= -(C) + X."
    )
    two, seven = Value(Num(2), "num"), Value(Num(7), "num")
    assert e.prove(e.bk.candidates[("a", 2)], (two, seven), Context()).solutions[0].constants == (("C", 3.5),)
    assert e.prove(e.bk.candidates[("b", 2)], (two, seven), Context()).solutions[0].constants == (("C", -10),)
    assert e.prove(e.bk.candidates[("c", 2)], (two, seven), Context()).solutions[0].constants == (("C", -5),)


def test_each_solution_has_its_own_constants_and_backtracking_undoes_them():
    e = engine_for("r(X:num, Y:num) :- ( Y =:= X + C ; Y =:= X * C ; Y =:= X * 2 ). r(X:num, Y:num) :- Y =:= X + K.")
    rel = e.bk.candidates[("r", 2)]
    out = e.prove(rel, (Value(Num(2), "num"), Value(Num(4), "num")), Context())
    assert [(s.clause, s.constants) for s in out.solutions] == [
        (0, (("C", 2),)),
        (0, ()),
        (1, (("K", 2),)),
    ]  # C = 2 twice (one solution), then no constant, then clause 2


def test_solutions_are_distinct_within_tolerance():
    e = engine_for("r(X:num, Y:num) :- member(Z, [0, 1.0e-12]), Y =:= X + C + Z.")
    out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(2), "num"), Value(Num(4), "num")), Context())
    assert len(out.solutions) == 1


def test_not_linear_or_repeated_constant_is_an_instantiation_error():
    for body in ("Y =:= C * C", "Y =:= X + C + K", "Y =:= sqrt(C)", "Y =:= X / C", "Y < C"):
        e = engine_for(f"r(X:num, Y:num) :- {body}.")
        out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(2), "num"), Value(Num(4), "num")), Context())
        assert out.solutions == () and out.error is not None and "instantiation" in out.error.message, body


def test_helper_variables_are_not_constants():
    e = engine_for("r(X:num, Y:num) :- h(X, Y). h(X, Y) :- Y =:= X + K.")
    out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(2), "num"), Value(Num(4), "num")), Context())
    assert out.error is not None and "instantiation" in out.error.message


def test_a_constant_passed_to_a_helper_is_still_the_candidates():
    e = engine_for("r(X:num, Y:num) :- h(X, Y, C). h(X, Y, K) :- Y =:= X + K.")
    out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(2), "num"), Value(Num(4), "num")), Context())
    assert [s.constants for s in out.solutions] == [(("C", 2),)]


def test_non_finite_constant_is_a_failure():
    e = engine_for("r(X:num, Y:num) :- Y =:= C * X.")
    out = e.prove(e.bk.candidates[("r", 2)], (Value(Num(1e-300), "num"), Value(Num(1e300), "num")), Context())
    assert out == Outcome((), False, None)


def test_type_mismatch_skips_the_clause():
    e = engine_for("r(X:dist, Y:num) :- Y =:= X. r(X:num, Y:num) :- Y =:= X + 1.")
    rel = e.bk.candidates[("r", 2)]
    out = e.prove(rel, (Value(Num(1), "num"), Value(Num(2), "num")), Context())
    assert [s.clause for s in out.solutions] == [1]
    out = e.prove(rel, (Value(Num(1), "dist"), Value(Num(1), "num")), Context())
    assert [s.clause for s in out.solutions] == [0]


# -- properties ---------------------------------------------------------------------

ADD = engine_for("add_to(X:num, Y:num, Z:num) :- Z =:= X + Y. lin(X:num, Y:num, Z:num) :- Z =:= X + C * Y.")
finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
ints = st.integers(min_value=-10**6, max_value=10**6)
numbers = st.one_of(finite, ints)


def _vals(*xs):
    return tuple(Value(Num(x), "num") for x in xs)


@given(numbers, numbers, numbers)
def test_add_to_holds_exactly_when_z_is_x_plus_y(x, y, z):
    proved = bool(ADD.prove(ADD.bk.candidates[("add_to", 3)], _vals(x, y, z), Context()).solutions)
    assert proved == Tolerance().eq(z, x + y)


@given(numbers, numbers, st.floats(min_value=-1e-10, max_value=1e-10))
def test_add_to_tolerates_noise(x, y, noise):
    assert ADD.prove(ADD.bk.candidates[("add_to", 3)], _vals(x, y, x + y + noise), Context()).solutions


@given(numbers, numbers, numbers)
def test_solved_constants_satisfy_their_equation(x, y, z):
    assume(y != 0)
    out = ADD.prove(ADD.bk.candidates[("lin", 3)], _vals(x, y, z), Context())
    if not out.solutions:
        return
    ((name, c),) = out.solutions[0].constants
    assert name == "C"
    assert Tolerance(atol=1e-6, rtol=1e-9).eq(x + c * y, z)
    # re-proving with the constant bound holds again
    assert ADD.prove(ADD.bk.candidates[("lin", 3)], _vals(x, y, z), Context(), constants={"C": c}).solutions


magnitudes = st.floats(min_value=1, max_value=1e9) | st.floats(min_value=-1e9, max_value=-1)
clear_noise = st.floats(-4e-10, 4e-10) | st.floats(3e-9, 1e-3) | st.floats(-1e-3, -3e-9)


@settings(max_examples=300)
@given(magnitudes, clear_noise)
def test_tolerance_is_symmetric_for_ordinary_magnitudes(a, rel_noise):
    b = a * (1 + rel_noise)
    assert Tolerance().eq(a, b) == Tolerance().eq(b, a) == (abs(rel_noise) < 1e-9)
    assert holds(E, f"{a!r} =:= {b!r}") == holds(E, f"{b!r} =:= {a!r}") == (abs(rel_noise) < 1e-9)
    assert holds(E, f"{a!r} = {b!r}") == holds(E, f"{b!r} = {a!r}")
