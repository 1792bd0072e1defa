"""Issue 10: one rule, one result.

Each reproducer is a complete input; every way of learning (``--jobs 1``,
``--jobs 2``, streaming, the memo off, the compiler off) must give the same
theory, and that theory must be the one docs/background-knowledge.md#theory-constants and docs/refinement.md#the-steps-of-learning ask for.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from evolt_cli.tasks.explain import explain_action
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.theory import candidate_text, feature_text, read_theory, to_prolog

BK0 = "type(num).\n"


def write(tmp: Path, name: str, text: str) -> str:
    path = tmp / name
    path.write_text(text)
    return str(path)


def learned(tmp: Path, log: str, rel: str, **options) -> dict[str, object]:
    """The theory by every route; asserts they agree and returns ``--jobs 1``'s."""
    files = [write(tmp, "log.pl", log)]
    bk = [write(tmp, "bk0.pl", BK0), write(tmp, "rel.pl", rel)]
    opts = LearnOptions(**options)
    texts = {
        route: to_prolog(learn(files, bk, use_std=False, options=opts, jobs=jobs, stream=stream).theory)
        for route, jobs, stream in (("jobs1", 1, False), ("jobs2", 2, False), ("jobs3", 3, False), ("stream", 1, True))
    }
    assert len(set(texts.values())) == 1, texts
    result = learn(files, bk, use_std=False, options=opts)
    assert to_prolog(result.theory) == texts["jobs1"]
    actions = {a.name: a for a in read_theory(texts["jobs1"]).actions}
    return actions | {"_warnings": result.warnings, "_text": texts["jobs1"]}


def cands(action) -> dict[str, list[str]]:
    return {feature_text(f): sorted(candidate_text(c) for c in cs) for f, cs in action.relations}


R1 = """episode(a).
state_spec(1, [[x, 0:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 2:num]]).
episode(b).
state_spec(1, [[x, -2000000:num]]). action(go, 2, [1000000:num]). state_spec(3, [[x, 0.00001:num]]).
"""
SCALED_ADD = "scaled_add(X:num, Y:num, Z:num) :- Z =:= X + C * Y.\nincreased(X:num, Y:num) :- Y > X.\n"


def test_1_jobs_prove_constants_on_the_equation(tmp_path):
    # C = 2 from episode a; in b, -2000000 + 2 * 1000000 = 0 is not 0.00001 within the tolerance
    theory = learned(tmp_path, R1, SCALED_ADD)
    assert cands(theory["go"]) == {"x": ["increased(X:num, Y:num)"]}


def test_1_changed_mode_too(tmp_path):
    theory = learned(tmp_path, R1, SCALED_ADD, refine="changed")
    assert cands(theory["go"]) == {"x": ["increased(X:num, Y:num)"]}
    theory = learned(tmp_path, R1, SCALED_ADD, refine="changed", min_support=0.5)
    assert "where(scaled_add(X:num, P1:num, Z:num), ['C' = 2])" in cands(theory["go"])["x"]


R8 = """episode(a).
state_spec(1, [[x, 0:num]]). action(go, 2, []). state_spec(3, [[x, 1:num]]).
episode(b).
state_spec(5, [[x, 5:num]]). action(go, 6, []). state_spec(7, [[x, 6:num]]).
episode(c).
action(go, 2, []). action(stop, 3, []).
"""


def test_2_jobs_keep_episodes_without_snapshots(tmp_path):
    theory = learned(tmp_path, R8, "incremented(X:num, Y:num) :- Y =:= X + 1.\n")
    assert (theory["go"].used, theory["go"].seen) == (2, 3)
    assert (theory["stop"].used, theory["stop"].seen) == (0, 1)
    assert "action_observed(go, 2, 3)." in theory["_text"]


R3_BK = """r(X:num, Y:num) :- Y =:= X + C.
r(X:num, Y:num) :- factor(C), Y =:= X * C.
factor(2). factor(3).
"""
R3 = """episode(a).
state_spec(1, [[x, 1:num]]). action(go, 2, []). state_spec(3, [[x, 3:num]]).
episode(b).
state_spec(1, [[x, 5:num]]). action(go, 2, []). state_spec(3, [[x, 10:num]]).
"""


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_3_any_clause_with_the_constants_name_confirms_it(tmp_path, refine):
    # clause 1 solves C = 2 on 1 -> 3; on 5 -> 10 clause 1 fails with C = 2 bound, but clause 2 has a C too
    # and holds with it bound (factor(2), 10 =:= 5 * 2): the hypothesis is what it prints, C = 2, and a
    # clause with that name confirms it (as SWI-Prolog would with C bound in every clause)
    theory = learned(tmp_path, R3, R3_BK, refine=refine)
    assert cands(theory["go"]) == {"x": ["r(X:num, Y:num)", "where(r(X:num, Y:num), ['C' = 2])"]}


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_3_a_clause_without_the_name_cannot_confirm(tmp_path, refine):
    # Y > X holds on 5 -> 10, but has no C: it cannot confirm C = 2, which clause 1 refutes there
    bk = "r(X:num, Y:num) :- Y =:= X + C.\nr(X:num, Y:num) :- Y > X.\n"
    theory = learned(tmp_path, R3, bk, refine=refine)
    assert cands(theory["go"]) == {"x": ["r(X:num, Y:num)"]}


R4 = """episode(a).
state_spec(1, [[x, 4:num]]). action(go, 2, []). state_spec(3, [[x, 2:num]]).
action(stop, 4, []). state_spec(5, [[x, 4:num]]). action(go, 6, []). state_spec(7, [[x, 2:num]]).
episode(b).
state_spec(1, [[x, 4.0:num]]). action(go, 2, []). state_spec(3, [[x, 2.0:num]]).
"""


def test_4_the_memo_tells_4_from_4_0(tmp_path):
    theory = learned(tmp_path, R4, "halved(X:num, Y:num) :- Y =:= X // 2.\n")
    assert cands(theory["go"]) == {}
    assert any("integer" in str(w) for w in theory["_warnings"])


def test_5_candidates_are_distinct_as_printed(tmp_path):
    bk = "r(X:num, Y:num) :- Y =:= X + C.\nr(X:num, Y:num) :- Y * 10 =:= X * 10 + C * 10.\n"
    log = "state_spec(1, [[x, 0.1:num]]). action(go, 2, []). state_spec(3, [[x, 0.3:num]]).\n"
    theory = learned(tmp_path, log, bk)
    assert cands(theory["go"]) == {"x": ["where(r(X:num, Y:num), ['C' = 0.2])"]}
    assert theory["_text"].count("'C' = 0.2") == 1


R6 = "state_spec(1, [[x, 1:num]]). action(go, 2, [2:num]). state_spec(3, [[x, 3:num]]).\n"


def test_6_renaming_never_captures(tmp_path):
    bk = "step(P1:num, D:num, P1_:num) :- P1_ =:= P1 + D.\nup(P1:num, Q:num) :- Q > P1.\n"
    theory = learned(tmp_path, R6, bk)
    assert cands(theory["go"]) == {"x": ["step(P1__:num, P1:num, P1_:num)", "up(P1_:num, Q:num)"]}


R8_EXPLAIN = """state_spec(1, [[x, 0:num]]). action(go, 2, [1:num]). state_spec(3, [[x, 2:num]]).
state_spec(5, [[x, -2000000:num]]). action(go, 6, [1000000:num]). state_spec(7, [[x, 0.00001:num]]).
"""


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_8_explain_tells_what_learn_did(tmp_path, refine):
    theory = learned(tmp_path, R8_EXPLAIN, SCALED_ADD, refine=refine)
    files = [str(tmp_path / "log.pl")]
    bk = [str(tmp_path / "bk0.pl"), str(tmp_path / "rel.pl")]
    story = explain_action("go", files, bk, use_std=False, options=LearnOptions(refine=refine))
    assert [s.split(": ", 1)[1] for s in story.surviving] == cands(theory["go"])["x"] == ["increased(X:num, Y:num)"]
    (gone,) = story.occurrences[1].eliminated
    assert gone.candidate.startswith("x: where(scaled_add(") and gone.reason == "constant mismatch"


def test_9_min_support_drops_hopeless_hypotheses_and_keeps_the_result(tmp_path, monkeypatch):
    import sys

    from evolt_cli.tasks import learn as learn_module
    from evolt_cli.knowledge.engine import Engine

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
    import gen

    path = gen.noisy_support_log(200, tmp_path / "noisy.pl")
    calls = []
    real = Engine.prove
    monkeypatch.setattr(Engine, "prove", lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    options = LearnOptions(refine="changed", min_support=0.8)
    pruned = to_prolog(learn([str(path)], options=options).theory)
    with_totals = len(calls)
    calls.clear()
    monkeypatch.setattr(learn_module, "change_totals", lambda *a: None)  # the plain fold: nothing dropped early
    plain = to_prolog(learn([str(path)], options=options).theory)
    assert pruned == plain and "increased(_X:num, _Y:num)" in plain
    assert with_totals * 4 < len(calls)  # (1-P)^2 / 2 of the plain pool's work, roughly
