"""`evolt test` on the command line: the held-out report byte for byte, exit codes, errors, JSON."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner
from rich.console import Console

from evolt_cli.cli import main
from evolt_cli.cli.render import render_report
from evolt_cli.tasks.tester import check_theory

from golden import ROOT

THEORY = "data/robot/expected.pl"
ROBOT = ["data/robot/states.pl", "data/robot/actions.pl"]
BLOCKED = ["data/blocked/states.pl", "data/blocked/actions.pl"]
HELDOUT = ["data/robot-heldout/new-states.pl", "data/robot-heldout/new-actions.pl"]
BK = ["--bk", "bk/robot.pl"]


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def run(*args: str):
    return CliRunner().invoke(main, ["test", *args], catch_exceptions=False)


def test_heldout_report_byte_for_byte():
    result = run(THEORY, *HELDOUT, *BK)
    assert result.exit_code == 0  # two candidates narrowed (each had a sibling that held): only --strict fails
    assert result.stdout == (ROOT / "data/robot-heldout/expected-test.txt").read_text()
    assert "new-actions.pl:5:1" in result.stdout and "beep (1)" in result.stdout
    assert "predicted [9, 8] (C = 2), logged [10, 8]; C = 3 would fit" in result.stdout
    strict = run(THEORY, *HELDOUT, *BK, "--strict")
    assert strict.exit_code == 1 and strict.stdout.endswith("2 narrowed: FAIL\n")


def test_heldout_log_is_what_its_script_writes(tmp_path):
    script = ROOT / "data/robot-heldout/make_heldout.py"
    copy = tmp_path / "make_heldout.py"
    copy.write_text(script.read_text())
    subprocess.run([sys.executable, str(copy)], check=True)
    for name in ("new-states.pl", "new-actions.pl"):
        assert (tmp_path / name).read_text() == (ROOT / "data/robot-heldout" / name).read_text()


def test_min_accuracy_decides_the_exit_code():
    allow = "--allow-unchecked"  # the blocked logs have no cup or obstacle: their preserves claims are unchecked
    assert run(THEORY, *BLOCKED, *BK, "--min-accuracy", "0.7", allow).exit_code == 0
    assert run(THEORY, *BLOCKED, *BK, "--min-accuracy", "0.8", allow).exit_code == 1
    assert run(THEORY, *BLOCKED, *BK, "--min-accuracy", "0.7").exit_code == 1
    assert run(THEORY, *HELDOUT, *BK, "--min-accuracy", "1.5").exit_code == 2


@pytest.mark.parametrize("files", [ROBOT, BLOCKED], ids=["robot", "blocked"])
def test_learn_then_test_on_the_same_logs_exits_0(files, tmp_path):
    theory = tmp_path / "theory.pl"
    learned = CliRunner().invoke(main, ["learn", *files, *BK, "-q", "-o", str(theory)], catch_exceptions=False)
    assert learned.exit_code == 0
    result = run(str(theory), *files, *BK)
    if files is BLOCKED:  # r_pos and r_battery change in 5 of 7 moves: the intersection lost them
        assert result.exit_code == 1 and "move_forward: 2 unexplained effects" in result.stdout
        result = run(str(theory), *files, *BK, "--allow-unexplained")
    assert result.exit_code == 0 and "PASS" in result.stdout


def test_robot_theory_on_blocked_logs_exits_1_at_the_blocked_moves():
    result = run(THEORY, *BLOCKED, *BK)
    assert result.exit_code == 1
    lines = (ROOT / "data/blocked/actions.pl").read_text().splitlines()
    places = [line.split("at ", 1)[1].split(" ")[0] for line in result.stdout.splitlines() if line.startswith("    at ")]
    blocked = [p for p in places if lines[int(p.split(":")[1]) - 1].startswith("action(move_forward")]
    assert blocked and {p.split(":")[0] for p in places} == {"data/blocked/actions.pl"}
    assert "changes r_pos: kept its value" in result.stdout


def test_an_altered_constant_is_refuted_in_json(tmp_path):
    theory = tmp_path / "altered.pl"
    theory.write_text((ROOT / THEORY).read_text().replace("['C' = 2]", "['C' = 3]"))
    assert run(str(theory), *ROBOT, *BK, "-q").exit_code == 0  # narrowed only: allowed without --strict
    result = run(str(theory), *ROBOT, *BK, "--format", "json", "--strict")
    assert result.exit_code == 1
    doc = json.loads(result.stdout)
    assert doc["format"] == "evolt-test" and doc["version"] == 2 and doc["passed"] is False
    move = next(a for a in doc["actions"] if a["name"] == "move_forward")
    # moved_along_x still holds: travel_x with C = 3 is narrowed in every move, and --strict fails the run
    assert move["failed"]["relation"] == 0 and move["consistent"] == move["tested"] == 12
    [narrowed] = move["narrowed"]
    assert narrowed["occurrences"] == 12 and narrowed["first"]["candidate"]["relation"] == "travel_x/3"
    assert narrowed["first"]["candidate"]["constants"] == {"C": 3} and narrowed["first"]["fit"] == {"C": 2}


def test_bad_theory_files_exit_2_located(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("action_theory(x, [], relation_is([).\n")
    result = run(str(bad), *ROBOT, *BK)
    assert result.exit_code == 2 and f"{bad}:1:" in result.stderr and "Traceback" not in result.stderr
    log_as_theory = run("data/robot/actions.pl", *ROBOT, *BK)
    assert log_as_theory.exit_code == 2 and "data/robot/actions.pl:3:1" in log_as_theory.stderr
    missing = run(str(tmp_path / "nope.pl"), *ROBOT, *BK)
    assert missing.exit_code == 2 and "nope.pl" in missing.stderr


def test_a_relation_missing_from_the_bk_exits_2_named_and_located(tmp_path):
    theory = tmp_path / "t.pl"
    text = (ROOT / THEORY).read_text().replace("moved_along_x(", "moved_along_z(")
    theory.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "moved_along_z(" in l)
    column = text.splitlines()[line - 1].index("moved_along_z(") + 1
    result = run(str(theory), *ROBOT, *BK)
    assert result.exit_code == 2
    assert f"{theory}:{line}:{column}: error: relation moved_along_z/2 of action move_forward" in result.stderr
    assert "hint:" in result.stderr


def test_bad_log_exits_2():
    result = run(THEORY, "data/robot/expected.pl", *BK)
    assert result.exit_code == 2 and "looks like a theory file" in result.stderr


def test_nothing_tested_warns_and_exits_1_unless_min_accuracy_0(tmp_path):
    log = tmp_path / "other.pl"
    log.write_text("state_spec(1, [[r_pos, [0, 0]:pos]]).\naction(dance, 2, []).\nstate_spec(3, [[r_pos, [0, 0]:pos]]).\n")
    result = run(THEORY, str(log), *BK)
    assert result.exit_code == 1
    assert "warning: nothing tested" in result.stderr and result.stdout.splitlines()[-1].startswith("nothing tested")
    assert "dance (1)" in result.stdout
    assert run(THEORY, str(log), *BK, "--min-accuracy", "0").exit_code == 0


def test_quiet_prints_only_the_verdict():
    result = run(THEORY, *HELDOUT, *BK, "-q", "--strict")
    assert result.exit_code == 1 and result.stderr == ""
    assert result.stdout == "9 tested, 9 consistent (100.0%), 0 skipped, 1 unknown; required 100%; 2 narrowed: FAIL\n"


def test_limit_caps_the_failures_shown():
    result = run(THEORY, *BLOCKED, *BK, "--limit", "1")
    assert result.stdout.count("    at ") == 2  # one per refuted action
    assert "move_forward: 4 refuted claims in 2 of 7 occurrences, 1 shown" in result.stdout


def test_terminal_rendering_is_a_table_and_shows_data_literally():
    report = check_theory(THEORY, BLOCKED, ["bk/robot.pl"])
    console = Console(record=True, width=160, force_terminal=True, markup=False, emoji=False, highlight=False)
    render_report(report, console)
    text = console.export_text()
    assert "EVOLT test" in text and ("┃" in text or "│" in text)
    assert "changes r_pos: kept its value" in text and "preserves obj_pos(cup): the feature occurs in no" in text
    assert "where(rotated(A:angle, B:angle), ['C' = 90]): refuted in 2 occurrences" in text
    assert "required 100%; 4 unchecked, 1 narrowed (allowed): FAIL" in text


def test_help_has_an_example():
    result = run("--help")
    assert result.exit_code == 0 and "Example:" in result.output and "--min-accuracy" in result.output


def test_report_does_not_depend_on_file_order():
    forward = run(THEORY, *BLOCKED, *BK, "--format", "json")
    backward = run(THEORY, *reversed(BLOCKED), *BK, "--format", "json")
    assert forward.stdout == backward.stdout and forward.exit_code == backward.exit_code == 1
    assert run(THEORY, *BLOCKED, *BK).stdout == run(THEORY, *reversed(BLOCKED), *BK).stdout
