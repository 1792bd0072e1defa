"""The test kinds of docs/conditions.md beyond values: F = param(I), F >= G; tests under lifting.

Each case is a small log written here: an action whose effect sometimes does
not happen, for a reason one of the new kinds states exactly.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.knowledge.types import Value
from evolt_cli.pipeline.conditions import ConditionLog, conditions, record
from evolt_cli.syntax.terms import Atom, Num
import evolt_cli.theory as theory_api

from values import fid


def write_log(folder: Path, keys: dict[str, int], episodes: dict[str, list[tuple[list[str], str | None]]]) -> list[str]:
    """``episodes``: name -> [(state entries, action after it or None)], times 1, 2, 3, ..."""
    folder.mkdir(parents=True, exist_ok=True)
    states, actions = [], []
    for name, steps in episodes.items():
        states.append(f"episode({name}).")
        actions.append(f"episode({name}).")
        for k, (entries, act) in enumerate(steps):
            states.append(f"state_spec({2 * k + 1}, [{', '.join(entries)}]).")
            if act is not None:
                actions.append(f"action({act.split('(')[0]}, {2 * k + 2}, [{act.split('(', 1)[1][:-1]}]).")
    (folder / "states.pl").write_text("\n".join(states) + "\n")
    (folder / "actions.pl").write_text("\n".join(actions) + "\n")
    (folder / "bk.pl").write_text("".join(f"key({k}, {n}).\n" for k, n in keys.items()))
    return [str(folder / "states.pl"), str(folder / "actions.pl"), "--bk", str(folder / "bk.pl")]


def learned(args: list[str], out: Path):
    run = CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", "-o", str(out)])
    assert run.exit_code == 0, run.output
    return theory_api.read_theory_file(str(out))


def when_of(theory, action: str) -> dict[str, list[str]]:
    (a,) = [x for x in theory.actions if x.name == action]
    return {theory_api.feature_text(f): [theory_api.test_text(t) for t in tests] for f, tests in a.when}


def run_test(theory_file: Path, args: list[str]):
    return CliRunner().invoke(main, ["test", str(theory_file), *args, "-q"])


# -- issue 25 item 2: conditions under lifting ---------------------------------------------


def door(name: str, locked: int, opened: int) -> list[str]:
    return [f"[locked, [{name}]:obj, {locked}:bool]", f"[open, [{name}]:obj, {opened}:bool]"]


DOORS = {
    "e1": [
        (door("d1", 0, 0) + door("d2", 1, 0), "push(d1:obj)"),
        (door("d1", 0, 1) + door("d2", 1, 0), "push(d2:obj)"),
        (door("d1", 0, 1) + door("d2", 1, 0), None),
    ],
    "e2": [(door("d3", 0, 0), "push(d3:obj)"), (door("d3", 0, 1), None)],
}

HELD_OUT = {
    "h1": [
        (door("d7", 1, 0) + door("d8", 0, 0), "push(d7:obj)"),
        (door("d7", 1, 0) + door("d8", 0, 0), "push(d8:obj)"),
        (door("d7", 1, 0) + door("d8", 0, 1), None),
    ],
    "h2": [(door("d1", 1, 0), "push(d1:obj)"), (door("d1", 1, 0), None)],
}


def test_a_condition_under_lifting_names_the_parameter_not_a_renamed_id(tmp_path):
    theory = learned(write_log(tmp_path / "train", {"locked": 1, "open": 1}, DOORS), tmp_path / "t.pl")
    assert when_of(theory, "push") == {"open(param(1))": ["locked(param(1)) = 0"]}


def test_the_lifted_condition_holds_on_held_out_doors_and_the_renamed_one_does_not(tmp_path):
    keys = {"locked": 1, "open": 1}
    learned(write_log(tmp_path / "train", keys, DOORS), tmp_path / "t.pl")
    held = write_log(tmp_path / "held", keys, HELD_OUT)
    assert run_test(tmp_path / "t.pl", held).exit_code == 0
    wrong = (tmp_path / "t.pl").read_text().replace("[locked(param(1)) = 0]", "[absent(locked(d1))]")
    assert "absent(locked(d1))" in wrong
    (tmp_path / "wrong.pl").write_text(wrong)
    assert run_test(tmp_path / "wrong.pl", held).exit_code == 1  # the condition of 25.2's report is refuted


def test_a_plain_id_renamed_in_an_occurrence_is_no_evidence_there():
    """``absent(locked(d1))`` would separate; it is undefined where d1 is the parameter or does not exist."""
    locked, opened = fid("locked(param(1))"), fid("open(param(1))")
    log = ConditionLog()
    b = lambda v: Value(Num(v), "bool")  # noqa: E731
    o = lambda n: Value(Atom(n), "obj")  # noqa: E731
    rows = [
        ({locked: b(0), opened: b(0), fid("locked(d2)"): b(1)}, [o("d1")], {opened}, "e1"),
        ({locked: b(1), opened: b(0), fid("locked(d1)"): b(0)}, [o("d2")], set(), "e1"),
        ({locked: b(0), opened: b(0)}, [o("d3")], {opened}, "e2"),
    ]
    for pre, params, eff, episode in rows:
        record(log, pre, params, eff, pre, None, episode=episode, lifted=True)
    found = conditions(log, [opened])[opened]
    assert [t.text for t in found.tests] == ["locked(param(1)) = 0"]
    tried = {t.text: (t.in_positives, t.in_negatives) for t in found.tried}
    assert tried["absent(locked(d1))"] == (0, 0)  # no occurrence is evidence for it


# -- issue 24 "Why" item 5: set effects and failed steps ------------------------------------


def test_an_add_that_was_already_true_is_conditioned_on_the_feature_itself(tmp_path):
    cal = lambda i, v: [f"[calibrated, [{i}]:obj, {v}:bool]"]  # noqa: E731
    steps = [(cal("i1", 0) + cal("i2", 1), "calibrate(i1:obj)"), (cal("i1", 1) + cal("i2", 1), "calibrate(i2:obj)"),
             (cal("i1", 1) + cal("i2", 1), "calibrate(i1:obj)"), (cal("i1", 1) + cal("i2", 1), None)]
    other = [(cal("i3", 0), "calibrate(i3:obj)"), (cal("i3", 1), None)]
    theory = learned(write_log(tmp_path, {"calibrated": 1}, {"e1": steps, "e2": other}), tmp_path / "t.pl")
    assert when_of(theory, "calibrate") == {"calibrated(param(1))": ["calibrated(param(1)) = 0"]}
    (a,) = theory.actions
    assert any("became_true" in str(c.head) for f, cands in a.relations for c in cands)


def test_a_delete_that_was_already_false_is_conditioned_on_the_feature_itself(tmp_path):
    off = lambda v: [f"[off, [s1]:obj, {v}:bool]"]  # noqa: E731
    steps = [(off(1), "switch_on(s1:obj)"), (off(0), "switch_on(s1:obj)"), (off(0), "switch_off(s1:obj)"),
             (off(1), "switch_on(s1:obj)"), (off(0), None)]
    theory = learned(write_log(tmp_path, {"off": 1}, {"e1": steps}), tmp_path / "t.pl")
    assert when_of(theory, "switch_on") == {"off(param(1))": ["off(param(1)) = 1"]}


def test_a_set_to_the_value_already_there_is_conditioned_on_the_parameter(tmp_path):
    sp = lambda v, h: [f"[set_point, {v}:num]", f"[heater, {h}:num]"]  # noqa: E731
    steps = [(sp(18, 1), "set(20:num)"), (sp(20, 2), "set(20:num)"), (sp(20, 1), "set(22:num)"),
             (sp(22, 3), "set(22:num)"), (sp(22, 2), "set(18:num)"), (sp(18, 2), "set(18:num)"), (sp(18, 1), None)]
    theory = learned(write_log(tmp_path, {}, {"e1": steps}), tmp_path / "t.pl")
    assert when_of(theory, "set")["set_point"] == ["set_point \\= param(1)"]


def test_a_step_that_did_nothing_for_lack_of_fuel_is_conditioned_on_two_features(tmp_path):
    def sat(fuel, point, slew):
        return [f"[fuel, s:obj, {fuel}:num]", f"[pointing, s:obj, a:obj, {int(point == 'a')}:bool]",
                f"[pointing, s:obj, b:obj, {int(point == 'b')}:bool]",
                f"[slew_time, a:obj, b:obj, {slew[0]}:num]", f"[slew_time, b:obj, a:obj, {slew[1]}:num]"]

    # fuel 5.676 below the slew time 5.727: the turn changed nothing; fuel 5 above 4.5 (another episode): it turned
    e1 = [(sat(20, "a", (5.727, 6)), "turn(s:obj, a:obj, b:obj)"), (sat(14, "b", (5.727, 6)), "turn(s:obj, b:obj, a:obj)"),
          (sat(8, "a", (5.727, 6)), "turn(s:obj, a:obj, b:obj)"), (sat(2.273, "b", (5.727, 6)), None)]
    e2 = [(sat(5.676, "a", (5.727, 3)), "turn(s:obj, a:obj, b:obj)"), (sat(5.676, "a", (5.727, 3)), None)]
    e3 = [(sat(5, "a", (4.5, 3)), "turn(s:obj, a:obj, b:obj)"), (sat(0.5, "b", (4.5, 3)), "turn(s:obj, b:obj, a:obj)"),
          (sat(0.5, "b", (4.5, 3)), None)]
    theory = learned(write_log(tmp_path, {"fuel": 1, "pointing": 2, "slew_time": 2}, {"e1": e1, "e2": e2, "e3": e3}),
                     tmp_path / "t.pl")
    when = when_of(theory, "turn")
    assert when["fuel(param(1))"] == ["fuel(param(1)) >= slew_time(param(2), param(3))"]


def test_the_checker_evaluates_the_new_kinds(tmp_path):
    from evolt_cli.knowledge.bk import load_bk
    from evolt_cli.sld.tolerance import Tolerance
    from evolt_cli.tasks.claims import Checker, is_test
    from evolt_cli.syntax.parser import parse_text

    checker = Checker(load_bk([]), Tolerance(), 1000)
    pre = {fid("fuel(param(1))"): Value(Num(5.676), "num"), fid("slew(param(1))"): Value(Num(5.727), "num"),
           fid("set_point"): Value(Num(20), "num")}
    params = (Value(Atom("s"), "obj"), Value(Num(20.0), "num"))

    def holds(text):
        (term,) = parse_text(f"t({text}).")
        assert is_test(term.args[0]), text
        return checker.holds(term.args[0], pre, params)

    assert holds("slew(param(1)) >= fuel(param(1))") and not holds("fuel(param(1)) >= slew(param(1))")
    assert holds("fuel(param(1)) < slew(param(1))") and not holds("slew(param(1)) < fuel(param(1))")
    assert holds("set_point = param(2)") and not holds("set_point \\= param(2)")
    assert holds("missing \\= param(2)") and not holds("missing = param(2)")
    assert not holds("missing >= fuel(param(1))") and not holds("missing < fuel(param(1))")


def test_jobs_learn_the_lifted_condition_too(tmp_path):
    many = dict(DOORS, **{f"x{k}": [(door(f"d{k}", k % 2, 0), f"push(d{k}:obj)"), (door(f"d{k}", k % 2, 1 - k % 2), None)]
                          for k in range(4, 9)})
    args = write_log(tmp_path / "train", {"locked": 1, "open": 1}, many)
    runs = [CliRunner().invoke(main, ["learn", *args, "--conditions", "-q", *extra]) for extra in ([], ["--jobs", "2"])]
    assert runs[0].exit_code == runs[1].exit_code == 0
    assert runs[0].stdout == runs[1].stdout
    assert "action_when(push, open(param(1)), [locked(param(1)) = 0])." in runs[0].stdout
