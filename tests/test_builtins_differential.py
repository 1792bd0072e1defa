"""Both ways of proving agree: the machine and the closure compiler (issue 9).

Hypothesis writes small background knowledge -- candidate clauses whose bodies
are random conjunctions of built-ins (every built-in, compiled or not, the
term built-ins ``=..``, ``functor/3``, ``arg/3`` included), of
arithmetic over random expressions, and of calls to random helper predicates
-- and proves it on random values, with and without pre-bound theory
constants, once with ``Engine(compile=False)`` and once compiled.  The two
must give identical outcomes: solutions in order with their constants (and
the constants' Python types), the step-limit flag, the error text and
position, the warnings, and the exact number of steps taken.

Every clause of ``bk/std.pl`` and ``bk/robot.pl`` is proved the same way, on
values drawn for its own head types.

A deliberately broken compiled built-in is caught: the last tests break the
compiled ``=:=`` in place (raising, or answering the opposite) and check that
a quick fixed-value version of the same comparison fails; the property tests
above fail too (checked by hand: with the compiled ``=:=`` broken, or a solved
constant off by one, or ``pre/2`` inverted, hypothesis finds a counterexample).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.sld import compile as compiled_module
from evolt_cli.knowledge.bk import knowledge_from_terms, load_bk
from evolt_cli.sld.builtins import EvalError
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, mklist

ROOT = Path(__file__).resolve().parent.parent
STD = load_bk([])
ROBOT = load_bk([str(ROOT / "bk" / "robot.pl")])

NUMBERS = st.one_of(
    st.integers(min_value=-3, max_value=3),
    st.sampled_from([0.0, 0.5, -2.5, 1.0000000001, 90, 180, 360, 1e300, 10**400]),
    st.floats(min_value=-100, max_value=100, allow_nan=False, allow_infinity=False),
)

# -- random background knowledge ------------------------------------------------

VARS = ["X", "Y", "C", "D", "E"]
IDENTITY = ["==", "\\==", "\\="]
LITERALS = ["0", "1", "2", "-1", "0.5", "360", "pi", "foo", "[X, Y]", "f(C)"]


@st.composite
def expressions(draw, depth: int = 2) -> str:
    if depth == 0 or draw(st.integers(0, 2)) == 0:
        return draw(st.sampled_from(VARS + ["0", "1", "2", "-1", "0.5", "3.0", "pi", "e", "foo"]))
    op = draw(st.sampled_from(["+", "-", "*", "/", "//", "mod", "min", "max", "abs", "sqrt", "**", "-u", "floor"]))
    a = draw(expressions(depth - 1))
    if op in ("abs", "sqrt", "floor"):
        return f"{op}({a})"
    if op == "-u":
        return f"(- ({a}))"
    b = draw(expressions(depth - 1))
    if op in ("min", "max"):
        return f"{op}({a}, {b})"
    return f"({a} {op} {b})"


@st.composite
def goals(draw, helpers: bool = True) -> str:
    v = st.sampled_from(VARS)
    term = st.one_of(v, st.sampled_from(LITERALS))
    kind = draw(st.integers(0, 20 if helpers else 18))
    if kind <= 3:
        op = draw(st.sampled_from(["=:=", "=:=", "=\\=", "<", ">", "=<", ">="]))
        return f"{draw(expressions())} {op} {draw(expressions())}"
    if kind == 4:
        return f"{draw(v)} is {draw(expressions())}"
    if kind == 5:
        return f"{draw(term)} = {draw(term)}"
    if kind == 6:
        op = draw(st.sampled_from(IDENTITY))
        return f"{draw(term)} {op} {draw(term)}"
    if kind == 7:
        which = draw(st.sampled_from(["pre", "post"]))
        feature = draw(st.sampled_from(["speed", "orient", "nosuch", "F"]))
        typed = draw(st.sampled_from(["", ":num", ":angle", ":obj", ":nosuchtype", ":T"]))
        return f"{which}({feature}, {draw(v)}{typed})"
    if kind == 8:
        return f"param({draw(st.sampled_from(['1', '2', 'N', '0.5']))}, {draw(v)})"
    if kind == 9:
        return draw(st.sampled_from(["true", "fail", "false", f"call({draw(v)} > 0)", "(true, X >= Y)"]))
    if kind == 10:
        return f"member({draw(v)}, [X, 1, {draw(term)}])"
    if kind == 11:
        return f"between({draw(st.sampled_from(['0', '-1']))}, {draw(st.sampled_from(['2', 'inf']))}, {draw(v)})"
    if kind == 12:
        return draw(st.sampled_from([f"length(L, {draw(v)})", "length([X, Y], N)", f"nth0(1, [X, Y], {draw(v)})",
                                     f"nth1(I, [X, Y], {draw(v)})"]))  # fmt: skip
    if kind == 13:
        return f"( {draw(goals(helpers=False))} -> {draw(goals(helpers=False))} ; {draw(goals(helpers=False))} )"
    if kind == 14:
        return f"\\+ {draw(goals(helpers=False))}"
    if kind == 15:
        return draw(st.sampled_from(["var(C)", "nonvar(D)", "number(X)", "integer(Y)", "float(X)", "atom(E)",
                                     "atomic(E)", "compound(E)", "is_list([X])", "is_list(E)"]))  # fmt: skip
    if kind == 16:
        return f"{draw(term)} =.. {draw(st.sampled_from(['[f, X]', '[f, C, D]', '[E|D]', 'D', '[X]', '[E]', '[]']))}"
    if kind == 17:
        return f"functor({draw(term)}, {draw(st.sampled_from(['E', 'f', 'X']))}, {draw(st.sampled_from(['D', '0', '1', 'X']))})"
    if kind == 18:
        return f"arg({draw(st.sampled_from(['1', '2', 'D', 'X']))}, {draw(term)}, {draw(v)})"
    return f"h{draw(st.integers(1, 2))}({draw(term)}, {draw(term)})"


@st.composite
def knowledge(draw):
    lines = ["type(num). type(angle, num). type(obj)."]
    for _ in range(draw(st.integers(1, 3))):
        body = ", ".join(draw(st.lists(goals(), min_size=1, max_size=4)))
        lines.append(f"r(X:num, Y:num) :- {body}.")
    for name in ("h1", "h2"):
        for _ in range(draw(st.integers(1, 3))):
            head = f"{name}({draw(st.sampled_from(['A', '1', 'f(A)']))}, {draw(st.sampled_from(['B', 'A', '2']))})"
            body = ", ".join(draw(st.lists(goals(helpers=name == "h2"), min_size=0, max_size=2))) or "true"
            lines.append(f"{head} :- {body.replace('h2(', 'h1(')}.")
    return "\n".join(lines)


def contexts(draw) -> Context:
    pre = {Atom("speed"): Value(Num(draw(NUMBERS)), draw(st.sampled_from(["num", "angle", "obj"]))),
           Atom("orient"): Value(Num(draw(st.sampled_from([0, 90, 180]))), "angle")}  # fmt: skip
    post = {Atom("speed"): Value(Num(draw(NUMBERS)), "num")} if draw(st.booleans()) else {}
    params = tuple(Value(Num(draw(NUMBERS)), "num") for _ in range(draw(st.integers(0, 2))))
    return Context(pre=pre, post=post, params=params)


def _value(type_name: str, draw) -> Value:
    if type_name == "pos":
        return Value(mklist([Num(draw(NUMBERS)), Num(draw(NUMBERS))]), "pos")
    if type_name == "obj":
        return Value(Atom(draw(st.sampled_from(["none", "a", "b"]))), "obj")
    if type_name == "bool":
        return Value(Num(draw(st.sampled_from([0, 1]))), "bool")
    return Value(Num(draw(NUMBERS)), type_name)


# -- the comparison ----------------------------------------------------------------


def same_outcome(a, b) -> None:
    assert a.solutions == b.solutions
    assert [[type(v) for _, v in s.constants] for s in a.solutions] == [
        [type(v) for _, v in s.constants] for s in b.solutions
    ]
    assert a.step_limited == b.step_limited
    assert (None if a.error is None else (str(a.error), a.error.pos)) == (
        None if b.error is None else (str(b.error), b.error.pos)
    )


def check_both_ways(bk, data, keys=None, max_steps: int = 2000, rounds: int = 3) -> None:
    tol = data.draw(st.sampled_from([Tolerance(), Tolerance(atol=1e-3, rtol=0.1)]))
    plain = Engine(bk, tol=tol, max_steps=max_steps, compile=False)
    fast = Engine(bk, tol=tol, max_steps=max_steps)
    for _ in range(rounds):
        key = data.draw(st.sampled_from(sorted(keys or bk.candidates)))
        relation = bk.candidates[key]
        head = data.draw(st.sampled_from(relation.head_types))
        args = tuple(_value(t, data.draw) for t in head)
        ctx = contexts(data.draw)
        names = data.draw(st.lists(st.sampled_from(["C", "CX", "CY", "D", "E", "K"]), max_size=2, unique=True))
        constants = {name: data.draw(NUMBERS) for name in names} or None
        expected = plain.prove(relation, args, ctx, constants)
        got = fast.prove(relation, args, ctx, constants)
        same_outcome(expected, got)
        assert plain.steps == fast.steps
    assert [str(w) for w in plain.warnings] == [str(w) for w in fast.warnings]


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(knowledge(), st.data())
def test_random_knowledge_is_proved_alike_both_ways(text, data):
    bk = knowledge_from_terms(parse_text(text, "random.pl"))
    check_both_ways(bk, data, max_steps=data.draw(st.sampled_from([3, 10, 2000])))


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_every_std_and_robot_clause_is_proved_alike_both_ways(data):
    bk = data.draw(st.sampled_from([STD, ROBOT]))
    check_both_ways(bk, data, max_steps=data.draw(st.sampled_from([2, 5, 100_000])))


def test_every_std_and_robot_relation_compiles_or_says_why():
    for bk in (STD, ROBOT):
        report = Engine(bk).compile_report()
        assert set(report) == {f"{k[0]}/{k[1]}" for k in bk.candidates}
        for reasons in report.values():
            assert all(r is None or isinstance(r, str) and r for r in reasons)


def _fixed_check() -> None:
    """Every std and robot relation on fixed values, both ways (no search: quick)."""
    values = {"num": [0, 1, 2.5, -3], "dist": [1, 3], "angle": [0, 90, 350], "bool": [0, 1], "obj": ["none", "a"]}
    ctx = Context(pre={Atom("r_orient"): Value(Num(180), "angle")})
    for bk in (STD, ROBOT):
        plain, fast = Engine(bk, compile=False), Engine(bk)
        for key, relation in sorted(bk.candidates.items()):
            for head in relation.head_types:
                for k in range(4):
                    args = tuple(_fixed_value(t, values, k + i) for i, t in enumerate(head))
                    for constants in (None, {"C": 2}):
                        same_outcome(plain.prove(relation, args, ctx, constants), fast.prove(relation, args, ctx, constants))


def _fixed_value(type_name: str, values: dict, k: int) -> Value:
    if type_name == "pos":
        return Value(mklist([Num(k), Num(2 * k - 3)]), "pos")
    pool = values[type_name]
    item = pool[k % len(pool)]
    return Value(Atom(item) if type_name == "obj" else Num(item), type_name)


def test_the_fixed_check_passes():
    _fixed_check()


def _broken_check(monkeypatch, name, replacement) -> bool:
    """Does the differential check fail once compiled ``name`` is replaced?"""
    monkeypatch.setattr(compiled_module, name, replacement)
    failed = False
    try:
        _fixed_check()
    except AssertionError:
        failed = True
    monkeypatch.undo()
    return failed
@pytest.mark.parametrize("broken", ["raises", "negated"])
def test_a_broken_compiled_arithmetic_comparison_is_caught(monkeypatch, broken):
    original = compiled_module.arith_eq

    def broken_arith_eq(left, right, eq):
        good = original(left, right, eq)

        def arith_eq(env, st):
            result = good(env, st)
            if broken == "raises":
                raise EvalError("evaluation", "broken")
            return not result

        return arith_eq

    assert _broken_check(monkeypatch, "arith_eq", broken_arith_eq)
