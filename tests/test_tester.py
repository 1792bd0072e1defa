"""`evolt test` as a library: every claim confirmed and refuted, tests, locations, JSON, verdicts."""

from __future__ import annotations

import dataclasses
import functools
import json
import types

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.tasks.claims import Checker
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.tasks import tester
from evolt_cli.tasks.tester import action_claims, check_theory, report_to_json
from evolt_cli.errors import EvoltError
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.logs import stream
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, mklist
from evolt_cli.theory import feature_text, read_theory, to_prolog

from golden import ROOT

ROBOT = ["data/robot/states.pl", "data/robot/actions.pl"]
BLOCKED = ["data/blocked/states.pl", "data/blocked/actions.pl"]
HELDOUT = ["data/robot-heldout/new-states.pl", "data/robot-heldout/new-actions.pl"]
CONDITIONS_BK = """
clear(P:pos) :- P = [X, _], X < 10.
charged(B:num) :- B >= 20.
looks_ahead(P:pos) :- post(r_pos, P).
"""


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def term(text: str):
    return parse_text(f"t({text}).", "<test>")[0].args[0]


def num(v) -> Value:
    return Value(Num(v), "num")


def pos(x, y) -> Value:
    return Value(mklist([Num(x), Num(y)]), "pos")


X, Y, Z = Atom("x"), Atom("y"), Atom("z")


@pytest.fixture(scope="module")
def bk(tmp_path_factory):
    path = tmp_path_factory.mktemp("bk") / "conditions.pl"
    path.write_text(CONDITIONS_BK)
    return load_bk([str(path)])


def claims_of(theory_text: str, bk, when=(), requires=()):
    """The claims of the one action of a theory written inline (plus conditions)."""
    theory = read_theory("% refine: intersect; atol: 1e-09; rtol: 1e-09\n" + theory_text, "inline.pl")
    assert theory.refine == "intersect"
    action = theory.actions[0]
    if when or requires:
        action = with_conditions(action, when, requires)
        theory = dataclasses.replace(theory, actions=(action,))
    checker = Checker(bk, Tolerance(), 10_000)
    return checker, action_claims(theory, bk, checker, "inline.pl")[action.name]


def with_conditions(action, when, requires):
    """``action`` with action_when / action_requires claims (real fields once they exist)."""
    when = tuple((term(f), tuple(term(t) for t in tests)) for f, tests in when)
    requires = tuple(term(t) for t in requires)
    names = {f.name for f in dataclasses.fields(action)}
    if {"when", "requires"} <= names:
        return dataclasses.replace(action, when=when, requires=requires)
    fields = {name: getattr(action, name) for name in names}
    return types.SimpleNamespace(**fields, when=when, requires=requires)


def kinds(refutations):
    return [r.claim for r in refutations]


ACT = "action_theory(a, [P1:num], relation_is([{rel}])).\naction_observed(a, 1, 1).\n{rest}"


def test_changes_confirmed_and_refuted(bk):
    checker, claims = claims_of(ACT.format(rel="", rest="action_changes(a, [x]).\n"), bk)
    assert checker.check(claims, {X: num(1)}, {X: num(2)}, (num(1),)) == []
    refuted = checker.check(claims, {X: num(1)}, {X: num(1.0)}, (num(1),))
    assert kinds(refuted) == ["changes"] and refuted[0].reason == "kept its value"
    assert refuted[0].before == num(1) and refuted[0].feature == X
    assert kinds(checker.check(claims, {}, {X: num(1)}, (num(1),))) == ["changes"]  # appeared is not changed


def test_adds_and_deletes_confirmed_and_refuted(bk):
    checker, claims = claims_of(ACT.format(rel="", rest="action_adds(a, [y]).\naction_deletes(a, [z]).\n"), bk)
    assert checker.check(claims, {Z: num(0)}, {Y: num(1)}, (num(1),)) == []
    assert kinds(checker.check(claims, {Z: num(0), Y: num(1)}, {Y: num(1)}, (num(1),))) == ["adds"]
    assert kinds(checker.check(claims, {Z: num(0)}, {Y: num(1), Z: num(0)}, (num(1),))) == ["deletes"]
    assert kinds(checker.check(claims, {}, {}, (num(1),))) == ["adds", "deletes"]


def test_adds_of_a_changed_theory_claim_nothing_per_occurrence(bk):
    text = "% refine: changed; atol: 1e-09; rtol: 1e-09; min-support: 1.0\n" + ACT.format(rel="", rest="action_adds(a, [y]).\n")
    theory = read_theory(text, "inline.pl")
    checker = Checker(bk, Tolerance(), 10_000)
    claims = action_claims(theory, bk, checker, "inline.pl")["a"]
    assert claims.adds == () and checker.check(claims, {Y: num(1)}, {Y: num(1)}, (num(1),)) == []


def test_preserves_confirmed_and_refuted(bk):
    checker, claims = claims_of(ACT.format(rel="", rest="action_preserves(a, [x]).\n"), bk)
    assert checker.check(claims, {X: num(1)}, {X: num(1 + 1e-12)}, (num(1),)) == []
    assert checker.check(claims, {}, {X: num(5)}, (num(1),)) == []  # absent before: not claimed
    changed = checker.check(claims, {X: num(1)}, {X: num(2)}, (num(1),))
    assert kinds(changed) == ["preserves"] and changed[0].after == num(2)
    assert [r.reason for r in checker.check(claims, {X: num(1)}, {}, (num(1),))] == ["disappeared"]


def test_relation_with_a_parameter_confirmed_and_refuted(bk):
    rel = "[x, [add_to(X:num, P1:num, Z:num)]]"
    checker, claims = claims_of(ACT.format(rel=rel, rest=""), bk)
    assert checker.check(claims, {X: num(1)}, {X: num(3)}, (num(2),)) == []
    refuted = checker.check(claims, {X: num(1)}, {X: num(4)}, (num(2),))
    assert kinds(refuted) == ["relation"] and refuted[0].hypothesis.relation == ("add_to", 3)
    assert refuted[0].hypothesis.param == 1
    assert checker.check(claims, {X: num(1)}, {X: num(1)}, (num(2),)) == []  # unchanged: not claimed


def test_relation_constants_are_bound(bk):
    rel = "[x, [where(offset(X:num, Y:num), ['C' = 2])]]"
    checker, claims = claims_of(ACT.format(rel=rel, rest=""), bk)
    assert checker.check(claims, {X: num(5)}, {X: num(7)}, (num(0),)) == []
    assert kinds(checker.check(claims, {X: num(5)}, {X: num(8)}, (num(0),))) == ["relation"]


def test_relation_reads_the_parameter_its_candidate_names(bk):
    text = "action_theory(a, [P1:num, P2:num], relation_is([[x, [add_to(X:num, P2:num, Z:num)]]])).\naction_observed(a, 1, 1).\n"
    checker, claims = claims_of(text, bk)
    assert checker.check(claims, {X: num(1)}, {X: num(11)}, (num(2), num(10))) == []
    assert kinds(checker.check(claims, {X: num(1)}, {X: num(3)}, (num(2), num(10)))) == ["relation"]


TESTS_TRUE = ["x = 1", "x \\= 2", "y \\= 2", "x >= 1", "x =< 1", "present(x)", "absent(y)", "clear(p)",
              "\\+ clear(q)", "charged(param(1))", "param(1) >= 20", "\\+ looks_ahead(p)"]  # fmt: skip
TESTS_FALSE = ["x = 2", "x \\= 1", "x >= 2", "x =< 0", "y >= 0", "present(y)", "absent(x)", "clear(q)",
               "\\+ clear(p)", "clear(y)", "charged(param(2))", "param(3) = 1", "looks_ahead(p)"]  # fmt: skip


@pytest.mark.parametrize("text", TESTS_TRUE + TESTS_FALSE)
def test_the_test_forms_of_conditions(bk, text):
    checker = Checker(bk, Tolerance(), 10_000)
    pre = {X: num(1), Atom("p"): pos(3, 4), Atom("q"): pos(12, 4)}
    post = {Atom("r_pos"): pos(0, 0)}
    assert checker.holds(term(text), pre, (num(25), num(3))) is (text in TESTS_TRUE)
    assert post  # post/2 reads nothing inside a condition: looks_ahead never holds


def test_requires_confirmed_and_refuted(bk):
    checker, claims = claims_of(ACT.format(rel="", rest=""), bk, requires=["x = 1", "charged(param(1))"])
    assert checker.check(claims, {X: num(1)}, {X: num(1)}, (num(30),)) == []
    refuted = checker.check(claims, {X: num(1)}, {X: num(1)}, (num(3),))
    assert kinds(refuted) == ["requires"] and refuted[0].tests == (term("charged(param(1))"),)


def test_when_confirmed_and_refuted_both_ways(bk):
    checker, claims = claims_of(ACT.format(rel="", rest=""), bk, when=[("x", ["clear(p)"])])
    free, blocked = {Atom("p"): pos(3, 0)}, {Atom("p"): pos(30, 0)}
    assert checker.check(claims, {**free, X: num(1)}, {**free, X: num(2)}, (num(0),)) == []
    assert checker.check(claims, {**blocked, X: num(1)}, {**blocked, X: num(1)}, (num(0),)) == []
    stayed = checker.check(claims, {**free, X: num(1)}, {**free, X: num(1)}, (num(0),))
    assert kinds(stayed) == ["when"] and "no effect" in stayed[0].reason
    moved = checker.check(claims, {**blocked, X: num(1)}, {**blocked}, (num(0),))  # disappearing is an effect
    assert kinds(moved) == ["when"] and "had an effect" in moved[0].reason


def test_an_undefined_condition_relation_is_bad_input(bk):
    with pytest.raises(EvoltError, match="condition nowhere/1"):
        claims_of(ACT.format(rel="", rest=""), bk, requires=["nowhere(x)"])


# -- whole runs ---------------------------------------------------------------------


def robot_test(files, theory="data/robot/expected.pl", **options):
    return check_theory(theory, files, ["bk/robot.pl"], options=tester.TheoryTestOptions(**options))


@pytest.mark.parametrize("files", [ROBOT, BLOCKED], ids=["robot", "blocked"])
def test_learned_theory_holds_on_its_own_log(files, tmp_path):
    for refine in ("intersect", "changed"):
        theory = tmp_path / f"{refine}.pl"
        theory.write_text(to_prolog(learn(files, ["bk/robot.pl"], options=LearnOptions(refine=refine)).theory))
        report = robot_test(files, str(theory))
        assert report.tested == report.consistent > 0 and report.unchecked == 0
        unexplained = {(a.name, feature_text(f)) for a in report.actions for f in a.unexplained}
        if files is BLOCKED and refine == "intersect":
            # r_pos and r_battery change in 5 of 7 moves: intersect keeps nothing about them
            assert unexplained == {("move_forward", "r_pos"), ("move_forward", "r_battery")}
            assert not report.passed and robot_test(files, str(theory), allow_unexplained=True).passed
        else:
            assert unexplained == set() and report.passed


def test_noisy_theory_holds_with_the_tolerance_of_its_header():
    files = ["data/robot-noisy/states.pl", "data/robot-noisy/actions.pl"]
    assert robot_test(files, "data/robot-noisy/expected.pl").passed
    assert not robot_test(files, "data/robot-noisy/expected.pl", atol=1e-12, rtol=1e-12).passed


def test_robot_theory_on_blocked_logs_fails_at_the_blocked_moves():
    report = robot_test(BLOCKED)
    assert not report.passed
    move = next(a for a in report.actions if a.name == "move_forward")
    assert move.failed["changes"] == 2 and move.tested == 7 and move.consistent == 5
    lines = (ROOT / "data/blocked/actions.pl").read_text().splitlines()
    for f in move.failures:
        assert f.pos.file == "data/blocked/actions.pl" and f.pos.column == 1
        assert lines[f.pos.line - 1].startswith(f"action(move_forward, {f.time},")
        assert f.refutation.before == f.refutation.after  # blocked: it stayed put


def test_heldout_log_narrows_two_candidates_and_counts_the_unknown_action():
    report = robot_test(HELDOUT)
    assert (report.tested, report.consistent, report.unknown) == (9, 9, (("beep", 1),))
    # each refuted candidate had a sibling that held (moved_along_x, offset C = 20): narrowed, not refuted
    assert [f for a in report.actions for f in a.failures] == []
    (failure,), (coincidence,) = [[e[1] for e in a.narrowed.values()] for a in report.actions if a.narrowed]
    assert failure.refutation.claim == "relation" and failure.refutation.hypothesis.relation == ("travel_x", 3)
    assert str(failure.pos) == "data/robot-heldout/new-actions.pl:5:1"
    assert term_text(failure.refutation.predicted) == "[9, 8]" and failure.refutation.fit == (("C", 3),)
    assert coincidence.refutation.hypothesis.relation == ("scaled_feature", 2)  # a binding refuted by new data
    assert term_text(coincidence.refutation.predicted) == "105"  # 75 + 10 * 3 objects; logged 95
    assert report.narrowed == 2 and report.passed and not robot_test(HELDOUT, strict=True).passed


def term_text(term) -> str:
    from evolt_cli.syntax.printer import term_to_text

    return term_to_text(term)


def test_min_accuracy_decides_on_the_consistent_fraction():
    report = robot_test(BLOCKED)
    assert (report.tested, report.consistent) == (9, 7)
    # the blocked logs have a box, not the cup and obstacle the theory preserves: unchecked claims
    assert {(a.name, k, feature_text(f)) for a in report.actions for k, f, _ in a.unchecked} == {
        (a, "preserves", f"obj_pos({o})") for a in ("move_forward", "turn_left") for o in ("cup", "obst")
    }
    assert not robot_test(BLOCKED, min_accuracy=0).passed  # unchecked claims fail whatever the accuracy
    allowed = functools.partial(robot_test, BLOCKED, allow_unchecked=True)
    assert allowed(min_accuracy=0.7).passed and not allowed(min_accuracy=0.8).passed
    assert allowed(min_accuracy=7 / 9).passed


def test_limit_keeps_counts_complete():
    report = robot_test(BLOCKED, limit=1)
    move = next(a for a in report.actions if a.name == "move_forward")
    assert len(move.failures) == 1 and move.refutations == 4


def test_nothing_tested_fails_unless_min_accuracy_is_0(tmp_path):
    log = tmp_path / "other.pl"
    log.write_text("state_spec(1, [[r_pos, [0, 0]:pos]]).\naction(dance, 2, []).\nstate_spec(3, [[r_pos, [0, 0]:pos]]).\n")
    report = robot_test([str(log)])
    assert report.tested == 0 and report.accuracy is None and report.unknown == (("dance", 1),)
    assert not report.passed and robot_test([str(log)], min_accuracy=0).passed


def test_streamed_failures_are_located_like_in_memory(monkeypatch):
    memory = robot_test(BLOCKED)
    monkeypatch.setattr(stream, "CHUNK_BYTES", 300)
    streamed = check_theory("data/robot/expected.pl", BLOCKED, ["bk/robot.pl"], stream=True)
    assert not any("not streaming" in n for n in streamed.notes)
    assert report_to_json(streamed) == report_to_json(memory)


def test_relation_missing_from_the_bk_is_located_in_the_theory(tmp_path):
    theory = tmp_path / "t.pl"
    theory.write_text((ROOT / "data/robot/expected.pl").read_text().replace("travel_x(", "travel_z("))
    with pytest.raises(EvoltError) as err:
        robot_test(ROBOT, str(theory))
    assert "travel_z/3" in err.value.message and "not defined" in err.value.message
    line = theory.read_text().splitlines()[err.value.pos.line - 1]
    assert err.value.pos.file == str(theory) and line[err.value.pos.column - 1 :].startswith("travel_z(")
    assert "bk/robot.pl" in err.value.hint


def test_json_schema():
    doc = json.loads(report_to_json(robot_test(HELDOUT, strict=True)))
    assert (doc["format"], doc["version"], doc["passed"], doc["accuracy"]) == ("evolt-test", 2, False, 1.0)
    assert {"theory", "inputs", "bk", "atol", "rtol", "min_accuracy", "tested", "consistent", "skipped", "unknown",
            "actions", "unknown_actions", "notes", "warnings", "accurate", "unchecked", "narrowed", "unexplained",
            "strict", "allow_unchecked", "allow_unexplained"} <= set(doc)  # fmt: skip
    assert (doc["accurate"], doc["narrowed"], doc["unchecked"], doc["unexplained"], doc["strict"]) == (True, 2, 0, 0, True)
    assert doc["unknown_actions"] == [{"name": "beep", "count": 1}]
    move = next(a for a in doc["actions"] if a["name"] == "move_forward")
    assert move["failed"] == {"changes": 0, "adds": 0, "deletes": 0, "preserves": 0, "relation": 0, "when": 0, "requires": 0}
    assert move["failures"] == [] and move["unchecked"] == [] and move["unexplained"] == []
    [narrowed] = move["narrowed"]
    assert narrowed["feature"]["text"] == "r_pos" and narrowed["occurrences"] == 1
    assert narrowed["candidate"] == "where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2])"
    f = narrowed["first"]
    assert f["reason"] == "refuted where another candidate holds"
    assert f["predicted"] == {"text": "[9, 8]", "value": [9, 8]} and f["fit"] == {"C": 3}
    assert f["feature"] == {"text": "r_pos", "term": {"atom": "r_pos"}}
    assert f["before"] == {"type": "pos", "text": "[7, 8]", "value": [7, 8]}
    assert f["after"]["value"] == [10, 8] and f["params"] == [{"type": "dist", "text": "1", "value": 1}]
    assert f["candidate"]["relation"] == "travel_x/3" and f["candidate"]["param"] == 1
    assert f["candidate"]["constants"] == {"C": 2} and f["candidate"]["text"].startswith("where(travel_x(")
    assert f["candidate"]["head"]["functor"] == "travel_x"
    assert f["location"] == {"file": "data/robot-heldout/new-actions.pl", "line": 5, "column": 1}
    assert (f["episode"], f["time"], f["claim"]) == ("default", 6, "relation")
    assert f["candidate"]["bindings"] == {}
    # the robot recharges with 2 objects in every training log: "r_battery grows by 10 * obj_num" held there
    [b] = [n["first"] for n in next(a for a in doc["actions"] if a["name"] == "recharge")["narrowed"]]
    assert b["candidate"]["constants"] == {"C": 10} and b["candidate"]["bindings"] == {"F": {"atom": "obj_num"}}
    assert b["predicted"]["value"] == 105 and b["after"]["value"] == 95 and b["fit"] == {"C": 6.66666667, "F": {"atom": "obj_num"}}


def test_json_theory_input(tmp_path):
    from evolt_cli.theory import read_theory_file, to_json

    theory = tmp_path / "theory.json"
    theory.write_text(to_json(read_theory_file(ROOT / "data/robot/expected.pl")))
    assert report_to_json(robot_test(HELDOUT, str(theory))).replace(str(theory), "T") == report_to_json(
        robot_test(HELDOUT)
    ).replace("data/robot/expected.pl", "T")


# -- a theory always holds on the log it was learned from ---------------------------

BK_MENU = {
    "double": "doubled(X:num, Y:num) :- Y =:= 2 * X.",
    "parity": "same_parity(X:num, Y:num) :- 0 =:= (Y - X) mod 2.",
    "limit": "capped(X:num, P:num, Y:num) :- Y =:= min(X + P, 10).",
}


@st.composite
def logs(draw):
    """A random log of one episode: features x, n (numbers), f (bool), o (sometimes there)."""
    n_states = draw(st.integers(2, 7))
    states = []
    for i in range(n_states):
        entries = [f"[x, {draw(st.integers(-3, 6))}:num]", f"[f, {draw(st.integers(0, 1))}:bool]"]
        entries.append(f"[n, {draw(st.sampled_from([1, 2, 4, 8, 3]))}:num]")
        if draw(st.booleans()):
            entries.append("[o, [a]:obj, [1, 2]:pos]")
        states.append(f"state_spec({2 * i}, [{', '.join(entries)}]).")
        if i < n_states - 1:
            name = draw(st.sampled_from(["up", "down", "flip"]))
            param = draw(st.sampled_from(["", "1:num", "2:num"]) if name != "flip" else st.just(""))
            param = {"up": param or "1:num", "down": "", "flip": ""}[name]
            states.append(f"action({name}, {2 * i + 1}, [{param}]).")  # interleaved: the log streams
    return "\n".join(states) + "\n", draw(st.lists(st.sampled_from(sorted(BK_MENU)), unique=True))


@settings(max_examples=40, deadline=None)
@given(logs(), st.sampled_from(["intersect", "changed"]))
def test_a_theory_holds_on_the_log_it_was_learned_from(tmp_path_factory, generated, refine):
    text, menu = generated
    folder = tmp_path_factory.mktemp("prop")
    log, bk, theory = folder / "log.pl", folder / "bk.pl", folder / "theory.pl"
    log.write_text(text)
    bk.write_text("key(o, 1).\n" + "\n".join(BK_MENU[m] for m in menu) + "\n")
    result = learn([str(log)], [str(bk)], options=LearnOptions(refine=refine))
    theory.write_text(to_prolog(result.theory))
    report = check_theory(str(theory), [str(log)], [str(bk)])
    assert report.consistent == report.tested, report_to_json(report)
    assert report.tested == sum(s.used for s in result.summary)
    assert report.unchecked == 0, report_to_json(report)  # every claim was learned from an occurrence that checks it
    # consistent; it passes unless an effect the theory lost (a sometimes-change) is unexplained
    allowed = check_theory(str(theory), [str(log)], [str(bk)], options=tester.TheoryTestOptions(allow_unexplained=True))
    assert allowed.passed or report.tested == 0
    assert report.passed == (allowed.passed and report.unexplained == 0)


def test_streamed_failures_in_quoted_episodes_are_located(tmp_path, monkeypatch):
    lines = []
    for episode in ("'run 1'", "run2"):
        lines.append(f"episode({episode}).")
        for t, (x, battery) in enumerate([(0, 10), (2, 9), (5, 9)]):  # the second move keeps the battery
            lines.append(f"state_spec({2 * t}, [[r_pos, [{x}, 0]:pos], [r_orient, 0:angle], [r_battery, {battery}:num]]).")
            if t < 2:
                lines.append(f"action(move_forward, {2 * t + 1}, [1:dist]).")
    log = tmp_path / "episodes.pl"
    log.write_text("\n".join(lines) + "\n")
    memory = json_report(log)
    monkeypatch.setattr(stream, "CHUNK_BYTES", 200)
    streamed = check_theory("data/robot/expected.pl", [str(log)], ["bk/robot.pl"], stream=True)
    assert not any("not streaming" in n for n in streamed.notes)
    assert report_to_json(streamed) == memory
    places = [f["location"]["line"] for a in json.loads(memory)["actions"] for f in a["failures"]]
    assert places == [5, 11] and [f.episode for a in streamed.actions for f in a.failures] == ["'run 1'", "run2"]


def json_report(log) -> str:
    return report_to_json(check_theory("data/robot/expected.pl", [str(log)], ["bk/robot.pl"]))


def test_tests_on_a_robot_pre_state():
    from evolt_cli.tasks.learn import prepare

    bk, log = prepare(["data/robot/states.pl"], ["bk/robot.pl"], True)
    pre = log.features(log.snapshots["default"][0])
    checker = Checker(bk, Tolerance(), 10_000)
    for text, expected in [("obj_grab/1 = none", True), ("obj_grab/2 = 1", False), ("r_battery >= 20", True),
                           ("present(obj_pos(ball))", True), ("absent(obj_pos(cup))", False),
                           ("r_pos = [9, 14]", True), ("r_orient \\= 0", False)]:  # fmt: skip
        assert checker.holds(term(text), pre, ()) is expected, text


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("sub_from(X:num, P1:dist, Z:num)", "sub_from(X:num, P3:dist, Z:num)", "has no parameter P1..P1"),
        ("sub_from(X:num, P1:dist, Z:num)", "sub_from(X:num, 2:dist, Z:num)", "has no parameter P1..P1"),
        ("decreased(X:num, Y:num)", "orientation_we(X:num)", "orientation_we/1 of action grab is defined"),
    ],
)
def test_candidates_that_do_not_fit_the_bk_are_located(tmp_path, old, new, message):
    theory = tmp_path / "t.pl"
    text = (ROOT / "data/robot/expected.pl").read_text()
    assert old in text
    theory.write_text(text.replace(old, new, 1))
    with pytest.raises(EvoltError, match=message.replace(".", r"\.")) as err:
        robot_test(ROBOT, str(theory))
    assert err.value.pos.file == str(theory)
    assert new in theory.read_text().splitlines()[err.value.pos.line - 1]


def test_relation_refuted_by_missing_or_mistyped_parameters(bk):
    rel = "[x, [add_to(X:num, P1:num, Z:num)]]"
    checker, claims = claims_of(ACT.format(rel=rel, rest=""), bk)
    [missing] = checker.check(claims, {X: num(1)}, {X: num(3)}, ())
    assert missing.claim == "relation" and missing.reason == "the occurrence has no parameter P1"
    [mistyped] = checker.check(claims, {X: num(1)}, {X: num(3)}, (Value(Atom("b"), "obj"),))
    assert "types do not fit" in mistyped.reason and "obj" in mistyped.reason


def test_progress_reports_stages():
    class Recorder:
        def __init__(self):
            self.stages = []

        def stage(self, description, total):
            self.stages.append((description, total))

        def advance(self, n):
            pass

    recorder = Recorder()
    check_theory("data/robot/expected.pl", ROBOT, ["bk/robot.pl"], progress=recorder)
    assert recorder.stages == [("reading logs", None), ("testing", 28)]


@settings(max_examples=25, deadline=None)
@given(logs(), logs())
def test_streaming_reports_what_testing_in_memory_reports(tmp_path_factory, learned_on, tested_on):
    folder = tmp_path_factory.mktemp("diff")
    old, new, bk, theory = folder / "old.pl", folder / "new.pl", folder / "bk.pl", folder / "theory.pl"
    old.write_text(learned_on[0])
    new.write_text(tested_on[0])
    bk.write_text("key(o, 1).\n" + "\n".join(BK_MENU[m] for m in learned_on[1]) + "\n")
    theory.write_text(to_prolog(learn([str(old)], [str(bk)]).theory))
    memory = check_theory(str(theory), [str(new)], [str(bk)], stream=False)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(stream, "CHUNK_BYTES", 64)
        streamed = check_theory(str(theory), [str(new)], [str(bk)], stream=True)
    assert not any("not streaming" in n for n in streamed.notes)
    assert report_to_json(streamed) == report_to_json(memory)


@pytest.mark.parametrize("text", ["x < 3", "foo(x, y)", "\\+ present(x)", "3"])
def test_a_malformed_test_is_bad_input(bk, text):
    with pytest.raises(EvoltError, match="is not a test"):
        claims_of(ACT.format(rel="", rest=""), bk, requires=[text])


# Relations that read the pre-state or solve a constant: the verdict memory's other paths.
READING = {
    "offset": "offset(X:num, Y:num) :- Y =:= X + C.",
    "by_n": "by_n(X:num, Y:num) :- pre(n, N), Y =:= X + N.",
    "steps_of_n": "steps_of_n(X:num, Y:num) :- pre(n, N), Y =:= X + C * N.",
    # one clause per case: a constant confirmed by any clause that has its name (issue 25)
    "per_case": "per_case(X:num, Y:num) :- pre(n, 1), Y =:= X + C.\nper_case(X:num, Y:num) :- pre(n, 2), Y =:= X - C.\n"
                "per_case(X:num, Y:num) :- pre(n, 4), Y > X.",
}


def remembered_and_plain(folder, learned_on: str, tested_on: str, bk_text: str):
    """The reports of testing, with the checker's memory of verdicts and without it (the plain path)."""
    old, new, bk, theory = folder / "old.pl", folder / "new.pl", folder / "bk.pl", folder / "theory.pl"
    old.write_text(learned_on)
    new.write_text(tested_on)
    bk.write_text(bk_text)
    theory.write_text(to_prolog(learn([str(old)], [str(bk)]).theory))
    remembered = check_theory(str(theory), [str(new)], [str(bk)], stream=False)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(tester, "Checker", functools.partial(Checker, memo=False))
        plain = check_theory(str(theory), [str(new)], [str(bk)], stream=False)
    return report_to_json(remembered), report_to_json(plain)


@settings(max_examples=30, deadline=None)
@given(logs(), logs(), st.lists(st.sampled_from(sorted(READING)), unique=True))
def test_remembered_verdicts_report_what_the_plain_path_reports(tmp_path_factory, learned_on, tested_on, reading):
    one_step = "\n".join(learned_on[0].splitlines()[:3]) + "\n"  # one occurrence: many candidates survive it
    tested = f"episode(a).\n{learned_on[0]}episode(b).\n{tested_on[0]}"  # values recur: the memory answers
    menu = [BK_MENU[m] for m in learned_on[1]] + [READING[r] for r in reading]
    remembered, plain = remembered_and_plain(
        tmp_path_factory.mktemp("memo"), one_step, tested, "key(o, 1).\n" + "\n".join(menu) + "\n")
    assert remembered == plain


def test_a_remembered_verdict_is_told_apart_by_the_state_its_relation_reads(tmp_path):
    # x goes 0 -> 2 twice, first with n = 2 (by_n holds), then with n = 1 (refuted): same values, other context
    step = "state_spec(0, [[x, 0:num], [n, {n}:num]]).\naction(up, 1, []).\nstate_spec(2, [[x, 2:num], [n, {n}:num]]).\n"
    remembered, plain = remembered_and_plain(
        tmp_path, step.format(n=2), f"episode(a).\n{step.format(n=2)}episode(b).\n{step.format(n=1)}", READING["by_n"])
    assert remembered == plain
    failures = [f for a in json.loads(plain)["actions"] for f in a["failures"]]
    narrowed = [n["first"] for a in json.loads(plain)["actions"] for n in a["narrowed"]]
    assert any(f["claim"] == "relation" and "by_n" in json.dumps(f) for f in failures + narrowed), plain
