"""`evolt import pddl`: PDDL domains and N-SAM/SAM trajectories as EVOLT logs."""

from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.pddl.importer import effects_of, episode_id, import_pddl, parse_sexprs, read_domain, sexpr_text
from evolt_cli.errors import DataError, ParseError
from evolt_cli.theory import read_theory

from golden import ROOT

LOGISTICS = ROOT / "data/logistics"
DOMAIN = "data/logistics/domain.pddl"
TRAJECTORIES = [f"data/logistics/delivery{i}.trajectory" for i in (1, 2, 3)]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def run(*args: str):
    return CliRunner().invoke(main, list(args))


# -- the example: golden files, and they learn ------------------------------------


def _untyped(text: str) -> str:
    """The import's actions as they were before object types (data/logistics keeps that, so its theories stay as they are)."""
    text = re.sub(r":(truck|location|package)\b", ":obj", text)
    return text.replace("o1:T1", "o1:obj")


def test_import_writes_the_committed_files_with_object_types(tmp_path):
    result = run("import", "pddl", DOMAIN, *TRAJECTORIES, "-o", str(tmp_path / "out"))
    assert result.exit_code == 0, result.output
    # the states are the committed ones (their objects are keys, untyped), the actions up to the object types
    assert (tmp_path / "out" / "states.pl").read_text() == (LOGISTICS / "states.pl").read_text()
    assert _untyped((tmp_path / "out" / "actions.pl").read_text()) == (LOGISTICS / "actions.pl").read_text()
    bk = (tmp_path / "out" / "domain.pl").read_text()
    committed = (LOGISTICS / "domain.pl").read_text().splitlines()
    assert [line for line in bk.splitlines() if line.startswith("key(")] == committed[3:]
    assert "type(truck, obj).\ntype(location, obj)." not in bk  # sorted
    assert "type(location, obj).\ntype(package, obj).\ntype(truck, obj).\n" in bk
    assert "closed_world(road, 2).\n" in bk and "pddl_predicate(road, [location, location]).\n" in bk
    assert "pddl_function('fuel-used', []).\n" in bk and "pddl_function(distance, [location, location]).\n" in bk
    assert "[at, t1, l1, 1:bool]" in (tmp_path / "out" / "states.pl").read_text()
    assert "action(drive, 4, [t1:truck, l1:location, l2:location])." in (tmp_path / "out" / "actions.pl").read_text()
    assert "3 episode(s), 20 snapshots, 17 actions" in result.stderr


def test_trajectory_order_does_not_matter():
    forward = import_pddl(DOMAIN, TRAJECTORIES)
    backward = import_pddl(DOMAIN, list(reversed(TRAJECTORIES)))
    assert forward == backward


def test_imported_logs_learn(tmp_path):
    out = tmp_path / "out"
    assert run("import", "pddl", DOMAIN, *TRAJECTORIES, "-o", str(out)).exit_code == 0
    result = run("learn", str(out / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "domain.pl"), "-q")
    assert result.exit_code == 0, result.output
    theory = {a.name: a for a in read_theory(result.stdout).actions}
    assert {name: (a.used, a.seen) for name, a in theory.items()} == {
        "drive": (7, 7), "load": (3, 3), "refuel": (3, 3), "unload": (4, 4),
    }
    assert theory["drive"].params == ("truck", "location", "location")  # the PDDL types


def test_encoding_of_one_small_trajectory(tmp_path):
    domain = tmp_path / "d.pddl"
    domain.write_text(
        "(define (domain d) (:predicates (on ?x) (ready)) (:functions (level ?x) (total-cost))"
        " (:action go :parameters (?x) :precondition (on ?x) :effect (not (on ?x))))"
    )
    traj = tmp_path / "Run-1.trajectory"
    traj.write_text(
        "((:init (on a) (ready) (= (level a) 2) (= (total-cost) 0.5))\n"
        "(operator: (GO a))\n"
        "(:state (ready) (= (level a) 3) (= (total-cost) 1.5)))\n"
    )
    out = import_pddl(str(domain), [str(traj)])
    states = out.states.split("episode(run_1).\n")[1]
    assert states == (
        "state_spec(1, [\n    [level, a, 2:num],\n    [on, a, 1:bool],\n    [ready, 1:bool],\n"
        "    ['total-cost', 0.5:num]\n]).\n"
        "state_spec(3, [\n    [level, a, 3:num],\n    [on, a, 0:bool],\n    [ready, 1:bool],\n"
        "    ['total-cost', 1.5:num]\n]).\n"
    )
    assert out.actions.endswith("episode(run_1).\naction(go, 2, [a:obj]).\n")
    assert out.domain.split("do not edit.\n")[1] == (
        "key(level, 1).\nkey(on, 1).\nclosed_world(on, 1).\nclosed_world(ready, 0).\n"
        "pddl_predicate(on, [obj]).\npddl_predicate(ready, []).\n"
        "pddl_function(level, [obj]).\npddl_function('total-cost', []).\npddl_action(go, [obj]).\n"
    )


def test_episode_ids():
    assert episode_id("a/B c.trajectory") == "b_c"
    assert episode_id("x/10.trajectory") == "e_10"


def test_two_files_with_one_episode_name(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for folder in ("a", "b"):
        (tmp_path / folder / "t.trajectory").write_text((LOGISTICS / "delivery1.trajectory").read_text())
    with pytest.raises(DataError, match="both become episode t"):
        import_pddl(DOMAIN, [str(tmp_path / "a/t.trajectory"), str(tmp_path / "b/t.trajectory")])


def test_episodes_are_written_in_natural_order_and_stream(tmp_path):
    """walk2 before walk10, as learn orders episodes: so a log learn streams is read once (it stopped at walk2, then
    read the whole log again in memory, when the episodes came as sorted strings)."""
    from evolt_cli.tasks.learn import learn

    paths = []
    for name in ("walk10", "walk2", "walk1"):
        paths.append(str(tmp_path / f"{name}.trajectory"))
        (tmp_path / f"{name}.trajectory").write_text((LOGISTICS / "delivery1.trajectory").read_text())
    out = import_pddl(DOMAIN, paths)
    assert re.findall(r"^episode\((\w+)\)\.$", out.states, re.M) == ["walk1", "walk2", "walk10"]
    assert re.findall(r"^episode\((\w+)\)\.$", out.actions, re.M) == ["walk1", "walk2", "walk10"]
    for name in ("states", "actions", "domain"):
        (tmp_path / f"{name}.pl").write_text(getattr(out, name))
    logs, bk = [str(tmp_path / "states.pl"), str(tmp_path / "actions.pl")], [str(tmp_path / "domain.pl")]
    streamed, in_memory = learn(logs, bk, stream=True), learn(logs, bk, stream=False)
    assert not any("not streaming" in n for n in streamed.notes), streamed.notes
    assert streamed.theory == in_memory.theory


# -- the reader -------------------------------------------------------------------


def test_domain_is_read():
    domain = read_domain(DOMAIN)
    assert domain.name == "logistics-fuel"
    assert domain.types == {"truck": "object", "location": "object", "package": "object"}
    assert domain.predicates["road"].params == (("?from", "location"), ("?to", "location"))
    assert sorted(domain.functions) == ["current_load", "distance", "fuel", "fuel-used", "weight"]
    assert effects_of(domain.actions["load"]) == [
        "(in ?1 ?2)", "(increase (current_load ?2) (weight ?1))", "(not (pkg-at ?1 ?3))",
    ]


def test_sexpr_positions_and_case():
    (x,) = parse_sexprs("; c\n(Define\n  (a B))", "f")
    assert sexpr_text(x) == "(define (a b))" and str(x.items[1].pos) == "f:3:3"


# -- errors, located in the PDDL files (exit 2) ------------------------------------


def write_case(tmp_path, trajectory: str, domain: str | None = None):
    d = tmp_path / "domain.pddl"
    d.write_text(domain if domain is not None else (LOGISTICS / "domain.pddl").read_text())
    t = tmp_path / "t.trajectory"
    t.write_text(trajectory)
    return str(d), str(t)


INIT = "((:init (at t1 l1) (road l1 l2) (= (fuel t1) 5) (= (distance l1 l2) 3))\n"


@pytest.mark.parametrize(
    "trajectory, where, message, hint",
    [
        (INIT + "(operator: (drive t1 l1 l2)\n", "2:1", "this '(' is never closed", "add the missing ')'"),
        (INIT + "(operator: (drive t1 l1 l2)))\n)", "3:1", "unexpected ')'", "remove it"),
        (INIT + "(operator: (drvie t1 l1 l2))\n(:state (at t1 l2)))", "2:13", "operator drvie is not declared", "did you mean drive?"),
        (INIT + "(operator: (drive t1 l1))\n(:state (at t1 l2)))", "2:13", "operator drive takes 3 argument(s), not 2", "write (drive ?t ?from ?to)"),
        (INIT + "(operator: (drive t1 l1 l2))\n(:state (at t1 l2) (parked t1)))", "3:21", "predicate parked is not declared", "the domain declares"),
        (INIT + "(operator: (drive t1 l1 l2))\n(:state (= (fuell t1) 2)))", "3:13", "function fuell is not declared", "did you mean fuel?"),
        (INIT + "(operator: (drive t1 l1 l2))\n(:state (= (fuel t1) lots)))", "3:22", "must be a number", None),
        (INIT + "(operator: (drive t1 l1 l2)))", "2:1", "expected (:state ...) after the operator", "a trajectory is"),
        ("((:state (at t1 l1)))", "1:2", "expected (:init ...)", "a trajectory is"),
        (INIT + "(drive t1 l1 l2) (:state))", "2:1", "expected (operator: (name obj ...))", None),
    ],
)
def test_trajectory_errors_are_located(tmp_path, trajectory, where, message, hint):
    domain, traj = write_case(tmp_path, trajectory)
    result = run("import", "pddl", domain, traj, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    first = result.stderr.splitlines()[0]
    assert first.startswith(f"{traj}:{where}: error: "), first
    assert message in first
    if hint:
        assert f"hint: {hint}" in result.stderr
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()  # nothing written


@pytest.mark.parametrize(
    "domain, where, message",
    [
        ("(define (domain d) (:predicates (p ?x) (p ?y)))", "1:41", "predicate p is declared twice"),
        ("(define (problem d))", "1:10", "expected (domain NAME), this is a problem file"),
        ("(define (domain d) (:predicates (p ?x -)))", "1:40", "unexpected ')' in this PDDL domain; expected '(', a name"),
        ("(define (domain d) (:predicates (p)) (:functions (p)))", "1:51", "p is both a predicate and a function"),
        ("(define (domain d)) x", "1:21", "unexpected 'x' in this PDDL domain; expected <end-of-file>"),
        ("(define (domain d) (:predicates (p)) (:action a :parameters () :effect (q)))", "1:73", "predicate q is not declared"),
        ("(define (domain d) (:functions (f)) (:action a :parameters () :effect (increase (f) 1e999999)))", "1:85", "cannot read the number here ('1e999999')"),
        ("(define (domain d) (:predicates (either)))", "1:34", "the PDDL domain is refused: invalid name 'either': it is a keyword"),
        ("(define (domain d) (:durative-action a))", "1:21", "durative actions are not read"),
    ],
)
def test_domain_errors_are_located(tmp_path, domain, where, message):
    d, t = write_case(tmp_path, INIT + ")", domain)
    result = run("import", "pddl", d, t, "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"{d}:{where}: error: {message}"), result.stderr


def test_missing_file_is_an_error(tmp_path):
    result = run("import", "pddl", str(tmp_path / "nope.pddl"), TRAJECTORIES[0], "-o", str(tmp_path))
    assert result.exit_code == 2 and "nope.pddl" in result.stderr


def test_parse_errors_are_parse_errors():
    with pytest.raises(ParseError):
        parse_sexprs("(a))", "f")


def test_unwritable_output_is_an_error_not_a_crash(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = run("import", "pddl", DOMAIN, *TRAJECTORIES, "-o", str(blocker / "sub"))
    assert result.exit_code == 2 and "error: cannot write into" in result.stderr
    assert "Traceback" not in result.output


# -- the example is honest: every step of the trajectories is domain.pddl's effect --


@pytest.mark.parametrize("path", TRAJECTORIES)
def test_example_trajectories_follow_the_domain(path):
    """The simulator of plans (evolt_cli.pddl.simulate) takes each step to the trajectory's next state."""
    from fractions import Fraction

    from evolt_cli.errors import Pos
    from evolt_cli.pddl.importer import read_trajectory
    from evolt_cli.pddl.logtext import object_types
    from evolt_cli.pddl.reading import Problem
    from evolt_cli.pddl.sexpr import PlanStep
    from evolt_cli.pddl.simulate import World, step

    domain = read_domain(DOMAIN)
    trajectory = read_trajectory(path, domain)
    problem = Problem("p", domain.name, path, object_types(trajectory, domain), frozenset(), {}, None, frozenset())

    def world(state):
        return World(state.atoms, tuple((k, Fraction(str(v))) for k, v in state.fluents))

    here = Pos(path, 1, 1)
    state = world(trajectory.init)
    for s in trajectory.steps:
        state = step(domain, problem, state, PlanStep(s.operator, s.args, here, (here,) * len(s.args), here))
        assert state == world(s.state), (path, s.operator, s.args)
    assert len(trajectory.steps) >= 5
