"""`evolt export pddl` is safe for a planner: typed, exact, and whole actions left out when a part is not safe.

Every exported domain here is parsed with the PyPI `pddl` package and given,
with a small problem, to the ENHSP planner (PyPI `up-enhsp`, Java), which must
accept it (parse and ground it; whether the problem is solvable is beside the
point).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.pddl.exporter import export_theory
from evolt_cli.theory import read_theory

from enhsp import enhsp_output, enhsp_plan, needs_java

pddl = pytest.importorskip("pddl")

HEAD = ":- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, action_requires/2)).\n"


def theory_of(text: str):
    return dataclasses.replace(read_theory(HEAD + text), max_tests=2)


def action(name: str, params: str, relations: str, changes: str, *facts: str, used: int = 5, preserves: str = "") -> str:
    out = f"action_theory({name}, [{params}], relation_is([\n{relations}\n])).\n"
    out += f"action_observed({name}, {used}, {used}).\naction_preserves({name}, [{preserves}]).\naction_changes({name}, [{changes}]).\n"
    return out + "".join(f + "\n" for f in facts)


BK = """type(locatable, obj). type(aircraft, locatable). type(person, locatable). type(city, obj).
pddl_predicate(at, [locatable, city]). pddl_predicate(in, [person, aircraft]). pddl_predicate(either, []).
pddl_function(fuel, [aircraft]). pddl_function(capacity, [aircraft]). pddl_function(distance, [city, city]).
pddl_function('slow-burn', [aircraft]). pddl_function('total-cost', []). pddl_function(max_int, []).
pddl_function(v, []). pddl_function(count_log, []).
"""

FLY = action(
    "fly", "_P1:aircraft, _P2:city, _P3:city",
    "    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],\n"
    "    [at(param(1), param(3)), [became_true(0:bool, 1:bool)]],\n"
    "    ['total-cost', [incremented(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 1])]],\n"
    "    [fuel(param(1)), [decreased(X:num, Y:num), where(minus_product(X:num, Y:num), ['F1' = distance(param(2), param(3)), 'F2' = 'slow-burn'(param(1))]),"
    " where(minus_product(X:num, Y:num), ['F1' = 'slow-burn'(param(1)), 'F2' = distance(param(2), param(3))])]]",
    "at(param(1), param(2)), at(param(1), param(3)), 'total-cost', fuel(param(1))",
    "action_requires(fly, [at(param(1), param(2)) = 1, at(param(1), param(3)) = 0, at(hoist1, distributor0) = 1, param(1) = plane1,"
    " param(2) \\= param(3), present(fuel(param(1))), capacity(param(1)) - fuel(param(1)) >= 0,"
    " distance(param(2), param(3)) * 'slow-burn'(param(1)) - fuel(param(1)) =< 0, fuel(param(1)) >= 7/2,"
    " fuel(param(1)) - 4 * distance(param(2), param(3)) >= -1/3, max_int = 100]).",
    preserves="at(hoist1, distributor0), capacity(param(1)), distance(param(2), param(3)), max_int, 'slow-burn'(param(1))",
)


@pytest.fixture()
def bk(tmp_path):
    path = tmp_path / "domain.pl"
    path.write_text(BK)
    return load_bk([str(path)])


def enhsp_accepts(tmp_path: Path, domain_text: str, problem_text: str | None = None) -> str:
    """Parse with the pddl package, then run ENHSP on the domain and a small problem; its output."""
    d = tmp_path / "domain.pddl"
    d.write_text(domain_text)
    parsed = pddl.parse_domain(str(d))
    if problem_text is None:
        objects = " ".join(f"o-{t} - {t}" for t in sorted(parsed.types)) if parsed.types else "o1"
        inits = []
        for f in sorted(parsed.functions, key=lambda f: f.name):
            args = [f"o-{sorted(t.type_tags)[0]}" if t.type_tags else ("o1" if not parsed.types else f"o-{sorted(parsed.types)[0]}") for t in f.terms]
            inits.append(f"(= ({' '.join([f.name, *args])}) 1)")
        goal = "(and)" if not parsed.predicates else None
        pred = sorted(parsed.predicates, key=lambda p: p.name)[0] if parsed.predicates else None
        if pred is not None:
            args = [f"o-{sorted(t.type_tags)[0]}" if t.type_tags else ("o1" if not parsed.types else f"o-{sorted(parsed.types)[0]}") for t in pred.terms]
            goal = f"({' '.join([pred.name, *args])})"
        problem_text = f"(define (problem p) (:domain {parsed.name}) (:objects {objects}) (:init {' '.join(inits)}) (:goal {goal}))\n"
    p = tmp_path / "problem.pddl"
    p.write_text(problem_text)
    text = enhsp_output(tmp_path, d, p)
    assert "Domain parsed" in text and "Problem parsed" in text, text
    assert "Exception" not in text and "rror" not in text.replace("Error: 0", ""), text
    return text




@needs_java
def test_a_numeric_action_is_written_typed_exact_and_accepted(tmp_path, bk):
    result = export_theory(theory_of(FLY), "zeno", bk=bk)
    text = result.text
    assert result.actions_left_out == 0
    assert "(:types aircraft person - locatable city locatable - object)" in text
    assert ":parameters (?p1 - aircraft ?p2 - city ?p3 - city)" in text
    assert "(at ?x1 - locatable ?x2 - city)" in text and "(fuel ?x1 - aircraft)" in text
    assert "(either-1)" in text and "; either-1 is the theory's either (renamed" in text  # declared, renamed, not dropped
    # preconditions: closed world, arithmetic in any shape, exact rationals, never a constant
    for pre in (
        "(at ?p1 ?p2)", "(not (at ?p1 ?p3))", "(not (= ?p2 ?p3))", "(>= (- (capacity ?p1) (fuel ?p1)) 0)",
        "(<= (- (* (distance ?p2 ?p3) (slow-burn ?p1)) (fuel ?p1)) 0)", "(>= (fuel ?p1) 3.5)",
        "(>= (- (fuel ?p1) (* 4 (distance ?p2 ?p3))) (- 0 (/ 1 3)))", "(= (max_int) 100)",
    ):
        assert f"      {pre}\n" in text, pre
    assert "; left out: requires at(hoist1, distributor0) = 1 (it names an object of the training problems" in text
    assert "; left out: requires param(1) = plane1 (it names an object" in text
    assert "(:constants" not in text and "hoist1" not in text.split("; left out: requires at(hoist1")[0]
    assert "present" not in text.split("(define")[1].split(";")[0]
    # effects: the two products are one coordinate; total-cost by a constant: :action-costs
    assert "      (decrease (fuel ?p1) (* (slow-burn ?p1) (distance ?p2 ?p3)))\n" in text  # factors in text order
    assert "      (increase (total-cost) 1)\n" in text
    assert "      (not (at ?p1 ?p2))\n" in text and "      (at ?p1 ?p3)\n" in text  # the toggle agrees: at(p1, p2) = 1 is required
    assert ":action-costs" in text and ":numeric-fluents" in text and ":negative-preconditions" in text
    enhsp_accepts(tmp_path, text)


def test_a_sometimes_effect_without_condition_leaves_the_action_out(tmp_path, bk):
    text = FLY.replace("action_requires(fly", "effect_support(fly, at(param(1), param(3)), 3, 5).\naction_requires(fly")
    theory = theory_of(text)
    result = export_theory(theory, "zeno", bk=bk)
    assert result.actions_left_out == 1 and "(:action fly" not in result.text
    assert "; left out: action fly, since at(param(1), param(3)) changed in 3 of 5 occurrences, with no condition" in result.text
    assert "; 1 action(s) are left out as not safe" in result.text
    unsafe = export_theory(theory, "zeno", unsafe=True, bk=bk)
    assert "(:action fly" in unsafe.text and "; UNSAFE (--unsafe)" in unsafe.text


def test_the_cli_counts_the_actions_left_out(tmp_path):
    (tmp_path / "bk.pl").write_text(BK)
    theory = tmp_path / "t.pl"
    theory.write_text(HEAD + FLY.replace("action_requires(fly", "effect_support(fly, at(param(1), param(3)), 3, 5).\naction_requires(fly"))
    result = CliRunner().invoke(main, ["export", "pddl", str(theory), "--bk", str(tmp_path / "bk.pl"), "-o", str(tmp_path / "d.pddl")])
    assert result.exit_code == 0, result.output
    assert "note: 1 action(s) are not safe for a planner and were left out" in result.stderr
    assert "(:action fly" not in (tmp_path / "d.pddl").read_text()
    result = CliRunner().invoke(main, ["export", "pddl", str(theory), "--bk", str(tmp_path / "bk.pl"), "--unsafe"])
    assert result.exit_code == 0 and "(:action fly" in result.stdout and "not safe" not in result.stderr


COUNT = action(
    "count", "",
    "    [v, [increased(X:num, Y:num), incremented(X:num, Y:num), where(scaled_feature(X:num, Y:num), ['C' = 0.01, 'F' = max_int])]],\n"
    "    [w, [where(offset(X:num, Y:num), ['C' = 4]), where(scaled_feature(X:num, Y:num), ['C' = 4, 'F' = count_log])]],\n"
    "    [third, [where(offset(X:num, Y:num), ['C' = 0.6666666667])]],\n"
    "    [level, [where(scaled(X:num, Y:num), ['C' = 0])]]",
    "v, w, third, level",
    "action_requires(count, [count_log = 1, max_int = 100]).",
    preserves="count_log, max_int",
)


@needs_java
def test_agreeing_candidates_give_the_simplest_and_exact_numbers(tmp_path, bk):
    text = export_theory(theory_of(COUNT), "count", bk=bk).text
    assert "      (increase (v) 1)\n" in text and "; also fits: (increase (v) (* 0.01 (max_int)))" in text
    assert "      (increase (w) 4)\n" in text and "; also fits: (increase (w) (* 4 (count_log)))" in text
    assert "      (increase (third) (/ 2 3))\n" in text
    assert "      (assign (level) 0)\n" in text
    enhsp_accepts(tmp_path, text)


def test_disagreeing_candidates_leave_the_action_out(bk):
    text = export_theory(theory_of(COUNT.replace("[count_log = 1, max_int = 100]", "[count_log = 1]")), "count", bk=bk).text
    assert "; left out: action count, since incremented(X:num, Y:num) and where(scaled_feature(X:num, Y:num), ['C' = 0.01, 'F' = max_int]) for v differ" in text


TOGGLES = action(
    "flip", "_P1:person",
    "    [either, [toggled(X:bool, Y:bool)]],\n"
    "    [in(param(1), plane1), [became_true(0:bool, 1:bool)]],\n"
    "    [param, [became_true(0:bool, 1:bool)]]",
    "either, param",
)


def test_toggles_and_objects_that_are_not_parameters(bk):
    text = export_theory(theory_of(TOGGLES), "t", bk=bk).text
    assert "; left out: action flip, since it changes in(param(1), plane1), and it names an object that is not a parameter" in text
    text = export_theory(theory_of(TOGGLES.replace("    [in(param(1), plane1), [became_true(0:bool, 1:bool)]],\n", "")), "t", bk=bk).text
    assert "      (when (either-1) (not (either-1)))\n      (when (not (either-1)) (either-1))\n" in text
    assert "(param-1)" in text and ":conditional-effects" in text  # `param` is EVOLT's: renamed
    fixed = TOGGLES.replace("    [in(param(1), plane1), [became_true(0:bool, 1:bool)]],\n", "") + "action_requires(flip, [either = 1])."
    assert "      (not (either-1))\n" in export_theory(theory_of(fixed), "t", bk=bk).text


SET = action(
    "calibrate", "_P1:aircraft",
    "    [at(param(1), c1), [became_true(0:bool, 1:bool)]],\n    [fuel(param(1)), [where(set_to_feature(_:num, Y:num), ['F' = capacity(param(1))])]],\n"
    "    [v, [where(offset(X:num, Y:num), ['C' = 2])]]",
    "fuel(param(1))",
    "action_when(calibrate, fuel(param(1)), [fuel(param(1)) =< 3]).",
    "action_when(calibrate, v, [v >= 2, clear(v)]).",
)


def test_conditions_become_when_effects_or_leave_the_action_out(bk):
    text = export_theory(theory_of(SET.replace("    [at(param(1), c1), [became_true(0:bool, 1:bool)]],\n", "")), "s", bk=bk).text
    assert "; left out: action calibrate, since the condition of v, clear(v), has no PDDL form" in text
    ok = SET.replace("    [at(param(1), c1), [became_true(0:bool, 1:bool)]],\n", "").replace(", clear(v)]", "]")
    text = export_theory(theory_of(ok), "s", bk=bk).text
    assert "      (when (<= (fuel ?p1) 3) (assign (fuel ?p1) (capacity ?p1)))\n" in text
    assert "      (when (>= (v) 2) (increase (v) 2))\n" in text


def test_an_add_already_true_is_still_the_effect(bk):
    visits = action(
        "visit", "_P1:person, _P2:city", "    [at(param(1), param(2)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]]",
        "at(param(1), param(2))", "action_when(visit, at(param(1), param(2)), [at(param(1), param(2)) = 0]).",
    )
    text = export_theory(theory_of(visits), "v", bk=bk).text
    assert "      (at ?p1 ?p2)\n" in text and "(when" not in text.split("(:action")[1].split("; also")[0]


def test_total_cost_decreased_is_a_numeric_fluent(tmp_path, bk):
    cost = action("pay", "", "    ['total-cost', [where(offset(X:num, Y:num), ['C' = -1])]]", "'total-cost'")
    text = export_theory(theory_of(cost), "c", bk=bk).text
    assert ":action-costs" not in text and ":numeric-fluents" in text
    only = export_theory(theory_of(cost.replace("'C' = -1", "'C' = 2")), "c").text  # no BK: total-cost only
    assert re.search(r"\(:requirements :action-costs :strips\)", only), only
    pddl.parse_domain(str((tmp_path / "c.pddl").write_text(only) and tmp_path / "c.pddl"))


def test_without_conditions_the_simplest_candidate_is_written_and_the_header_says_so(bk):
    """A theory learned without --conditions has no action_requires: nothing to check the candidates against."""
    bare = COUNT.replace("action_requires(count, [count_log = 1, max_int = 100]).\n", "")
    text = export_theory(dataclasses.replace(theory_of(bare), max_tests=None), "count", bk=bk).text
    assert "      (increase (v) 1)\n" in text and "      (increase (w) 4)\n" in text
    assert "; Without --conditions nothing was checked against a region for count: the simplest candidate is written" in text


def test_with_conditions_candidates_are_checked_also_without_a_numeric_test(bk):
    """Found by review: with --conditions but no numeric test in action_requires the check was skipped, so
    `+ 1` was written although `+ 0.01 * max_int` also fits and nothing says max_int = 100."""
    bare = COUNT.replace("action_requires(count, [count_log = 1, max_int = 100]).\n", "action_requires(count, [flag = 1]).\n")
    result = export_theory(theory_of(bare), "count", bk=bk)
    assert result.actions_left_out == 1 and "differ where the action was taken" in result.text, result.text


def test_a_change_without_candidates_leaves_the_action_out(bk):
    """Under intersect, a sometimes-effect's candidates are refuted: it is in action_changes with none left."""
    wiped = action("count", "", "    [v, [incremented(X:num, Y:num)]]", "v, w", "action_requires(count, [max_int = 100]).")
    text = export_theory(theory_of(wiped), "count", bk=bk).text
    assert "; left out: action count, since w changes, but no candidate says how" in text


def test_a_feature_that_changed_but_that_the_theory_forgot_leaves_the_action_out(bk, tmp_path):
    """A sometimes-effect with no condition and no candidate left is in no fact of the theory but
    `action_requires` (it was there before every occurrence) and not in `action_preserves`: the export
    cannot write the action as if the feature never changed (planbench visits before set_to_constant)."""
    move = action(
        "move", "_P1:aircraft", "    [at(param(1), c1), [became_true(0:bool, 1:bool)]]", "",
        "action_requires(move, [fuel(param(1)) =< 270, fuel(param(1)) >= 0, v = 1]).", preserves="v",
    ).replace("at(param(1), c1)", "at(param(1), param(1))")
    text = export_theory(theory_of(move), "m", bk=bk).text
    assert "; left out: action move, since fuel(param(1)) had an effect in some occurrences, and the theory does not say which" in text
    kept = move.replace("action_preserves(move, [v])", "action_preserves(move, [fuel(param(1)), v])")
    assert "(:action move" in export_theory(theory_of(kept), "m", bk=bk).text
    # an atom of a closed-world predicate that is false passes `= 0` while absent, so it need not be preserved
    # (rover's recharge); any other feature at 0 before every occurrence was there, and had an effect somewhere
    closed = kept.replace("v = 1]", "v = 1, at(param(1), c2) = 0]")
    assert "; left out: action move, since at(param(1), c2) had an effect" in export_theory(theory_of(closed), "m", bk=bk).text
    (tmp_path / "closed.pl").write_text(BK + "closed_world(at, 2).\n")
    closed_bk = load_bk([str(tmp_path / "closed.pl")])
    assert "(:action move" in export_theory(theory_of(closed), "m", bk=closed_bk).text
    counted = kept.replace("v = 1]", "v = 1, count(param(1)) = 0]")  # numeric, not closed-world: found by review
    assert "; left out: action move, since count(param(1)) had an effect" in export_theory(theory_of(counted), "m", bk=closed_bk).text
