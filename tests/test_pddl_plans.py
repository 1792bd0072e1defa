"""`evolt import pddl DOMAIN (PROBLEM PLAN)...`: plans simulated into logs, and the reader's limits.

The main check: the logistics trajectories of data/ turned into problem and
plan files (each trajectory's :init as the problem, its operators as the
plan) import to the same logs, and so learn the same theory.
"""

from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.pddl.importer import import_pddl, read_domain, read_trajectory
from evolt_cli.pddl.logtext import object_types

from golden import ROOT

LOGISTICS = ROOT / "data/logistics"
DOMAIN = str(LOGISTICS / "domain.pddl")
TRAJECTORIES = [str(LOGISTICS / f"delivery{i}.trajectory") for i in (1, 2, 3)]


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def _fluent(key, value) -> str:
    name, *objs = key
    return f"(= ({' '.join([name, *objs])}) {value})"


def as_problem_and_plan(path: str, folder) -> tuple[str, str]:
    """The trajectory at ``path`` as a problem file and a plan file in ``folder``."""
    domain = read_domain(DOMAIN)
    t = read_trajectory(path, domain)
    types = object_types(t, domain)
    objects = " ".join(f"{o} - {ty}" for o, ty in sorted(types.items()))
    init = [f"({' '.join(a)})" for a in sorted(t.init.atoms)] + [_fluent(k, v) for k, v in t.init.fluents]
    last = sorted(t.steps[-1].state.atoms)[0]
    problem = folder / f"{t.episode}.pddl"
    problem.write_text(
        f"(define (problem {t.episode}) (:domain logistics-fuel)\n  (:objects {objects})\n"
        f"  (:init\n    {' '.join(init)})\n  (:goal ({' '.join(last)}))\n  (:metric minimize (fuel-used)))\n"
    )
    plan = folder / f"{t.episode}.plan"
    plan.write_text("".join(f"{i}: ({' '.join([s.operator, *s.args])})\n" for i, s in enumerate(t.steps)) + "; cost = 1 (unit cost)\n")
    return str(problem), str(plan)


def test_plans_import_as_their_trajectories(tmp_path):
    pairs = [p for path in TRAJECTORIES for p in as_problem_and_plan(path, tmp_path)]
    from_plans = import_pddl(DOMAIN, pairs)
    from_trajectories = import_pddl(DOMAIN, TRAJECTORIES)

    def body(text: str) -> str:
        return text.split("do not edit.\n", 1)[1]

    assert body(from_plans.states) == body(from_trajectories.states)
    assert body(from_plans.actions) == body(from_trajectories.actions)
    assert body(from_plans.domain) == body(from_trajectories.domain) + "metric_function('fuel-used').\n"
    assert (from_plans.episodes, from_plans.snapshots, from_plans.steps) == (3, 20, 17)


def test_plans_learn_the_theory_of_their_trajectories(tmp_path):
    pairs = [p for path in TRAJECTORIES for p in as_problem_and_plan(path, tmp_path)]
    theories = []
    for name, inputs in (("plans", pairs), ("trajectories", TRAJECTORIES)):
        out = tmp_path / name
        assert run("import", "pddl", DOMAIN, *inputs, "-o", str(out)).exit_code == 0
        result = run("learn", str(out / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "domain.pl"), "-q")
        assert result.exit_code == 0, result.output
        theories.append(re.sub(r"^%.*\n", "", result.stdout, flags=re.M))
    assert theories[0] == theories[1]
    assert "action_theory(drive, [truck, location, location]" in theories[0] or "drive" in theories[0]


def test_a_trajectory_and_a_plan_mix(tmp_path):
    problem, plan = as_problem_and_plan(TRAJECTORIES[0], tmp_path)
    out = import_pddl(DOMAIN, [TRAJECTORIES[1], problem, plan])
    assert out.episodes == 2 and "episode(delivery1)." in out.states and "episode(delivery2)." in out.states


# -- the simulator ------------------------------------------------------------------

NUMERIC = """(define (domain tanks)
  (:requirements :typing :numeric-fluents :conditional-effects)
  (:types tank - object big - tank)
  (:predicates (open ?t - tank) (full ?t - tank))
  (:functions (level ?t - tank) (cap ?t - tank) (pumped))
  (:action pour
    :parameters (?a ?b - tank)
    :precondition (and (open ?a) (not (= ?a ?b)) (>= (level ?a) (/ 1 3)))
    :effect (and (decrease (level ?a) (/ 1 3)) (increase (level ?b) (/ 1 3)) (increase (pumped) 0.1)
                 (when (>= (+ (level ?b) (/ 1 3)) (cap ?b)) (full ?b))))
  (:action close :parameters (?t - big) :precondition (open ?t) :effect (not (open ?t))))
"""
PROBLEM = """(define (problem two) (:domain tanks)
  (:objects a - big b - tank)
  (:init (open a) (= (level a) 1) (= (level b) 0) (= (cap a) 2) (= (cap b) 1) (= (pumped) 0.0))
  (:goal (full b)))
"""


def _case(tmp_path, plan: str, problem: str = PROBLEM, domain: str = NUMERIC):
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    (tmp_path / "p.plan").write_text(plan)
    return str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), str(tmp_path / "p.plan")


def test_numeric_fluents_are_exact(tmp_path):
    """Three pours of 1/3 empty a exactly (floats would leave 5.6e-17), and 0.1 three times is 0.3."""
    d, p, plan = _case(tmp_path, "(pour a b)\n(pour a b)\n0002: (pour a b) ; last\n(close a)\n")
    out = import_pddl(d, [p, plan])
    last = out.states.rsplit("state_spec(", 1)[1]
    assert "[level, a, 0:num]" in last and "[level, b, 1:num]" in last
    assert "[pumped, 0.3:num]" in last  # a float took part: written as a float, computed exactly
    assert "[full, b, 1:bool]" in last and "[open, a, 0:bool]" in last
    second = out.states.split("state_spec(")[2]
    assert "[level, b, 0.3333333333333333:num]" in second and "[full, b, 0:bool]" in second
    assert "action(pour, 2, [a:big, b:tank])." in out.actions
    assert "type(big, tank).\ntype(tank, obj).\n" in out.domain


@pytest.mark.parametrize(
    "plan, where, message, hint",
    [
        ("(pour a b)\n(pour b a)\n", "p.plan:2:1", "step (pour b a) is not applicable: (open b) does not hold", "check the steps before it"),
        ("(pour a b)\n(pour a b)\n(pour a b)\n(pour a b)\n", "p.plan:4:1", "(>= (level a) (/ 1 3)) is false: (level a) is 0", None),
        ("(pour a a)\n", "p.plan:1:1", "(not (= a a)) is false", None),
        ("(pur a b)\n", "p.plan:1:2", "action pur is not in domain tanks", "did you mean pour?"),
        ("(pour a c)\n", "p.plan:1:9", "object c is not in problem two", None),
        ("(pour a)\n", "p.plan:1:2", "action pour takes 2 object(s), not 1", "write (pour ?a ?b)"),
        ("(close b)\n", "p.plan:1:8", "b is a tank, but ?t of close takes a big", None),
        ("pour a b\n", "p.plan:1:1", "cannot read this plan line: 'pour a b'", "one step a line"),
        ("(pour a b)\n  (pour (a) b)\n", "p.plan:2:3", "cannot read this plan line", None),
        ("()\n", "p.plan:1:1", "an empty step ()", None),
    ],
)
def test_bad_plans_are_located(tmp_path, plan, where, message, hint):
    d, p, plan_file = _case(tmp_path, plan)
    result = run("import", "pddl", d, p, plan_file, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    first = result.stderr.splitlines()[0]
    assert first.startswith(f"{tmp_path}/{where}: error: "), first
    assert message in first, first
    if hint:
        assert hint in result.stderr
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "problem, where, message",
    [
        (PROBLEM.replace(":domain tanks", ":domain pipes"), "p.pddl:1:32", "this problem is for domain pipes, not tanks"),
        (PROBLEM.replace("(open a)", "(open c)"), "p.pddl:3:16", "object c is not declared"),
        (PROBLEM.replace("(open a)", "(shut a)"), "p.pddl:3:11", "predicate shut is not declared in the domain"),
        (PROBLEM.replace("(= (level b) 0)", "(= (level b) -1)"), "p.pddl:3:48", "cannot read the number here ('-1')"),
        (PROBLEM.replace("(= (level b) 0)", "(= (level b) 1e999999)"), "p.pddl:3:48", "cannot read the number here ('1e999999')"),
        (PROBLEM.replace("b - tank", "b - pipe"), "p.pddl:2:21", "object b has type pipe, which the domain does not declare"),
    ],
)
def test_bad_problems_are_located(tmp_path, problem, where, message):
    d, p, plan_file = _case(tmp_path, "(pour a b)\n", problem)
    result = run("import", "pddl", d, p, plan_file, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"{tmp_path}/{where}: error: {message}"), result.stderr
    assert not (tmp_path / "out").exists()


def test_a_problem_without_its_plan(tmp_path):
    d, p, _ = _case(tmp_path, "")
    result = run("import", "pddl", d, p, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2 and "no plan follows the problem" in result.stderr
    assert "PROBLEM PLAN pairs" in result.stderr


# -- issue 25 item 6: deep nesting and huge numbers ------------------------------------


def test_deep_nesting_reads_or_is_located(tmp_path):
    deep = "(and " * 500 + "(open ?a)" + ")" * 500
    domain = NUMERIC.replace("(and (open ?a) (not (= ?a ?b)) (>= (level ?a) (/ 1 3)))", deep)
    d, p, plan = _case(tmp_path, "(pour a b)\n", domain=domain)
    result = run("import", "pddl", d, p, plan, "-o", str(tmp_path / "out"))
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output and "RecursionError" not in result.output
    if result.exit_code == 2:
        assert re.match(r"\S+:\d+:\d+: error: ", result.stderr)
    trajectory = tmp_path / "t.trajectory"
    trajectory.write_text("((:init " + "(" * 500 + ")" * 500 + "))")
    result = run("import", "pddl", str(LOGISTICS / "domain.pddl"), str(trajectory), "-o", str(tmp_path / "out2"))
    assert result.exit_code == 2 and result.stderr.startswith(f"{trajectory}:1:10: error: expected a predicate name"), result.output


def test_a_huge_value_in_a_trajectory_is_refused(tmp_path):
    trajectory = tmp_path / "t.trajectory"
    trajectory.write_text("((:init (= (fuel t1) 1e999999)))")
    result = run("import", "pddl", str(LOGISTICS / "domain.pddl"), str(trajectory), "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"{trajectory}:1:22: error: the value of fuel is too large for a number"), result.stderr
    trajectory.write_text("((:init (= (fuel t1) " + "9" * 5000 + ")))")
    result = run("import", "pddl", str(LOGISTICS / "domain.pddl"), str(trajectory), "-o", str(tmp_path / "out"))
    assert result.exit_code == 2 and "too large" in result.stderr, result.output
    trajectory.write_text("((:init (= (fuel t1) " + "0" * 5000 + "3)))")  # leading zeros: 3 (a traceback before)
    result = run("import", "pddl", str(LOGISTICS / "domain.pddl"), str(trajectory), "-o", str(tmp_path / "zeros"))
    assert result.exit_code == 0, result.output
    assert "[fuel, t1, 3:num]" in (tmp_path / "zeros" / "states.pl").read_text()
