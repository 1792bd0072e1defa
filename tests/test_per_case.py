"""Relations written as one clause per case keep their explanation (issue 25 item 1).

A hypothesis is what it prints (docs/background-knowledge.md, "Theory
constants"): the relation, the position and the constants by name.  A later
occurrence confirms it when any clause of the relation that has a variable of
each of its names holds with them bound -- not only the clause that first
solved them.  Checked here

* on the reproducer of the issue (``stepped``, a step up then a step down) by
  every route of ``learn`` (``--jobs``, streaming, memo off, compiler off), by
  ``explain`` and by ``evolt test``, which must accept exactly what ``learn``
  keeps;
* against SWI-Prolog: for generated per-case relations and logs, a candidate
  that ``learn`` keeps is one that SWI-Prolog, with the candidate's constants
  bound by name in every clause that has them, proves at every occurrence;
* as a property: a relation split into exhaustive, exclusive per-case clauses
  learns the same theory as the one clause that looks its case up.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evolt_cli.cli import main
from evolt_cli.pipeline.hypotheses import hypotheses
from evolt_cli.pipeline.occurrences import Occurrence, pair_actions
from evolt_cli.pipeline.transitions import transitions
from evolt_cli.pipeline.effects import effects
from evolt_cli.knowledge.engine import Context
from evolt_cli.tasks.explain import explain_action
from evolt_cli.tasks.learn import LearnOptions, action_theory, learn, learn_log, make_prover, prepare
from evolt_cli.tasks.tester import check_theory
from evolt_cli.theory import candidate_text, feature_text, read_theory, to_prolog

SWIPL = shutil.which("swipl")
BK0 = "type(num).\ntype(obj).\n"
STEPPED = """stepped(X:num, Y:num) :- pre(dir, up), Y =:= X + C.
stepped(X:num, Y:num) :- pre(dir, down), Y =:= X - C.
"""
UP_DOWN = """episode(a).
state_spec(1, [[x, 4:num], [dir, up]]). action(go, 2, []). state_spec(3, [[x, 5:num], [dir, up]]).
episode(b).
state_spec(1, [[x, 4:num], [dir, down]]). action(go, 2, []). state_spec(3, [[x, 3:num], [dir, down]]).
"""
WANTED = "where(stepped(X:num, Y:num), ['C' = 1])"


def write(tmp: Path, name: str, text: str) -> str:
    path = tmp / name
    path.write_text(text)
    return str(path)


def every_route(tmp: Path, log: str, rel: str, options: LearnOptions = LearnOptions()) -> str:
    """The theory text by every way of learning; asserts they agree."""
    files = [write(tmp, "log.pl", log)]
    bk_files = [write(tmp, "bk0.pl", BK0), write(tmp, "rel.pl", rel)]
    texts = {
        (jobs, stream): to_prolog(learn(files, bk_files, use_std=False, options=options, jobs=jobs, stream=stream).theory)
        for jobs, stream in ((1, False), (2, False), (3, False), (1, True))
    }
    assert len(set(texts.values())) == 1, texts
    bk, parsed = prepare(files, bk_files, False)
    expected = next(iter(texts.values()))
    for compile, memo in ((False, True), (True, False), (False, False)):
        runs, _ = learn_log(parsed, bk, options, prover=make_prover(bk, options, compile=compile, memo=memo))
        actions = tuple(action_theory(n, runs[n], bk, options) for n in sorted(runs))
        assert sorted(candidate_text(c) for a in actions for _, cs in a.relations for c in cs) == sorted(
            candidate_text(c) for a in read_theory(expected).actions for _, cs in a.relations for c in cs
        ), (compile, memo)
    return expected


def relations_of(text: str, action: str = "go") -> dict[str, list[str]]:
    (theory,) = [a for a in read_theory(text).actions if a.name == action]
    return {feature_text(f): sorted(candidate_text(c) for c in cs) for f, cs in theory.relations}


# -- the reproducer ------------------------------------------------------------------


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_stepped_up_then_down_keeps_its_constant(tmp_path, refine):
    text = every_route(tmp_path, UP_DOWN, STEPPED, LearnOptions(refine=refine))
    assert relations_of(text) == {"x": [WANTED]}


def test_a_clause_without_the_name_cannot_confirm(tmp_path):
    # the down step holds in `Y < X`, which has no C: C = 1 is refuted there, and nothing else explains x
    rel = "stepped(X:num, Y:num) :- pre(dir, up), Y =:= X + C.\nstepped(X:num, Y:num) :- pre(dir, down), Y < X.\n"
    assert relations_of(every_route(tmp_path, UP_DOWN, rel)) == {}


def test_explain_keeps_the_constant_and_never_says_constant_mismatch(tmp_path):
    files = [write(tmp_path, "log.pl", UP_DOWN)]
    bk = [write(tmp_path, "bk0.pl", BK0), write(tmp_path, "rel.pl", STEPPED)]
    story = explain_action("go", files, bk, use_std=False)
    assert story.surviving == (f"x: {WANTED}",)
    assert [e for o in story.occurrences for e in o.eliminated] == []


def test_explain_says_constant_mismatch_only_when_a_constant_differs(tmp_path):
    log = UP_DOWN.replace("[x, 3:num], [dir, down]", "[x, 2:num], [dir, down]")  # down by 2: C = 2 there
    files = [write(tmp_path, "log.pl", log)]
    bk = [write(tmp_path, "bk0.pl", BK0), write(tmp_path, "rel.pl", STEPPED)]
    story = explain_action("go", files, bk, use_std=False)
    assert [(e.candidate, e.reason) for o in story.occurrences for e in o.eliminated] == [
        (f"x: {WANTED}", "constant mismatch")
    ]
    rel = "stepped(X:num, Y:num) :- pre(dir, up), Y =:= X + C.\nstepped(X:num, Y:num) :- pre(dir, down), Y < X.\n"
    Path(bk[1]).write_text(rel)
    story = explain_action("go", [write(tmp_path, "log.pl", UP_DOWN)], bk, use_std=False)
    assert [(e.candidate, e.reason) for o in story.occurrences for e in o.eliminated] == [(f"x: {WANTED}", "not proved")]


@pytest.mark.parametrize(
    "rel, constants, accepted",
    [
        (STEPPED, "['C' = 1]", True),
        (STEPPED, "['C' = 2]", False),
        (STEPPED, "['D' = 1]", False),  # no clause has a D
        (STEPPED.replace("X - C", "X - D"), "['C' = 1]", False),  # the down clause has no C
        ("stepped(X:num, Y:num) :- pre(dir, up), Y =:= X + C.\nstepped(X:num, Y:num) :- pre(dir, down), Y < X.\n",
         "['C' = 1]", False),
    ],
)
def test_evolt_test_accepts_exactly_what_learn_keeps(tmp_path, rel, constants, accepted):
    learned = every_route(tmp_path, UP_DOWN, STEPPED)
    assert learned.count("['C' = 1]") == 1
    write(tmp_path, "rel.pl", rel)
    theory = write(tmp_path, "theory.pl", learned.replace("['C' = 1]", constants))
    files, bk = [str(tmp_path / "log.pl")], [str(tmp_path / "bk0.pl"), str(tmp_path / "rel.pl")]
    report = check_theory(theory, files, bk, use_std=False)
    assert report.passed is accepted
    # learn on the same logs keeps the candidate exactly when the test accepts it
    relearned = to_prolog(learn(files, bk, use_std=False).theory)
    assert (constants in relearned) is accepted
    result = CliRunner().invoke(main, ["test", theory, *files, "--no-std", *sum((["--bk", b] for b in bk), []),
                                       "--format", "json"])
    assert result.exit_code == (0 if accepted else 1), result.output
    assert json.loads(result.stdout)["passed"] is accepted


# -- against SWI-Prolog ----------------------------------------------------------------

_DRIVER = r"""
:- dynamic state/3, cand/4.
pre(F, V) :- state(F, X, T), ( nonvar(V), V = _:_ -> V = X:T ; V = X ).
load(File) :- setup_call_cleanup(open(File, read, S), load_terms(S), close(S)).
load_terms(S) :- read_term(S, T, [variable_names(Vs)]),
    ( T == end_of_file -> true
    ; ( T = (H :- B) -> true ; H = T, B = true ),
      ( compound(H), H =.. [N|As], As \== [], forall(member(A, As), (nonvar(A), A = _:_)) -> assertz(cand(N, H, B, Vs)) ; true ),
      load_terms(S) ).
% some clause with a variable of each constant's name holds with them bound
holds(N, Args, Consts) :-
    cand(N, H0, B0, Vs0), copy_term(c(H0, B0, Vs0), c(H, B, Vs)),
    forall(member(K=_, Consts), memberchk(K=_, Vs)),
    H =.. [N|Args], bind_all(Consts, Vs),
    catch(call(B), _, fail), !.
bind_all([], _).
bind_all([K=V|T], Vs) :- memberchk(K=V, Vs), bind_all(T, Vs).
check(Id, N, Args, Consts, State) :-
    retractall(state(_, _, _)), forall(member(s(F, X, T), State), assertz(state(F, X, T))),
    ( holds(N, Args, Consts) -> R = yes ; R = no ), format("~w ~w~n", [Id, R]).
"""

GUARDS = ["", "pre(k, 1), ", "pre(k, 2), ", "pre(k, 3), "]
BODIES = ["Y =:= X + C", "Y =:= X - C", "Y =:= X + 2 * C", "Y > X", "Y < X", "Y =:= X + D", "Y =:= X - D"]


@st.composite
def per_case_bk(draw):
    clauses = draw(st.lists(st.tuples(st.sampled_from(GUARDS), st.sampled_from(BODIES)), min_size=1, max_size=4))
    rel = "".join(f"r(X:num, Y:num) :- {g}{b}.\n" for g, b in clauses)
    if draw(st.booleans()):  # a second, one-clause relation beside it
        rel += f"s(X:num, Y:num) :- {draw(st.sampled_from(BODIES))}.\n"
    return rel


@st.composite
def stepped_logs(draw):
    """x moves by a step that depends on k (sometimes by anything), k in 1..3; x changes every time."""
    sign = {1: 1, 2: -1, 3: draw(st.sampled_from([1, -1, 2]))}
    c = draw(st.sampled_from([1, 2]))
    lines = []
    for e in range(draw(st.integers(1, 3))):
        lines.append(f"episode(e{e}).")
        x = draw(st.integers(-5, 5))
        for n in range(draw(st.integers(1, 4))):
            k = draw(st.integers(1, 3))
            step = sign[k] * c if draw(st.integers(0, 5)) else draw(st.sampled_from([-3, -1, 1, 3]))
            lines.append(f"state_spec({3 * n + 1}, [[x, {x}:num], [k, {k}:num]]). action(go, {3 * n + 2}, []).")
            x += step
            lines.append(f"state_spec({3 * n + 3}, [[x, {x}:num], [k, {k}:num]]).")
    return "\n".join(lines) + "\n"


def _swi_text(term) -> str:
    from evolt_cli.syntax.printer import term_to_text

    return term_to_text(term)


K_UP_DOWN = """episode(e0).
state_spec(1, [[x, 4:num], [k, 1:num]]). action(go, 2, []). state_spec(3, [[x, 5:num], [k, 1:num]]).
state_spec(4, [[x, 5:num], [k, 2:num]]). action(go, 5, []). state_spec(6, [[x, 4:num], [k, 2:num]]).
"""


@pytest.mark.skipif(SWIPL is None, reason="swipl is not installed")
@example(rel="r(X:num, Y:num) :- pre(k, 1), Y =:= X + C.\nr(X:num, Y:num) :- pre(k, 2), Y =:= X - C.\n", log=K_UP_DOWN)
@example(rel="r(X:num, Y:num) :- pre(k, 1), Y =:= X + C.\nr(X:num, Y:num) :- pre(k, 2), Y < X.\n", log=K_UP_DOWN)
@example(rel="r(X:num, Y:num) :- Y =:= X + C.\nr(X:num, Y:num) :- Y =:= X - D.\nr(X:num, Y:num) :- Y =:= X - C.\n",
         log=K_UP_DOWN)
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(rel=per_case_bk(), log=stepped_logs())
def test_learn_keeps_what_swipl_proves_with_the_constants_bound(rel, log):
    """``--refine intersect`` (x changes at every occurrence): the survivors are the candidates of
    the first occurrence that SWI-Prolog proves at every occurrence with their constants bound."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        text = every_route(tmp_path, log, rel)
        bk, parsed = prepare([str(tmp_path / "log.pl")], [str(tmp_path / "bk0.pl"), str(tmp_path / "rel.pl")], False)
        occurrences = [o for o in pair_actions(parsed) if isinstance(o, Occurrence)]
        prover = make_prover(bk, LearnOptions(), compile=False, memo=False)
        first = occurrences[0]
        pre, post = parsed.features(first.pre), parsed.features(first.post)
        trans = transitions(effects(pre, post, prover.tol), pre, post, ())
        found = sorted(hypotheses(trans, Context(pre, post, ()), prover), key=repr)
        checks, ids = [], []
        for i, h in enumerate(found):
            consts = "[" + ", ".join(f"'{n}' = {v}" for n, v in h.constants) + "]"
            for j, occ in enumerate(occurrences):
                p, q = parsed.features(occ.pre), parsed.features(occ.post)
                state = "[" + ", ".join(f"s({_swi_text(f)}, {_swi_text(v.term)}, {v.type})" for f, v in p.items()) + "]"
                args = f"[{_swi_text(p[h.feature].term)}:num, {_swi_text(q[h.feature].term)}:num]"
                checks.append(f"check(c{i}_{j}, {h.relation[0]}, {args}, {consts}, {state})")
                ids.append(i)
        program = tmp_path / "driver.pl"
        program.write_text(_DRIVER + "main :- load('" + str(tmp_path / "rel.pl") + "')" +
                           "".join(f",\n    {c}" for c in checks) + ".\n")
        proc = subprocess.run(
            [SWIPL, "-q", "-g", "style_check(-singleton)", "-g", f"consult('{tmp_path / 'rel.pl'}')",
             "-g", f"consult('{program}')", "-g", "main", "-t", "halt"],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        verdicts = [line.split()[1] == "yes" for line in proc.stdout.splitlines()]
        assert len(verdicts) == len(checks), proc.stdout + proc.stderr
        survivors = set()
        for i, h in enumerate(found):
            mine = [v for v, k in zip(verdicts, ids) if k == i]
            assert mine[0], f"SWI-Prolog does not prove {h} where it was found"
            if all(mine):
                survivors.add((h.relation[0], tuple((n, float(v)) for n, v in h.constants)))
        learned = {
            (c.head.name, tuple((n, float(v)) for n, v in sorted(c.constants)))
            for a in read_theory(text).actions for _, cs in a.relations for c in cs
        }
        assert learned == survivors, (rel, log, text, proc.stdout)


# -- the property: per-case clauses learn what one clause learns -----------------------

COEFFICIENTS = [(1, 1), (-1, 1), (2, 1), (1, 2), (0, 1), (-2, 1)]  # (a, b): Y =:= b * X + a * C


@st.composite
def case_split(draw):
    """Cases k = 1..n (exhaustive: every state has one; exclusive: one clause per k), each its own (a, b)."""
    n = draw(st.integers(2, 3))
    cases = [draw(st.sampled_from(COEFFICIENTS)) for _ in range(n)]
    per_case = "".join(f"r(X:num, Y:num) :- pre(k, {k}), Y =:= {b} * X + {a} * C.\n" for k, (a, b) in enumerate(cases, 1))
    single = "r(X:num, Y:num) :- pre(k, K), coef(K, A, B), Y =:= B * X + A * C.\n" + "".join(
        f"coef({k}, {a}, {b}).\n" for k, (a, b) in enumerate(cases, 1)
    )
    extra = draw(st.sampled_from(["", "t(X:num, Y:num) :- Y > X.\n", "u(X:num, Y:num) :- Y =:= X + D.\n"]))
    c = draw(st.sampled_from([1, 2, -1]))
    lines = []
    for e in range(draw(st.integers(1, 3))):
        lines.append(f"episode(e{e}).")
        x = draw(st.integers(-4, 4))
        t = 1
        for _ in range(draw(st.integers(1, 5))):
            k = draw(st.integers(1, n))
            a, b = cases[k - 1]
            lines.append(f"state_spec({t}, [[x, {x}:num], [k, {k}:num]]). action(go, {t + 1}, []).")
            x = b * x + a * c if draw(st.integers(0, 4)) else draw(st.integers(-4, 4))
            t += 2
        lines.append(f"state_spec({t}, [[x, {x}:num], [k, {draw(st.integers(1, n))}:num]]).")
    return per_case + extra, single + extra, "\n".join(lines) + "\n"


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(split=case_split(), mode=st.sampled_from([("intersect", 1.0), ("changed", 1.0), ("changed", 0.5)]))
def test_per_case_clauses_learn_what_one_clause_learns(split, mode):
    per_case, single, log = split
    options = LearnOptions(refine=mode[0], min_support=mode[1])
    with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
        split_text = every_route(Path(a), log, per_case, options)
        whole_text = learn([write(Path(b), "log.pl", log)], [write(Path(b), "bk0.pl", BK0), write(Path(b), "rel.pl", single)],
                           use_std=False, options=options).theory
        assert body(split_text) == body(to_prolog(whole_text)), (per_case, log)


def body(text: str) -> list[str]:
    """The theory without its header comments (which name the input files)."""
    return [line for line in text.splitlines() if not line.startswith("%")]
