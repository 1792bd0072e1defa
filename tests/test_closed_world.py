"""Closed-world names (docs/conditions.md#closed-world-predicates): an unlisted atom reads as false.

`evolt import pddl` declares every PDDL predicate with ``closed_world(Name, N)``
and lists, per episode, only the atoms that hold somewhere in it.  A rover
that tried to drive to a waypoint it never reached in that episode has no
``at(rover, waypoint)`` entry there at all; the atom is still false.
"""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from evolt_cli.cli import main
import evolt_cli.theory as theory_api


def at(r: str, w: str, v: int) -> str:
    return f"[at, {r}:obj, {w}:obj, {v}:bool]"


def battery(r: str, v: int) -> str:
    return f"[battery, {r}:obj, {v}:num]"


# e1: two drives that work, each destination listed with 0 before it is reached;
# e2: a drive with an empty battery that changed nothing, to a waypoint c that e2 never lists.
TRAIN = {
    "e1": [
        ([at("r1", "a", 1), at("r1", "b", 0), battery("r1", 2)], "drive(r1:obj, a:obj, b:obj)"),
        ([at("r1", "a", 0), at("r1", "b", 1), battery("r1", 1)], "drive(r1:obj, b:obj, a:obj)"),
        ([at("r1", "a", 1), at("r1", "b", 0), battery("r1", 0)], "wait(r1:obj)"),
        ([at("r1", "a", 1), at("r1", "b", 0), battery("r1", 0)], None),
    ],
    "e2": [
        ([at("r1", "a", 1), battery("r1", 0)], "drive(r1:obj, a:obj, c:obj)"),
        ([at("r1", "a", 1), battery("r1", 0)], "wait(r1:obj)"),
        ([at("r1", "a", 1), battery("r1", 0)], None),
    ],
}

# held out: a drive that failed for lack of battery, to a waypoint the episode never lists
HELD_OUT = {"h1": [([at("r1", "x", 1), battery("r1", 0)], "drive(r1:obj, x:obj, y:obj)"),
                   ([at("r1", "x", 1), battery("r1", 0)], None)]}


def write(folder: Path, episodes, closed: bool) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    states, actions = [], []
    for name, steps in episodes.items():
        states.append(f"episode({name}).")
        actions.append(f"episode({name}).")
        for k, (entries, act) in enumerate(steps):
            states.append(f"state_spec({2 * k + 1}, [{', '.join(entries)}]).")
            if act is not None:
                head, args = act.split("(", 1)
                actions.append(f"action({head}, {2 * k + 2}, [{args[:-1]}]).")
    (folder / "states.pl").write_text("\n".join(states) + "\n")
    (folder / "actions.pl").write_text("\n".join(actions) + "\n")
    bk = "key(at, 2).\nkey(battery, 1).\n" + ("closed_world(at, 2).\n" if closed else "")
    (folder / "bk.pl").write_text(bk)
    return [str(folder / "states.pl"), str(folder / "actions.pl"), "--bk", str(folder / "bk.pl")]


def learn(args: list[str], out: Path):
    run = CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", "-o", str(out)])
    assert run.exit_code == 0, run.output
    return theory_api.read_theory_file(str(out))


def requires(theory, action: str) -> list[str]:
    (a,) = [x for x in theory.actions if x.name == action]
    return [theory_api.test_text(t) for t in a.requires]


def test_an_unlisted_closed_world_atom_is_false_in_what_an_action_requires(tmp_path):
    theory = learn(write(tmp_path, TRAIN, closed=True), tmp_path / "t.pl")
    drive = requires(theory, "drive")
    assert "at(param(1), param(3)) = 0" in drive  # held in e1's drives, and in e2's where c is not listed
    assert "at(param(1), param(2)) = 1" in drive
    assert not [t for t in drive if t.startswith(("present(at", "absent(at"))]  # absent is false, not a test


def test_without_the_declaration_an_unlisted_atom_is_no_value(tmp_path):
    theory = learn(write(tmp_path, TRAIN, closed=False), tmp_path / "t.pl")
    drive = requires(theory, "drive")
    assert "at(param(1), param(3)) = 0" not in drive
    assert "present(at(param(1), param(2)))" in drive


def test_a_plain_id_of_an_object_missing_from_an_episode_is_still_no_evidence(tmp_path):
    # wait(r1) in e1 sees at(r1, b) = 0; e2 has no object b, so it says nothing about at(r1, b)
    closed = requires(learn(write(tmp_path / "c", TRAIN, closed=True), tmp_path / "c.pl"), "wait")
    assert "at(r1, b) = 0" not in closed and "at(param(1), a) = 1" not in closed
    assert "at(r1, a) = 1" in closed


def test_the_conditions_read_an_unlisted_atom_as_false(tmp_path):
    theory = learn(write(tmp_path, TRAIN, closed=True), tmp_path / "t.pl")
    (drive,) = [a for a in theory.actions if a.name == "drive"]
    when = {theory_api.feature_text(f): [theory_api.test_text(t) for t in tests] for f, tests in drive.when}
    # the destination became true in e1's drives, not in e2's: a battery test separates them
    assert when["at(param(1), param(3))"] == ["battery(param(1)) >= 1"]


def test_evolt_test_reads_an_unlisted_closed_world_atom_as_false(tmp_path):
    theory_file = tmp_path / "t.pl"
    learn(write(tmp_path / "train", TRAIN, closed=True), theory_file)
    held = write(tmp_path / "held", HELD_OUT, closed=True)
    run = CliRunner().invoke(main, ["test", str(theory_file), *held, "-q", "--allow-unchecked"])
    assert run.exit_code == 0, run.output
    # the same held-out log with y listed as 0 passes too: unlisted and 0 are one thing
    listed = {"h1": [([at("r1", "x", 1), at("r1", "y", 0), battery("r1", 0)], "drive(r1:obj, x:obj, y:obj)"),
                     ([at("r1", "x", 1), at("r1", "y", 0), battery("r1", 0)], None)]}
    run = CliRunner().invoke(main, ["test", str(theory_file), *write(tmp_path / "listed", listed, closed=True), "-q", "--allow-unchecked"])
    assert run.exit_code == 0, run.output
    # a drive from where the rover already is at the destination refutes at(param(1), param(3)) = 0
    wrong = {"h1": [([at("r1", "x", 1), at("r1", "y", 1), battery("r1", 0)], "drive(r1:obj, x:obj, y:obj)"),
                    ([at("r1", "x", 1), at("r1", "y", 1), battery("r1", 0)], None)]}
    run = CliRunner().invoke(main, ["test", str(theory_file), *write(tmp_path / "wrong", wrong, closed=True), "--allow-unchecked"])
    assert run.exit_code != 0 and "at(param(1), param(3)) = 0" in run.output


# -- two object parameters that never held the same object (docs/conditions.md#what-an-action-requires)


def typed(text: str) -> str:
    """The log with r1 a rover and the waypoints waypoints (a, b, c, x, y)."""
    for w in "abcxy":
        text = text.replace(f" {w}:obj", f" {w}:waypoint").replace(f"[{w}:obj", f"[{w}:waypoint")
    return text.replace("r1:obj", "r1:rover")


def test_two_parameters_of_one_type_never_equal_get_a_distinct_test(tmp_path):
    args = write(tmp_path, TRAIN, closed=True)
    for f in (tmp_path / "states.pl", tmp_path / "actions.pl"):
        f.write_text(typed(f.read_text()))
    with open(tmp_path / "bk.pl", "a") as bk:
        bk.write("type(rover, obj).\ntype(waypoint, obj).\n")
    drive = requires(learn(args, tmp_path / "t.pl"), "drive")
    assert "param(2) \\= param(3)" in drive
    assert not [t for t in drive if t.startswith("param(1) \\=")]  # a rover is never a waypoint


def test_untyped_objects_may_be_equal_and_get_the_test(tmp_path):
    drive = requires(learn(write(tmp_path, TRAIN, closed=True), tmp_path / "t.pl"), "drive")
    assert {"param(1) \\= param(2)", "param(1) \\= param(3)", "param(2) \\= param(3)"} <= set(drive)


def test_parameters_once_bound_to_one_object_get_no_distinct_test(tmp_path):
    # a drive that stayed where it was: from = to once
    once = dict(TRAIN, e3=[([at("r1", "a", 1), battery("r1", 1)], "drive(r1:obj, a:obj, a:obj)"),
                           ([at("r1", "a", 1), battery("r1", 0)], None)])
    drive = requires(learn(write(tmp_path, once, closed=True), tmp_path / "t.pl"), "drive")
    assert "param(2) \\= param(3)" not in drive and "param(1) \\= param(2)" in drive


def test_a_subtype_and_its_supertype_may_be_equal(tmp_path):
    from evolt_cli.knowledge.types import TypeSystem, Value
    from evolt_cli.pipeline.conditions import ConditionLog, record
    from evolt_cli.pipeline.truth import distinct_params
    from evolt_cli.syntax.terms import Atom

    ts = TypeSystem.standard_core()
    for t, parent in (("place", "obj"), ("depot", "place"), ("city", "place"), ("truck", "obj")):
        ts.supertype[t] = parent
    log = ConditionLog()
    for args in (("t1", "truck", "d1", "depot", "c1", "city"), ("t1", "truck", "c1", "city", "d1", "depot"),
                 ("t2", "truck", "d2", "depot", "c2", "place")):
        params = [Value(Atom(args[i]), args[i + 1]) for i in (0, 2, 4)]
        record(log, {}, params, (), {}, None)
    texts = [t.text for t in distinct_params(log, ts)]
    assert texts == ["param(2) \\= param(3)"]  # place and place; the truck is neither
    assert [t.text for t in distinct_params(log)] == []  # without the hierarchy, a position that saw two types has none


def test_evolt_test_refutes_a_drive_to_where_it_started(tmp_path):
    theory_file = tmp_path / "t.pl"
    learn(write(tmp_path / "train", TRAIN, closed=True), theory_file)
    same = {"h1": [([at("r1", "x", 1), battery("r1", 0)], "drive(r1:obj, x:obj, x:obj)"),
                   ([at("r1", "x", 1), battery("r1", 0)], None)]}
    run = CliRunner().invoke(main, ["test", str(theory_file), *write(tmp_path / "same", same, closed=True), "--allow-unchecked"])
    assert run.exit_code != 0 and "param(2) \\= param(3)" in run.output


def test_jobs_read_the_closed_world_as_one_process_does(tmp_path):
    many = dict(TRAIN, **{f"x{k}": TRAIN["e2"] for k in range(3, 7)})
    args = write(tmp_path, many, closed=True)
    runs = [CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", *extra]) for extra in ([], ["--jobs", "2"])]
    assert runs[0].exit_code == runs[1].exit_code == 0, runs[1].output
    assert runs[0].stdout == runs[1].stdout
    assert "at(param(1), param(3)) = 0" in runs[0].stdout
