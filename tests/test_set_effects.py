"""Set effects: a feature set to a constant, unchanged where it already had that value.

A robot's heading is set to 90 by every move east and to 270 by every move
west; a second move east in a row changes nothing.  With `--conditions` the
learner keeps `set_to_constant` for the heading of a move east with no
`action_when` (no bound on the heading separates the moves that changed it,
and the candidate holds in every occurrence, also where the heading stayed),
and the export writes the plain `assign` -- checked with ENHSP, which must find
a plan that needs the new heading.  A real sometimes-effect (a counter that stops at
its limit) still gets its condition.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

from enhsp import enhsp_output, enhsp_plan, needs_java

DOMAIN = """(define (domain compass)
  (:requirements :strips :typing :numeric-fluents)
  (:types robot room)
  (:predicates (at ?r - robot ?x - room) (east ?a ?b - room) (west ?a ?b - room))
  (:functions (heading ?r - robot))
  (:action go_east :parameters (?r - robot ?a ?b - room)
    :precondition (and (at ?r ?a) (east ?a ?b))
    :effect (and (not (at ?r ?a)) (at ?r ?b) (assign (heading ?r) 90)))
  (:action go_west :parameters (?r - robot ?a ?b - room)
    :precondition (and (at ?r ?a) (west ?a ?b))
    :effect (and (not (at ?r ?a)) (at ?r ?b) (assign (heading ?r) 270))))
"""


def problem(name: str, heading: int, start: str, goal: str = "(at robot1 r0)") -> str:
    line = "(east r0 r1) (east r1 r2) (east r2 r3) (west r1 r0) (west r2 r1) (west r3 r2)"
    return (
        f"(define (problem {name}) (:domain compass) (:objects robot1 - robot r0 r1 r2 r3 - room)\n"
        f"  (:init (at robot1 {start}) {line} (= (heading robot1) {heading}))\n  (:goal {goal}))\n"
    )


# every move east or west sets the heading; in a row, the second one changes nothing
PLANS = {
    "p1": (0, "r0", "go_east robot1 r0 r1\ngo_east robot1 r1 r2\ngo_east robot1 r2 r3\ngo_west robot1 r3 r2\ngo_west robot1 r2 r1\n"),
    "p2": (180, "r3", "go_west robot1 r3 r2\ngo_west robot1 r2 r1\ngo_east robot1 r1 r2\ngo_west robot1 r2 r1\ngo_west robot1 r1 r0\n"),
    "p3": (270, "r1", "go_west robot1 r1 r0\ngo_east robot1 r0 r1\ngo_east robot1 r1 r2\n"),
}


def run(*args: str):
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result


def learned(tmp_path: Path, *options: str) -> tuple[str, str]:
    (tmp_path / "compass.pddl").write_text(DOMAIN)
    files = []
    for name, (heading, start, steps) in PLANS.items():
        (tmp_path / f"{name}.pddl").write_text(problem(name, heading, start))
        (tmp_path / f"{name}.plan").write_text("".join(f"({s})\n" for s in steps.splitlines()))
        files += [str(tmp_path / f"{name}.pddl"), str(tmp_path / f"{name}.plan")]
    logs = tmp_path / "logs"
    run("import", "pddl", str(tmp_path / "compass.pddl"), *files, "-o", str(logs))
    bk = str(logs / "domain.pl")
    theory = tmp_path / "theory.pl"
    run("learn", str(logs / "states.pl"), str(logs / "actions.pl"), "--bk", bk, "--conditions", *options, "-q", "-o", str(theory))
    run("export", "pddl", str(theory), "--bk", bk, "-o", str(tmp_path / "learned.pddl"))
    return theory.read_text(), (tmp_path / "learned.pddl").read_text()


def action_text(domain: str, name: str) -> str:
    return domain.split(f"(:action {name}\n")[1].split("\n  )\n")[0]


def test_a_set_effect_is_learned_without_condition_and_exported_plainly(tmp_path):
    """go_east: the heading changed from 0 and 270, not from 90 -- no bound separates that, set_to_constant
    explains it everywhere.  go_west: it changed from 90 and 180, not from 270 -- `heading =< 180` separates,
    and that condition is kept (it is true where the set changes something)."""
    theory, domain = learned(tmp_path)
    assert "[heading(param(1)), [where(set_to_constant(_:num, Y:num), ['C' = 90])]]" in theory
    assert "action_when(go_east, heading" not in theory
    assert "heading(param(1))" not in theory.split("action_changes(go_east, [")[1].split("]")[0]  # changed in 3 of 6
    assert "action_when(go_west, heading(param(1)), [heading(param(1)) =< 180])." in theory
    assert "left out: action" not in domain
    east = action_text(domain, "go_east")
    assert "      (assign (heading ?p1) 90)\n" in east and "(when" not in east
    assert "      (when (<= (heading ?p1) 180) (assign (heading ?p1) 270))\n" in action_text(domain, "go_west")


def test_under_refine_changed_a_set_effect_without_condition_is_left_out(tmp_path):
    """The rule is intersect's: under `changed` the candidates were refined over the changes only,
    and no numeric interval separates the headings 0 and 270 (changed) from 90 (kept)."""
    theory, domain = learned(tmp_path, "--refine", "changed")
    assert "effect_support(go_east, heading(param(1)), 3, 6)." in theory
    assert "action_when(go_east, heading" not in theory
    assert "; left out: action go_east, since heading(param(1)) changed in 3 of 6 occurrences, with no condition" in domain


def test_explain_says_no_condition_is_needed(tmp_path):
    learned(tmp_path)
    logs = tmp_path / "logs"
    result = run("explain", "go_east", str(logs / "states.pl"), str(logs / "actions.pl"), "--bk", str(logs / "domain.pl"), "--conditions")
    assert "no condition needed: a candidate also holds where it had no effect" in result.output


COUNTER = """action(inc, 2, []). action(inc, 4, []). action(inc, 6, []). action(inc, 8, []).
state_spec(1, [[n, 1:num]]). state_spec(3, [[n, 2:num]]). state_spec(5, [[n, 3:num]]).
state_spec(7, [[n, 3:num]]). state_spec(9, [[n, 3:num]]).
"""


def test_a_real_sometimes_effect_still_gets_its_condition(tmp_path):
    """`inc` adds 1 until the counter is 3: `incremented` fails where it stayed, so the condition is learned."""
    (tmp_path / "log.pl").write_text(COUNTER)
    result = run("learn", str(tmp_path / "log.pl"), "--conditions")
    assert "action_when(inc, n, [n =< 2])." in result.output
    assert "incremented(X:num, Y:num)" in result.output


@needs_java
def test_enhsp_plans_with_the_learned_set_effects(tmp_path):
    """The goal needs the robot facing west at r1: only a move west ending there gives it."""
    _, domain = learned(tmp_path)
    (tmp_path / "goal.pddl").write_text(problem("goal", 90, "r0", "(and (at robot1 r1) (>= (heading robot1) 270))"))
    steps = enhsp_plan(tmp_path, tmp_path / "learned.pddl", tmp_path / "goal.pddl")
    assert steps[-1] == "(go_west robot1 r2 r1)", steps


# A candidate that holds where the value changed and loops where it stayed: the set-effect proofs (on the kept
# value) run past the step limit, the candidate is not kept, and learn says why instead of dropping it silently.
SPIN_STATES = """state_spec(1, [[x, 0:num]]).
state_spec(3, [[x, 5:num]]).
state_spec(5, [[x, 5:num]]).
state_spec(7, [[x, 9:num]]).
state_spec(9, [[x, 5:num]]).
"""
SPIN_ACTIONS = "action(set, 2, []).\naction(set, 4, []).\naction(up, 6, []).\naction(set, 8, []).\n"
SPIN_BK = """sets_or_spins(X:num, Y:num) :- same_or_spin(X, Y), Y =:= C.
same_or_spin(X, Y) :- X =\\= Y.
same_or_spin(X, Y) :- X =:= Y, spin.
spin :- spin.
"""


def test_a_set_effect_proof_past_the_step_limit_is_a_warning(tmp_path):
    from evolt_cli.tasks.learn import LearnOptions, learn

    for name, text in (("states.pl", SPIN_STATES), ("actions.pl", SPIN_ACTIONS), ("bk.pl", SPIN_BK)):
        (tmp_path / name).write_text(text)
    files = [str(tmp_path / "states.pl"), str(tmp_path / "actions.pl")]
    result = learn(files, [str(tmp_path / "bk.pl")], options=LearnOptions(conditions=True))
    told = [str(w) for w in result.warnings]
    assert any("sets_or_spins/2 exceeded the step limit" in w for w in told), told
    assert len(told) == len(set(told))
    action = next(a for a in result.theory.actions if a.name == "set")
    kept = [c for _, cands in action.relations for c in cands]
    assert [c.head.name for c in kept] == ["set_to_constant"]  # the looping candidate is not kept
