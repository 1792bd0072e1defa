"""Numeric conditions of `when` effects: a rover whose drives fail without battery enough for the path.

In the logs, a drive with too little battery changed nothing; `--conditions`
learns `battery(param(1)) >= energy(param(2), param(3))` for each of its
effects.  The export writes it as a numeric condition comparing two fluents,
`(when (>= (battery ?p1) (energy ?p2 ?p3)) ...)`, and ENHSP plans with it: it
must recharge before the drive that the battery could not pay for.

A sample where there is no rock also changed nothing, and some failed samples
were where the rover had already sampled: `became_true` and `toggled` both fit
`sampled` under `rock(param(2)) = 1` and differ where `sampled` is 1.  Since
`became_true` held in every sample that changed it, `sampled` was 0 before each
of them; the export writes the add under the condition and the precondition
`(or (not (rock ?p2)) (not (sampled ?p1 ?p2)))`, true before every sample of
the logs, which keeps the planner where the two agree.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.pddl.exporter import export_theory
from evolt_cli.theory import read_theory

from enhsp import enhsp_output, enhsp_plan, needs_java

HEAD = ":- discontiguous((action_theory/3, action_observed/3, action_preserves/2, action_changes/2, action_when/3, action_requires/2)).\n"
COND = "[battery(param(1)) >= energy(param(2), param(3))]"
THEORY = f"""action_theory(drive, [_P1:rover, _P2:waypoint, _P3:waypoint], relation_is([
    [at(param(1), param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [at(param(1), param(3)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]],
    [battery(param(1)), [decreased(X:num, Y:num), where(minus_feature(X:num, Y:num), ['F' = energy(param(2), param(3))])]]
])).
action_observed(drive, 9, 9).
action_preserves(drive, [energy(param(2), param(3)), path(param(2), param(3))]).
action_changes(drive, []).
action_when(drive, at(param(1), param(2)), {COND}).
action_when(drive, at(param(1), param(3)), {COND}).
action_when(drive, battery(param(1)), {COND}).
action_requires(drive, [at(param(1), param(2)) = 1, at(param(1), param(3)) = 0, battery(param(1)) =< 9, battery(param(1)) >= 0,
    energy(param(2), param(3)) =< 4, energy(param(2), param(3)) >= 1, path(param(2), param(3)) = 1]).

action_theory(recharge, [_P1:rover, _P2:waypoint], relation_is([
    [battery(param(1)), [increased(X:num, Y:num), where(offset(X:num, Y:num), ['C' = 4])]]
])).
action_observed(recharge, 5, 5).
action_preserves(recharge, [at(param(1), param(2)), sunny(param(2))]).
action_changes(recharge, []).
action_when(recharge, battery(param(1)), [battery(param(1)) =< 5]).
action_requires(recharge, [at(param(1), param(2)) = 1, battery(param(1)) =< 9, battery(param(1)) >= 0, sunny(param(2)) = 1]).
"""
SAMPLE = """action_theory(sample, [_P1:rover, _P2:waypoint], relation_is([
    [rock(param(2)), [became_false(1:bool, 0:bool), toggled(X:bool, Y:bool)]],
    [sampled(param(1), param(2)), [became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]]
])).
action_observed(sample, 8, 8).
action_preserves(sample, [at(param(1), param(2)), battery(param(1))]).
action_changes(sample, []).
action_when(sample, rock(param(2)), [rock(param(2)) = 1]).
action_when(sample, sampled(param(1), param(2)), [rock(param(2)) = 1]).
action_requires(sample, [at(param(1), param(2)) = 1, battery(param(1)) =< 9, battery(param(1)) >= 0]).
"""
BK = """type(rover, obj). type(waypoint, obj).
pddl_predicate(at, [rover, waypoint]). pddl_predicate(path, [waypoint, waypoint]). pddl_predicate(sunny, [waypoint]).
pddl_predicate(rock, [waypoint]). pddl_predicate(sampled, [rover, waypoint]).
pddl_function(battery, [rover]). pddl_function(energy, [waypoint, waypoint]).
"""
PROBLEM = """(define (problem short) (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint)
  (:init (at rover1 wp1) (path wp1 wp2) (path wp2 wp1) (sunny wp1)
    (= (battery rover1) 2) (= (energy wp1 wp2) 3) (= (energy wp2 wp1) 3))
  (:goal (at rover1 wp2)))
"""
SAMPLING = """(define (problem rocks) (:domain rover)
  (:objects rover1 - rover wp1 wp2 - waypoint)
  (:init (at rover1 wp1) (path wp1 wp2) (path wp2 wp1) (rock wp2)
    (= (battery rover1) 5) (= (energy wp1 wp2) 3) (= (energy wp2 wp1) 3))
  (:goal (sampled rover1 wp2)))
"""


def exported(tmp_path: Path, text: str = THEORY + SAMPLE) -> str:
    (tmp_path / "domain.pl").write_text(BK)
    theory = dataclasses.replace(read_theory(HEAD + text), max_tests=2)
    result = export_theory(theory, "rover", bk=load_bk([str(tmp_path / "domain.pl")]))
    assert result.actions_left_out == 0, result.text
    return result.text


def test_a_condition_comparing_two_fluents_is_a_numeric_when(tmp_path):
    text = exported(tmp_path)
    drive = text.split("(:action drive\n")[1].split("\n  )\n")[0]
    for effect in ("(not (at ?p1 ?p2))", "(at ?p1 ?p3)", "(decrease (battery ?p1) (energy ?p2 ?p3))"):
        assert f"      (when (>= (battery ?p1) (energy ?p2 ?p3)) {effect})\n" in drive, drive
    assert "      (when (<= (battery ?p1) 5) (increase (battery ?p1) 4))\n" in text
    assert ":conditional-effects" in text and ":numeric-fluents" in text


def test_an_add_under_a_condition_is_guarded_where_its_candidates_differ(tmp_path):
    text = exported(tmp_path)
    sample = text.split("(:action sample\n")[1].split("\n  )\n")[0]
    assert "      (or (not (rock ?p2)) (not (sampled ?p1 ?p2)))\n" in sample.split(":effect")[0]
    assert "      (when (rock ?p2) (sampled ?p1 ?p2))\n" in sample and "      (not (rock ?p2))\n" in sample
    assert ":disjunctive-preconditions" in text
    # where action_requires already fixes the old value, no guard is needed
    fixed = SAMPLE.replace("[at(param(1), param(2)) = 1,", "[at(param(1), param(2)) = 1, sampled(param(1), param(2)) = 0,")
    plain = exported(tmp_path, fixed)
    assert "(or " not in plain and "      (when (rock ?p2) (sampled ?p1 ?p2))\n" in plain
    # a toggle alone (no constant candidate) fixes nothing: still left out
    toggle = SAMPLE.replace("[became_true(0:bool, 1:bool), toggled(X:bool, Y:bool)]", "[toggled(X:bool, Y:bool)]")
    (tmp_path / "domain.pl").write_text(BK)
    only = export_theory(dataclasses.replace(read_theory(HEAD + toggle), max_tests=2), "rover", bk=load_bk([str(tmp_path / "domain.pl")]))
    assert "; left out: action sample, since sampled(param(1), param(2)) toggles under a condition" in only.text


def test_a_numeric_condition_is_negated_as_a_comparison_in_the_guard(tmp_path):
    """Without at(param(1), param(3)) = 0 in action_requires, drive's add needs the guard too."""
    loose = THEORY.replace("at(param(1), param(3)) = 0, ", "")
    text = exported(tmp_path, loose + SAMPLE)
    drive = text.split("(:action drive\n")[1].split("\n  )\n")[0]
    assert "      (or (< (battery ?p1) (energy ?p2 ?p3)) (not (at ?p1 ?p3)))\n" in drive.split(":effect")[0]
    assert "      (when (>= (battery ?p1) (energy ?p2 ?p3)) (at ?p1 ?p3))\n" in drive
    pddl = pytest.importorskip("pddl")
    (tmp_path / "loose.pddl").write_text(text)
    pddl.parse_domain(str(tmp_path / "loose.pddl"))


def plan(tmp_path: Path, problem: str, theory: str = THEORY + SAMPLE) -> list[str]:
    pddl = pytest.importorskip("pddl")
    (tmp_path / "learned.pddl").write_text(exported(tmp_path, theory))
    pddl.parse_domain(str(tmp_path / "learned.pddl"))
    (tmp_path / "problem.pddl").write_text(problem)
    return enhsp_plan(tmp_path, tmp_path / "learned.pddl", tmp_path / "problem.pddl")


@needs_java
def test_enhsp_recharges_before_the_drive_the_battery_cannot_pay_for(tmp_path):
    assert plan(tmp_path, PROBLEM) == ["(recharge rover1 wp1)", "(drive rover1 wp1 wp2)"]


@needs_java
def test_enhsp_plans_with_the_guarded_sample(tmp_path):
    assert plan(tmp_path, SAMPLING) == ["(drive rover1 wp1 wp2)", "(sample rover1 wp2)"]


@needs_java
def test_enhsp_plans_with_a_numeric_guard(tmp_path):
    loose = THEORY.replace("at(param(1), param(3)) = 0, ", "") + SAMPLE
    assert plan(tmp_path, PROBLEM, loose) == ["(recharge rover1 wp1)", "(drive rover1 wp1 wp2)"]
