"""``=..``, ``functor/3``, ``arg/3`` and ``param(I)`` in feature ids (docs/background-knowledge.md#features-named-by-a-parameter-parami).

* Each built-in is run on a table of queries, in our engine and in SWI-Prolog
  (skipped without ``swipl``): the same answers (every solution, variables
  renamed in order of appearance), the same error kind and ISO culprit type.
* ``pre(weight(param(2)), W)`` reads ``weight(c1)`` in an occurrence of
  ``load(h1, c1, t1, d1)``, in both provers, and the common deterministic
  modes compile; the others are declined with a reason.
* A differential property test: random clauses built from these built-ins,
  ``param(I)`` ids, ``pre/post`` and arithmetic are proved by the machine
  (``Engine(compile=False)``) and by the compiler (``Engine()``) with
  identical outcomes, step counts and warnings.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.errors import BKError
from evolt_cli.knowledge.bk import knowledge_from_terms
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.sld.termops import ground_params
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import Atom, Num, Struct, Var, mklist
from test_builtins_differential import same_outcome

SWIPL = shutil.which("swipl")

# -- the built-ins against SWI-Prolog ----------------------------------------------

QUERIES = [
    # =.. both ways
    "foo(a, b) =.. L", "T =.. [foo, a]", "X =.. [a]", "3 =.. L", "X =.. [3]", "2.5 =.. L", "X =.. [2.5]",
    "foo(a) =.. [F|As]", "foo(a) =.. [foo, X]", "foo(a) =.. [foo, X, Y]", "foo(X, b) =.. [foo, a, Y]",
    "foo(a) =.. [bar, a]", "a =.. [a]", "a =.. [b]", "[a] =.. L", "T =.. ['[|]', a, []]", "f(g(X)) =.. L",
    "T =.. [weight, c1], T == weight(c1)", "F = dist, T =.. [F, a, b]", "T =.. [f, X, X], X = 1",
    # =.. errors
    "X =.. [3, a]", "X =.. [foo(a)]", "X =.. [foo(a), b]", "X =.. Y", "X =.. [foo|T]", "X =.. []",
    "X =.. [Y, a]", "X =.. bar", "foo(a) =.. bar", "foo(a) =.. [foo|bar]", "X =.. [foo|b]", "X =.. [_|bar]",
    "X =.. [foo(a)|bar]", "X =.. [foo(Y)]",
    # functor/3
    "functor(foo(a, b), N, A)", "functor(a, N, A)", "functor(3, N, A)", "functor(T, foo, 2)",
    "functor(T, foo, 0)", "functor(T, 3, 0)", "functor(T, 1.5, 0)", "functor(foo(a), foo, 1)",
    "functor(foo(a), foo, 2)", "functor(foo(a), bar, A)", "functor(foo(a), foo, x)", "functor([a], N, A)",
    "functor(T, weight, 1), arg(1, T, c1)",
    # functor/3 errors
    "functor(T, 3, 1)", "functor(T, foo(a), 0)", "functor(T, foo(a), 1)", "functor(T, N, 1)",
    "functor(T, foo, A)", "functor(T, foo, -1)", "functor(T, foo, a)", "functor(T, foo, 1.0)",
    "functor(T, N, a)", "functor(T, foo(a), -1)", "functor(T, 3, -1)", "functor(T, foo(a), a)",
    "functor(T, 3, a)", "functor(T, N, -1)",
    # arg/3
    "arg(1, foo(a, b), A)", "arg(2, foo(a, b), A)", "arg(3, foo(a, b), A)", "arg(0, foo(a, b), A)",
    "arg(N, foo(a, b), A)", "arg(N, foo(a, b), b)", "arg(N, foo(a, a), a)", "arg(N, foo(X, Y), Z)",
    "arg(1, [a|b], A)", "arg(2, f(g(X)), A)", "arg(1, foo(a), b)",
    # arg/3 errors
    "arg(-1, foo(a, b), A)", "arg(a, foo(a), A)", "arg(1.0, foo(a), A)", "arg(1, T, A)", "arg(1, foo, A)",
    "arg(1, 3, A)", "arg(N, foo, A)", "arg(N, T, A)", "arg(x, T, A)",
]  # fmt: skip

_ERROR = re.compile(r"(\w+) error(?: in \S+)?: (?:(\w+) expected)?")


def _renamed(term, names: dict) -> object:
    """``term`` with its unbound variables named A, B, .. in order of appearance (as numbervars)."""
    if type(term) is Var:
        if term not in names:
            i = len(names)
            names[term] = Var(chr(ord("A") + i % 26) + (str(i // 26) if i >= 26 else ""))
        return names[term]
    if type(term) is Struct:
        return Struct(term.name, tuple(_renamed(a, names) for a in term.args))
    return term


def _resolve(term, subst):
    while type(term) is Var and term in subst:
        term = subst[term]
    if type(term) is Struct:
        return Struct(term.name, tuple(_resolve(a, subst) for a in term.args))
    return term


def _query_vars(goal) -> list[Var]:
    found: list[Var] = []
    stack = [goal]
    while stack:
        t = stack.pop()
        if type(t) is Var and t.name != "_" and t not in found:
            found.append(t)
        elif type(t) is Struct:
            stack.extend(reversed(t.args))
    return found


def ours(query: str) -> str:
    """Every answer of ``query``, as SWI-Prolog's driver below prints them (spaces removed)."""
    goal = parse_text(query + ".", "q.pl")[0]
    qvars = sorted(_query_vars(goal), key=lambda v: v.name)
    engine = Engine(knowledge_from_terms([]))
    answers = []
    try:
        for subst in engine.solve(goal, {}, Context()):
            values = _renamed(mklist([_resolve(v, subst) for v in qvars]), {})
            answers.append(term_to_text(values))
    except BKError as err:
        kind, expected = _ERROR.match(err.message).groups()
        return f"error({kind},{expected or ''})"
    return re.sub(r"\s", "", "[" + ",".join(answers) + "]")


DRIVER = r"""
formal(instantiation_error, instantiation, '').
formal(type_error(T, _), type, T).
formal(domain_error(D, _), domain, D).
answer(Q, Vs) :-
    catch(( findall(V, (call(Q), V = Vs, numbervars(V, 0, _)), L),
            format("~q~n", [L]) ),
          error(E, _),
          ( formal(E, K, X) -> format("error(~w,~w)~n", [K, X]) ; format("error(~q)~n", [E]) )).
main :- forall(q(Q, Vs), answer(Q, Vs)).
"""


def swi_answers(queries: list[str], tmp_path) -> list[str]:
    facts = []
    for q in queries:
        goal = parse_text(q + ".", "q.pl")[0]
        names = sorted({v.name for v in _query_vars(goal)})
        facts.append(f"q(({q}), [{', '.join(names)}]).\n")
    program = tmp_path / "univ.pl"
    program.write_text("".join(facts) + DRIVER, encoding="utf-8")
    command = [SWIPL, "-q", "-g", "main", "-t", "halt", str(program)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert len(lines) == len(queries), proc.stdout + proc.stderr
    return [re.sub(r"\s", "", line) for line in lines]


@pytest.mark.skipif(SWIPL is None, reason="swipl is not installed")
def test_the_term_builtins_answer_as_swi_prolog_does(tmp_path):
    theirs = swi_answers(QUERIES, tmp_path)
    mine = [ours(q) for q in QUERIES]
    mismatches = [(q, a, b) for q, a, b in zip(QUERIES, mine, theirs) if a != b]
    assert not mismatches, mismatches
    assert sum(a.startswith("error") for a in mine) >= 30 and sum(a == "[]" for a in mine) >= 5


def test_the_answers_without_swi_prolog():
    """A few answers written out, so the built-ins are checked where swipl is missing."""
    assert ours("foo(a, b) =.. L") == "[[[foo,a,b]]]"
    assert ours("T =.. [foo, a]") == "[[foo(a)]]"
    assert ours("X =.. [a]") == "[[a]]" and ours("3 =.. L") == "[[[3]]]"
    assert ours("functor(T, foo, 2)") == "[[foo(A,B)]]" and ours("functor(T, foo, 0)") == "[[foo]]"
    assert ours("arg(N, foo(a, b), A)") == "[[a,1],[b,2]]"
    assert ours("X =.. [3, a]") == "error(type,atom)" and ours("X =.. []") == "error(domain,non_empty_list)"
    assert ours("functor(T, foo, -1)") == "error(domain,not_less_than_zero)"
    assert ours("arg(1, T, A)") == "error(instantiation,)"


def test_building_a_huge_term_runs_into_the_step_limit():
    bk = knowledge_from_terms(parse_text("big(X:num, Y:num) :- functor(T, f, 100000000), Y =:= X.", "big.pl"))
    for compiled in (False, True):
        engine = Engine(bk, max_steps=1000, compile=compiled)
        outcome = engine.prove(bk.candidates[("big", 2)], (Value(Num(1), "num"), Value(Num(1), "num")), Context())
        assert outcome.step_limited


def test_an_error_is_located_at_the_clause():
    bk = knowledge_from_terms(parse_text("type(num).\n\nbad(X:num, Y:num) :-\n    T =.. [3, a], Y =:= X.", "bad.pl"))
    for compiled in (False, True):
        engine = Engine(bk, compile=compiled)
        outcome = engine.prove(bk.candidates[("bad", 2)], (Value(Num(1), "num"), Value(Num(1), "num")), Context())
        assert outcome.error is not None and outcome.error.pos.line == 3
        assert "type error in bad/2: atom expected, found 3 in `T =.. [3, a]`" in str(outcome.error)


# -- param(I) in feature ids ---------------------------------------------------------

LOAD = (Value(Atom("h1"), "obj"), Value(Atom("c1"), "obj"), Value(Atom("t1"), "obj"), Value(Atom("d1"), "obj"))
PRE = {
    Struct("weight", (Atom("c1"),)): Value(Num(5), "num"),
    Struct("weight", (Atom("c2"),)): Value(Num(7), "num"),
    Struct("current_load", (Atom("t1"),)): Value(Num(10), "num"),
    Struct("distance", (Atom("t1"), Atom("d1"))): Value(Num(3), "num"),
    Atom("fuel_cost"): Value(Num(1), "num"),
}
POST = {Struct("current_load", (Atom("t1"),)): Value(Num(15), "num")}
LOAD_CTX = Context(pre=PRE, post=POST, params=LOAD)

PARAM_BK = """
type(num). type(obj).
grows_by_weight(X:num, Y:num) :- pre(weight(param(2)), W), Y =:= X + W.
grows_by_built(X:num, Y:num) :- F =.. [weight, param(2)], pre(F, W:num), Y =:= X + W.
grows_by_named(X:num, Y:num) :- param(2, C), F =.. [weight, C], pre(F, W), Y =:= X + W.
grows_by_functor(X:num, Y:num) :- functor(F, weight, 1), F = weight(param(2)), pre(F, W), Y =:= X + W.
reads_post(X:num, Y:num) :- post(current_load(param(3)), Y), X < Y.
two_params(X:num, Y:num) :- pre(distance(param(3), param(4)), D), Y =:= X + C * D.
out_of_range(X:num, Y:num) :- pre(weight(param(5)), W), Y =:= X + W.
param_zero(X:num, Y:num) :- pre(weight(param(0)), W), Y =:= X + W.
plain(X:num, Y:num) :- pre(fuel_cost, W), Y =:= X + 4 * W.
taken_apart(X:num, Y:num) :- G = weight(param(2)), G =.. [N, P], arg(1, G, P), functor(G, N, 1), pre(G, W), Y =:= X + W.
"""


def _prove_all(bk, x, y, ctx=LOAD_CTX):
    out = {}
    for compiled in (False, True):
        engine = Engine(bk, compile=compiled)
        for key, relation in sorted(bk.candidates.items()):
            outcome = engine.prove(relation, (Value(Num(x), "num"), Value(Num(y), "num")), ctx)
            assert outcome.error is None
            out.setdefault(key[0], []).append(outcome.solutions)
    return out


def test_param_i_reads_the_feature_keyed_by_the_parameter_in_both_provers():
    bk = knowledge_from_terms(parse_text(PARAM_BK, "param.pl"))
    found = _prove_all(bk, 10, 15)
    for name, (machine, compiled) in found.items():
        assert machine == compiled, name
    proved = {name for name, (machine, _) in found.items() if machine}
    assert proved == {"grows_by_weight", "grows_by_built", "grows_by_named", "grows_by_functor", "reads_post",
                      "two_params", "taken_apart"}  # fmt: skip
    assert found["two_params"][0][0].constants == (("C", pytest.approx(5 / 3)),)
    # the weight of c2 is not the weight of parameter 2
    assert not any(_prove_all(bk, 10, 17)[name][0] for name in ("grows_by_weight", "grows_by_built"))


def test_the_common_modes_compile_and_the_others_say_why():
    bk = knowledge_from_terms(parse_text(PARAM_BK + """
enumerates(X:num, Y:num) :- arg(N, f(a, b), a), Y =:= X + N.
builds(X:num, Y:num) :- functor(T, f, 2), Y =:= X.
open_both(X:num, Y:num) :- T =.. L, Y =:= X.
open_term(X:num, Y:num) :- f(Z) =.. [f, 1], Y =:= X + Z.
unbound_term(X:num, Y:num) :- arg(1, T, Y), Y =:= X.
""", "param.pl"))  # fmt: skip
    report = Engine(bk).compile_report()
    for name in ("grows_by_weight", "grows_by_built", "grows_by_named", "reads_post", "two_params",
                 "out_of_range", "taken_apart"):  # fmt: skip
        assert report[f"{name}/2"] == (None,), name
    assert report["grows_by_functor/2"] == ("functor/3 whose term may be unbound (it would build fresh variables)",)
    assert report["enumerates/2"] == ("arg/3 whose position may be unbound (it would enumerate)",)
    assert report["builds/2"] == ("functor/3 whose term may be unbound (it would build fresh variables)",)
    assert report["open_both/2"][0].startswith("=../2 with neither")
    assert report["open_term/2"][0].startswith("=../2 with neither")
    assert report["unbound_term/2"] == ("arg/3 whose term may be unbound",)


def test_ground_params_replaces_every_param_i_once():
    term = parse_text("f(param(1), g(param(2)), param(param(1)), param(3), param(a)).", "t.pl")[0]
    params = (Value(Atom("a"), "obj"), Value(Struct("param", (Num(1),)), "obj"), Value(Num(2), "num"))
    assert term_to_text(ground_params(term, params)) == "f(a, g(param(1)), param(a), 2, param(a))"
    assert ground_params(parse_text("f(param(4)).", "t.pl")[0], params) is None
    assert ground_params(parse_text("param(2).", "t.pl")[0], params) == Struct("param", (Num(1),))


# -- the differential property test ------------------------------------------------

LONG = ", ".join(str(i) for i in range(40))
TERMS = ["F", "G", "T", "weight(a)", "foo(X, Y)", "3", "a", "[X, Y]", "f(C)", "weight(param(1))", f"g({LONG})"]
LISTS = ["[weight, param(1)]", "[weight, param(2)]", "[dist, param(1), param(2)]", "[foo, X, Y]", "[N|As]",
         "L", "[a]", "[3]", "[]", "[foo(a)]", "[X]", "[3, a]", "bar", "[foo|bar]", "[weight, P]", "[N, P]",
         f"[g, {LONG}]", f"[g, {LONG}|As]"]  # fmt: skip
FEATURES = ["weight(param(1))", "weight(param(2))", "dist(param(1), param(2))", "weight(param(5))",
            "weight(param(0))", "fuel", "weight(a)", "param(1)", "weight(param(x))", "F", "G"]  # fmt: skip


@st.composite
def term_goals(draw) -> str:
    pick = lambda xs: draw(st.sampled_from(xs))  # noqa: E731
    kind = draw(st.integers(0, 8))
    if kind <= 1:
        return f"{pick(['F', 'G', 'T'])} =.. {pick(LISTS)}"
    if kind == 2:
        return f"{pick(TERMS)} =.. {pick(LISTS)}"
    if kind == 3:
        name, arity = pick(["N", "foo", "weight", "3", "foo(a)"]), pick(["A", "0", "1", "2", "-1", "a", "1.0"])
        return f"functor({pick(TERMS)}, {name}, {arity})"
    if kind == 4:
        return f"arg({pick(['1', '2', '0', '-1', 'a', 'N', 'I'])}, {pick(TERMS)}, {pick(['X', 'Y', 'P', 'a', 'V'])})"
    if kind == 5:
        typed = pick(["", "", ":num", ":obj"])
        feature = pick(FEATURES[:3] if draw(st.booleans()) else FEATURES)
        return f"{pick(['pre', 'pre', 'post'])}({feature}, V{typed})"
    if kind == 6:
        return f"param({pick(['1', '2', 'I'])}, P)"
    if kind == 7:
        return pick(["Y =:= X + V", "Y =:= X + C * V", "V > 0", "Y =:= X + A", "I =:= 1", "Y =:= X + C"])
    return pick(["F = weight(P)", "G = dist(param(1), P)", "T = foo(1, 2)", "P = param(2)", "N == weight"])


def _ctx(draw) -> Context:
    objs = st.sampled_from(["a", "b", "b", "c"])
    params = tuple(
        Value(Atom(draw(objs)), "obj") if draw(st.integers(0, 4)) else Value(Num(draw(st.integers(-2, 2))), "num")
        for _ in range(draw(st.integers(0, 3)))
    )
    keys = [Struct("weight", (Atom(o),)) for o in "ab"] + [Struct("weight", (Num(1),)), Atom("fuel"), Atom("a")]
    keys += [Struct("dist", (Atom(o1), Atom(o2))) for o1 in "ab" for o2 in "ab"]
    nums = st.sampled_from([0, 1, 2, 2.5, -1, 1.0000000001])
    pre = {k: Value(Num(draw(nums)), "num") for k in keys if draw(st.integers(0, 3))}
    post = {k: Value(Num(draw(nums)), "num") for k in keys[:3] if draw(st.booleans())}
    return Context(pre=pre, post=post, params=params)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_the_machine_and_the_compiler_agree_on_term_builtins_and_param_ids(data):
    lines = ["type(num). type(obj)."]
    for _ in range(data.draw(st.integers(1, 3))):
        body = ", ".join(data.draw(st.lists(term_goals(), min_size=1, max_size=5)))
        lines.append(f"r(X:num, Y:num) :- {body}.")
    bk = knowledge_from_terms(parse_text("\n".join(lines), "random.pl"))
    tol = data.draw(st.sampled_from([Tolerance(), Tolerance(atol=1e-3, rtol=0.1)]))
    max_steps = data.draw(st.sampled_from([3, 8, 2000]))
    plain = Engine(bk, tol=tol, max_steps=max_steps, compile=False)
    fast = Engine(bk, tol=tol, max_steps=max_steps)
    relation = bk.candidates[("r", 2)]
    for _ in range(3):
        args = tuple(Value(Num(data.draw(st.sampled_from([0, 1, 2, 3.5, -1]))), "num") for _ in range(2))
        ctx = _ctx(data.draw)
        constants = data.draw(st.sampled_from([None, {"C": 1}, {"C": 2.5}]))
        expected = plain.prove(relation, args, ctx, constants)
        got = fast.prove(relation, args, ctx, constants)
        same_outcome(expected, got)
        assert plain.steps == fast.steps
    assert [str(w) for w in plain.warnings] == [str(w) for w in fast.warnings]
    report = fast.compile_report()["r/2"]
    assert all(r is None or (isinstance(r, str) and r) for r in report)
