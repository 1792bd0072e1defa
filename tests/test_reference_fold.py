"""Every way of learning equals the reference fold (issue 10).

Small random logs and background knowledge, drawn from a menu of relations
(constants, several clauses, a clause whose constant is bound by a helper,
relations written as one clause per case (a constant confirmed by any clause
that has its name),
integer division that tells 4 from 4.0, context-reading relations, binary and
ternary), over integer and float values (large magnitudes included, so that a
constant equal within the tolerance can fail its equation), with episodes
without snapshots, skipped actions and keyed entries.  For each, the theory of
``--jobs 1``, ``--jobs 2``, streaming, the memo off, and the compiler off,
and ``explain``'s surviving candidates, must equal the reference fold's
(:mod:`reference_fold`), in both refinement modes and with
``--min-support`` below 1.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evolt_cli.tasks.explain import explain_action
from evolt_cli.tasks.learn import LearnOptions, NothingLearned, action_theory, learn, learn_log, make_prover, prepare
from evolt_cli.theory import Theory, candidate_text, feature_text, read_theory, to_prolog

from reference_fold import reference_theories

MENU = {
    "offset": "offset(X:num, Y:num) :- Y =:= X + C.\n",
    "scaled_add": "scaled_add(X:num, P:num, Z:num) :- Z =:= X + C * P.\n",
    "plus": "plus(X:num, P:num, Z:num) :- Z =:= X + P.\n",
    "two_ways": "two_ways(X:num, Y:num) :- Y =:= X + C.\ntwo_ways(X:num, Y:num) :- factor(C), Y =:= X * C.\nfactor(2). factor(3).\n",
    "halved": "halved(X:num, Y:num) :- Y =:= X // 2.\n",
    "increased": "increased(X:num, Y:num) :- Y > X.\n",
    "by_k": "by_k(X:num, Y:num) :- pre(k, K), Y =:= X + C * K.\n",
    "twice": "twice(X:num, Y:num) :- Y =:= X + C.\ntwice(X:num, Y:num) :- Y * 10 =:= X * 10 + C * 10.\n",
    # one clause per case: any clause with the constant's name confirms it (issue 25)
    "per_case": "per_case(X:num, Y:num) :- pre(k, 1), Y =:= X + C.\nper_case(X:num, Y:num) :- pre(k, 2), Y =:= X - C.\n",
    "case_or_up": "case_or_up(X:num, Y:num) :- pre(k, 1), Y =:= X + C.\ncase_or_up(X:num, Y:num) :- pre(k, 2), Y > X.\n",
}
VALUES = [0, 1, 2, 3, 4, 5, 4.0, 4, 4.0, 4, 4.0, 2.0, 2.5, 0.1, 0.3, -2, -2000000, 1000000, 0.00001, 6]
PARAMS = [1, 2, 3, 0.5, 2.0, 1000000]

value = st.sampled_from(VALUES)


RULES = ("add2", "mul2", "addp", "addcp", "half", "same", "any", "updown")


def step(rule: str, x, p, draw, k=1):
    """The next value of x: mostly by a rule (so that theories survive), sometimes anything."""
    if rule == "add2":
        return x + 2
    if rule == "mul2":
        return x * 2
    if rule == "addp":
        return x + p
    if rule == "addcp":
        return x + 2 * p
    if rule == "half":
        return x // 2 if isinstance(x, int) else float(x // 2)
    if rule == "same":
        return x
    if rule == "updown":  # up by 2 when k = 1 in the pre-state, down by 2 when k = 2
        return x + 2 if k == 1 else x - 2
    return draw(value)


@st.composite
def logs(draw):
    keyed = draw(st.booleans())
    with_k = draw(st.booleans())
    rules = draw(st.lists(st.sampled_from(RULES), min_size=1, max_size=3))
    warmup = draw(st.integers(0, 3))  # steps of noise first: a rule's hypotheses are then first proved late
    lines = []
    for e in range(draw(st.integers(1, 3))):
        lines.append(f"episode(e{e}).")
        snapshots = draw(st.integers(0, 4)) > 0 or e == 0
        x, obj, k = draw(value), draw(value), 1
        for n in range(draw(st.integers(1, 6))):
            t = 2 * n + 1
            if snapshots and draw(st.integers(0, 9)) > 0:
                entries = [f"[x, {x}:num]"]
                if with_k:
                    k = draw(st.sampled_from([1, 2]))
                    entries.append(f"[k, {k}:num]")
                if keyed:
                    entries += [f"[obj, a:obj, {obj}:num]", f"[obj, b:obj, {draw(value)}:num]"]
                lines.append(f"state_spec({t}, [{', '.join(entries)}]).")
            p = draw(st.sampled_from(PARAMS))
            kind = draw(st.integers(0, 6))
            if kind <= 3:
                lines.append(f"action(go, {t + 1}, [{p}:num]).")
            elif kind == 4:
                lines.append(f"action(stop, {t + 1}, []).")
            elif kind == 5:  # two actions between the same snapshots: both skipped
                lines.append(f"action(stop, {t + 1}, []). action(stop, {t + 1}, []).")
            x = step("any" if n < warmup else draw(st.sampled_from(rules)), x, p, draw, k)
            obj = step(draw(st.sampled_from(rules)), obj, p, draw)
    return "\n".join(lines) + "\n"


bks = st.lists(st.sampled_from(sorted(MENU)), min_size=1, max_size=4, unique=True).map(
    lambda names: "".join(MENU[n] for n in names)
)
modes = st.sampled_from([("intersect", 1.0), ("changed", 1.0), ("changed", 0.5), ("changed", 0.7)])


def text_of(actions, options, files, bk) -> str:
    theory = Theory(
        actions=tuple(actions),
        inputs=tuple(sorted(files)),
        bk=tuple(bk.files),
        refine=options.refine,
        atol=options.atol,
        rtol=options.rtol,
        min_support=options.min_support,
    )
    return to_prolog(theory)


def canonical_relations(action):
    """The relations as written and read back (constants as printed)."""
    text = to_prolog(Theory(actions=(action,), inputs=(), bk=()))
    return read_theory(text).actions[0].relations


R1 = """episode(a).
state_spec(1, [[x, 0:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 2:num]]).
episode(b).
state_spec(1, [[x, -2000000:num]]). action(go, 2, [1000000:num]). state_spec(3, [[x, 0.00001:num]]).
"""
R3 = """episode(a).
state_spec(1, [[x, 1:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 3:num]]).
action(go, 4, [1:num]). state_spec(5, [[x, 5:num]]). action(go, 6, [2:num]). state_spec(7, [[x, 10:num]]).
"""
R4 = """episode(a).
state_spec(1, [[x, 4:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 2:num]]).
action(stop, 4, []). state_spec(5, [[x, 4:num]]). action(go, 6, [1:num]). state_spec(7, [[x, 2:num]]).
episode(b).
state_spec(1, [[x, 4.0:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 2.0:num]]).
episode(c).
action(stop, 1, []).
"""


R9 = """episode(a).
state_spec(1, [[x, 0:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 5:num]]). action(go, 4, [1:num]).
state_spec(5, [[x, 6:num]]). action(go, 6, [1:num]). state_spec(7, [[x, 8:num]]). action(go, 8, [1:num]).
state_spec(9, [[x, 10:num]]).
"""  # offset C = 2 is first proved at the third of four changes, and still reaches P = 0.5


R_UPDOWN = """episode(a).
state_spec(1, [[x, 4:num], [k, 1:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 6:num], [k, 2:num]]).
action(go, 4, [1:num]). state_spec(5, [[x, 4:num], [k, 1:num]]). action(go, 6, [1:num]).
state_spec(7, [[x, 6:num], [k, 1:num]]).
"""  # per_case keeps C = 2 from the step up through the step down


@example(log=R_UPDOWN, rel=MENU["per_case"] + MENU["case_or_up"], mode=("intersect", 1.0))
@example(log=R_UPDOWN, rel=MENU["per_case"] + MENU["offset"], mode=("changed", 0.5))
@example(log=R9, rel=MENU["offset"], mode=("changed", 0.5))
@example(log=R1, rel=MENU["scaled_add"] + MENU["increased"], mode=("intersect", 1.0))
@example(log=R1, rel=MENU["scaled_add"] + MENU["increased"], mode=("changed", 0.5))
@example(log=R3, rel=MENU["two_ways"], mode=("intersect", 1.0))
@example(log=R3, rel=MENU["two_ways"], mode=("changed", 0.5))
@example(log=R4, rel=MENU["halved"] + MENU["offset"], mode=("intersect", 1.0))
@example(log=R4, rel=MENU["twice"], mode=("changed", 1.0))
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log=logs(), rel=bks, mode=modes)
def test_every_route_equals_the_reference_fold(log, rel, mode):
    refine, p = mode
    options = LearnOptions(refine=refine, min_support=p)
    with tempfile.TemporaryDirectory() as tmp:
        files = [str(Path(tmp, "log.pl"))]
        Path(files[0]).write_text(log)
        bk_files = [str(Path(tmp, "bk0.pl")), str(Path(tmp, "rel.pl"))]
        Path(bk_files[0]).write_text("type(num).\ntype(obj).\n")
        Path(bk_files[1]).write_text(rel)
        bk, parsed = prepare(files, bk_files, False)
        expected = text_of(reference_theories(parsed, bk, options), options, files, bk)
        learns_nothing = not any(a.used for a in reference_theories(parsed, bk, options))
        for jobs, stream in ((1, False), (2, False), (3, False), (1, True)):
            if learns_nothing:  # no action has a used occurrence: every route says so, as an error
                with pytest.raises(NothingLearned):
                    learn(files, bk_files, use_std=False, options=options, jobs=jobs, stream=stream)
                continue
            result = learn(files, bk_files, use_std=False, options=options, jobs=jobs, stream=stream)
            assert not any("not streaming" in n for n in result.notes)
            assert to_prolog(result.theory) == expected, (jobs, stream)
        for compile, memo in ((False, True), (True, False), (False, False)):
            runs, _ = learn_log(parsed, bk, options, prover=make_prover(bk, options, compile=compile, memo=memo))
            actions = [action_theory(n, runs[n], bk, options) for n in sorted(runs)]
            assert text_of(actions, options, files, bk) == expected, (compile, memo)
        for action in sorted({a.name for a in parsed.actions}):
            story = explain_action(action, files, bk_files, use_std=False, options=options)
            (theory,) = [a for a in reference_theories(parsed, bk, options) if a.name == action]
            want = sorted({f"{feature_text(f)}: {candidate_text(c)}" for f, cs in canonical_relations(theory) for c in cs})
            assert list(story.surviving) == want
            assert (story.seen, story.used) == (theory.seen, theory.used)
