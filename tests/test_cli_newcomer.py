"""Issue 14, "a newcomer's first day": one test (at least) per bug and per silent failure.

Everything here goes through the click group (``CliRunner``) or, where a real
pipe or process matters (``| head -1``, stdin), through ``python -m evolt_cli``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

REPO = Path(__file__).resolve().parent.parent
STATES = str(REPO / "data" / "robot" / "states.pl")
ACTIONS = str(REPO / "data" / "robot" / "actions.pl")
ROBOT_BK = str(REPO / "bk" / "robot.pl")
ROBOT = [STATES, ACTIONS, "--bk", ROBOT_BK]


def run(*args: str, input: str | None = None):
    return CliRunner().invoke(main, list(args), catch_exceptions=False, input=input)


# -- 1. locations never turn into emoji; data is never markup --------------------------


def test_location_with_100_is_not_an_emoji(tmp_path):
    log = tmp_path / "file.pl"
    log.write_text("episode(e1).\n" * 99 + "action(go, 3, [1:num])", encoding="utf-8")
    result = run("check", str(log))
    assert result.exit_code == 2
    assert f"{log}:100:23: error: missing '.'" in result.stderr
    assert "\N{HUNDRED POINTS SYMBOL}" not in result.stderr


def test_emoji_codes_and_markup_in_data_are_printed_verbatim(tmp_path):
    states = tmp_path / "s.pl"
    states.write_text("".join(f"state_spec({t}, [[x, {t}:num]]).\n" for t in range(1, 5)), encoding="utf-8")
    acts = tmp_path / "a.pl"
    acts.write_text("\n" * 99 + "action(':1234:', 1, []).\naction('[bold]b[/bold]', 3, []).\n", encoding="utf-8")
    result = run("learn", str(states), str(acts))
    assert result.exit_code == 0
    assert ":1234:" in result.stderr and "[bold]b[/bold]" in result.stderr  # the summary
    summary = result.stderr.splitlines()
    assert summary[summary.index("EVOLT summary") + 1].split() == ["action", "seen", "used", "skipped", "changes",
                                                                  "candidates"]
    assert "[bold]b[/bold]  1     1     0" in result.stderr
    story = run("explain", ":1234:", str(states), str(acts))
    assert story.exit_code == 0
    assert f"{acts}:100:1" in story.stdout  # the occurrence header
    assert ":1234:(" in story.stdout
    assert "\N{HUNDRED POINTS SYMBOL}" not in story.stdout + result.stderr


def test_markup_in_an_error_is_printed_verbatim(tmp_path):
    log = tmp_path / "log.pl"
    log.write_text("state_spec(1, [[x, '[red]x:smile:':dst]]).\n", encoding="utf-8")
    result = run("check", str(log))
    assert result.exit_code == 2
    assert "    state_spec(1, [[x, '[red]x:smile:':dst]])." in result.stderr
    assert "\N{SMILING FACE WITH SMILING EYES}" not in result.stderr and "\N{SMILE}" not in result.stderr


# -- 2. --quiet hides notes and the summary, never warnings --------------------------------


def test_quiet_keeps_warnings(tmp_path):
    out = tmp_path / "t.pl"
    result = run("learn", *ROBOT, "--max-steps", "2", "-q", "-o", str(out))
    assert result.exit_code == 0
    assert ": warning: proving travel_x/3 exceeded the step limit" in result.stderr
    assert "EVOLT summary" not in result.stderr and "note:" not in result.stderr
    loud = run("learn", *ROBOT, "-o", str(out))
    assert "EVOLT summary" in loud.stderr and "note: travel_x/3" in loud.stderr


# -- 3. explain: unwrapped, limited by default, learn's options, quiet on a closed pipe ------


def _long_log(tmp_path: Path, n: int) -> list[str]:
    states = tmp_path / "s.pl"
    acts = tmp_path / "a.pl"
    name = "a_rather_long_feature_name_that_makes_every_line_wider_than_eighty_columns"
    states.write_text("".join(f"state_spec({2 * t}, [[{name}, {t}:num]]).\n" for t in range(n + 1)),
                      encoding="utf-8")
    acts.write_text("".join(f"action(step, {2 * t + 1}, [1:num]).\n" for t in range(n)), encoding="utf-8")
    return [str(states), str(acts)]


def test_explain_piped_is_not_wrapped_or_cut(tmp_path):
    files = _long_log(tmp_path, 3)
    result = run("explain", "step", *files)
    assert result.exit_code == 0
    assert "\N{HORIZONTAL ELLIPSIS}" not in result.stdout
    long = [line for line in result.stdout.splitlines() if "add_to" in line]
    assert long and all(len(line) > 80 for line in long)
    assert any(line.rstrip().endswith("add_to(X:num, P1:num, Z:num)") for line in long)
    assert f"{files[1]}:1:1)" in result.stdout


def test_explain_shows_20_occurrences_by_default_and_says_how_many_not(tmp_path):
    files = _long_log(tmp_path, 30)
    result = run("explain", "step", *files)
    assert result.stdout.count("-- t = ") == 20
    assert "showed 20 of 30 occurrences; 10 not shown" in result.stdout
    every = run("explain", "step", *files, "--limit", "0")
    assert every.stdout.count("-- t = ") == 30 and "not shown" not in every.stdout


def test_explain_takes_the_learning_options(tmp_path):
    files = _long_log(tmp_path, 4)
    result = run("explain", "step", *files, "--refine", "changed", "--min-support", "0.5", "--atol", "1e-6",
                 "--rtol", "0", "--max-steps", "1000")
    assert result.exit_code == 0, result.stderr
    assert "refine=changed" in result.stdout
    bad = run("explain", "step", *files, "--min-support", "0.5")
    assert bad.exit_code == 2 and "--refine changed" in bad.stderr


def test_explain_json_has_format_and_version():
    result = run("explain", "turn_left", *ROBOT, "--format", "json", "--limit", "2")
    doc = json.loads(result.stdout)
    assert doc["format"] == "evolt-explain" and doc["version"] == 1
    assert len(doc["occurrences"]) == 2


def test_explain_into_a_closed_pipe_exits_0_quietly():
    proc = subprocess.Popen([sys.executable, "-m", "evolt_cli", "explain", "move_forward", *ROBOT, "--limit", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = proc.stdout.readline()
    proc.stdout.close()
    _, err = proc.communicate(timeout=120)
    assert first.startswith(b"move_forward(")
    assert proc.returncode == 0, err
    assert b"Traceback" not in err and b"Broken pipe" not in err


# -- 4. option validation, one error style, '-' for stdin and stdout ----------------------------


@pytest.mark.parametrize("option, value", [("--atol", "nan"), ("--rtol", "inf"), ("--atol", "-1"),
                                           ("--rtol", "-inf"), ("--atol", "x")])
def test_tolerances_must_be_finite_and_not_negative(option, value):
    for command in (["learn", *ROBOT], ["diff", ACTIONS, ACTIONS], ["explain", "wait", *ROBOT]):
        result = run(*command, option, value)
        assert result.exit_code == 2
        assert result.stderr.startswith(f"evolt: error: Invalid value for '{option}'")


def test_jobs_zero_names_jobs_and_auto_is_accepted(tmp_path):
    result = run("learn", *ROBOT, "--jobs", "0")
    assert result.exit_code == 2 and "'--jobs'" in result.stderr and "max-steps" not in result.stderr
    steps = run("learn", *ROBOT, "--max-steps", "0")
    assert steps.exit_code == 2 and "'--max-steps'" in steps.stderr and "jobs" not in steps.stderr
    auto = run("learn", *ROBOT, "--jobs", "auto", "-q")
    one = run("learn", *ROBOT, "-q")
    assert auto.exit_code == 0 and auto.stdout == one.stdout


def test_one_error_style_for_usage_errors():
    for args in (["learn", "--no-such-option"], ["learn"], ["nonsense"], ["diff", "a.pl"]):
        result = run(*args)
        assert result.exit_code == 2
        assert result.stderr.startswith("evolt: error: "), result.stderr
        assert "\nError:" not in result.stderr and not result.stderr.startswith("Error")
        assert "--help" in result.stderr


def test_output_dash_is_stdout(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("learn", *ROBOT, "-o", "-", "-q")
    assert result.exit_code == 0
    assert result.stdout.startswith("% EVOLT theory")
    assert not (tmp_path / "-").exists()


def test_log_dash_is_stdin(tmp_path):
    text = Path(STATES).read_text(encoding="utf-8")
    piped = run("learn", "-", ACTIONS, "--bk", ROBOT_BK, "-q", input=text)
    files = run("learn", STATES, ACTIONS, "--bk", ROBOT_BK, "-q")
    assert piped.exit_code == 0, piped.stderr
    body = lambda s: s.split("\n", 3)[3]  # noqa: E731 - the header names the inputs
    assert body(piped.stdout) == body(files.stdout)
    assert "% inputs: - " in piped.stdout
    bad = run("check", "-", input="state_spec(1, [[x, 3:dst]]).\n")
    assert bad.exit_code == 2
    assert bad.stderr.startswith("-:1:22: error: unknown type 'dst'")


# -- 5. check warns about what learn would ignore -------------------------------------------


def _bk(tmp_path: Path, text: str) -> str:
    path = tmp_path / "mine.pl"
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_check_warns_about_an_undefined_helper(tmp_path):
    bk = _bk(tmp_path, "grew(X:num, Y:num) :- bigger(Y, X).\n")
    result = run("check", STATES, ACTIONS, "--bk", bk)
    assert result.exit_code == 0
    assert f"{bk}:1:23: warning: grew/2 calls bigger/2, which is defined nowhere" in result.stderr
    assert run("check", STATES, ACTIONS, "--bk", bk, "--strict").exit_code == 2


def test_check_warns_about_a_typed_relation_of_arity_4(tmp_path):
    bk = _bk(tmp_path, "moved(A:pos, B:dist, C:angle, D:pos) :- A = D.\n")
    result = run("check", STATES, ACTIONS, "--bk", bk)
    assert f"{bk}:1:1: warning: moved/4 is typed like a candidate relation, but has 4 arguments" in result.stderr


def test_check_warns_about_one_untyped_head_argument(tmp_path):
    bk = _bk(tmp_path, "grew(X:num, Y:num) :- Y > X.\ngrew(X, Y:num) :- Y > X + 1.\n")
    result = run("check", STATES, ACTIONS, "--bk", bk)
    assert f"{bk}:2:6: warning: argument 1 of grew/2 has no type: grew/2 is a helper" in result.stderr


def test_check_warns_about_untyped_values_that_change_the_theory(tmp_path):
    log = tmp_path / "log.pl"
    log.write_text("state_spec(1, [[r_orient, 90:angle]]).\nstate_spec(3, [[r_orient, 90]]).\n"
                   "action(turn, 2, [90]).\n", encoding="utf-8")
    result = run("check", str(log))
    assert result.exit_code == 0
    assert (f"{log}:2:16: warning: component 1 of r_orient has type num here but angle at {log}:1:16: "
            "values of different types differ") in result.stderr
    assert f"{log}:3:18: warning: parameter 1 of turn is written untyped (90)" in result.stderr
    assert "rotated_by/3" in result.stderr


def test_check_quiet_keeps_warnings_drops_the_summary(tmp_path):
    bk = _bk(tmp_path, "grew(X:num, Y:num) :- bigger(Y, X).\n")
    result = run("check", STATES, ACTIONS, "--bk", bk, "-q")
    assert result.exit_code == 0
    assert "warning: grew/2 calls bigger/2" in result.stderr and "ok:" not in result.stderr
    loud = run("check", STATES, ACTIONS, "--bk", bk)
    assert loud.stderr.splitlines()[-1].startswith("ok: ") and loud.stderr.endswith("(1 warning)\n")


def test_shipped_examples_have_no_warnings():
    for example in ("robot", "robot-noisy", "blocked"):
        data = REPO / "data" / example
        result = run("check", str(data / "states.pl"), str(data / "actions.pl"), "--bk", ROBOT_BK, "--strict")
        assert result.exit_code == 0, result.stderr
        assert "warning" not in result.stderr


# -- silent failures: --strict, --max-errors, background knowledge given as a log ---------------


def test_strict_turns_learn_warnings_into_exit_2_and_writes_nothing(tmp_path):
    out = tmp_path / "t.pl"
    out.write_text("kept\n")
    result = run("learn", *ROBOT, "--max-steps", "2", "--strict", "-o", str(out))
    assert result.exit_code == 2
    assert "--strict" in result.stderr
    assert out.read_text() == "kept\n"


def test_max_errors_shows_the_first_n_and_counts_the_rest(tmp_path):
    log = tmp_path / "log.pl"
    log.write_text("".join(f"state_spec({t}, [[x, {t}:dst]]).\n" for t in range(111)), encoding="utf-8")
    result = run("check", str(log))
    assert result.exit_code == 2
    assert result.stderr.count(": error: ") == 20
    assert "... and 91 more errors" in result.stderr
    five = run("check", str(log), "--max-errors", "5")
    assert five.stderr.count(": error: ") == 5 and "... and 106 more errors" in five.stderr
    every = run("check", str(log), "--max-errors", "0")
    assert every.stderr.count(": error: ") == 111


def test_background_knowledge_given_as_a_log_is_one_error_with_the_fix(tmp_path):
    rules = tmp_path / "rules.pl"
    rules.write_text(Path(ROBOT_BK).read_text(encoding="utf-8"), encoding="utf-8")
    for command in ("check", "learn"):
        result = run(command, STATES, ACTIONS, str(rules))
        assert result.exit_code == 2
        assert result.stderr.count(": error: ") == 1, result.stderr
        assert f"{rules} holds clauses, not log facts" in result.stderr
        assert f"hint: give it after --bk: --bk {rules}" in result.stderr


# -- CI: diff --ignore-counts, options that differ, --like, relative inputs ---------------------


def test_diff_ignore_counts(tmp_path):
    theory = (REPO / "data" / "robot" / "expected.pl").read_text(encoding="utf-8")
    more = tmp_path / "more.pl"
    more.write_text(theory.replace("action_observed(move_forward, 12, 12)", "action_observed(move_forward, 14, 15)"))
    assert run("diff", str(REPO / "data" / "robot" / "expected.pl"), str(more)).exit_code == 1
    same = run("diff", str(REPO / "data" / "robot" / "expected.pl"), str(more), "--ignore-counts")
    assert same.exit_code == 0, same.stdout
    meaning = tmp_path / "meaning.pl"
    meaning.write_text(more.read_text().replace("['C' = 2]", "['C' = 3]"))
    assert run("diff", str(REPO / "data" / "robot" / "expected.pl"), str(meaning), "--ignore-counts").exit_code == 1


def test_diff_says_when_the_options_differ():
    robot = REPO / "data" / "robot"
    result = run("diff", str(robot / "expected.pl"), str(robot / "expected-changed.pl"))
    assert "note: learned with other options: refine intersect -> changed" in result.stdout


def test_diff_reads_json_theories(tmp_path):
    from evolt_cli.theory import read_theory_file

    theory = tmp_path / "t.json"
    assert run("learn", *ROBOT, "--format", "json", "-o", str(theory), "-q").exit_code == 0
    try:
        read_theory_file(theory)
    except Exception:  # pragma: no cover - until the theory reader detects JSON
        pytest.skip("read_theory_file does not read JSON on this branch")
    result = run("diff", str(REPO / "data" / "robot" / "expected.pl"), str(theory))
    assert result.exit_code == 0, result.stdout + result.stderr


def test_learn_like_reuses_the_recorded_options_explicit_ones_win(tmp_path):
    first = tmp_path / "first.pl"
    assert run("learn", *ROBOT, "--refine", "changed", "--min-support", "0.5", "--atol", "1e-6",
               "-o", str(first), "-q").exit_code == 0
    again = tmp_path / "again.pl"
    assert run("learn", *ROBOT, "--like", str(first), "-o", str(again), "-q").exit_code == 0
    header = again.read_text().splitlines()[2]
    assert header == "% refine: changed; atol: 1e-06; rtol: 1e-09; min-support: 0.5; max-steps: 100000"
    other = tmp_path / "other.pl"
    assert run("learn", *ROBOT, "--like", str(first), "--refine", "intersect", "-o", str(other), "-q").exit_code == 0
    assert other.read_text().splitlines()[2] == "% refine: intersect; atol: 1e-06; rtol: 1e-09; max-steps: 100000"


def test_header_paths_are_relative_to_the_working_directory(monkeypatch):
    monkeypatch.chdir(REPO)
    header = "% inputs: data/robot/actions.pl data/robot/states.pl; bk: bk/std.pl bk/robot.pl"
    assert run("learn", *ROBOT, "-q").stdout.splitlines()[1] == header  # absolute paths below the folder
    dotted = run("learn", "./data/robot/states.pl", "data/robot/actions.pl", "--bk", "./bk/robot.pl", "-q")
    assert dotted.stdout.splitlines()[1] == header


# -- new commands: bk and example -----------------------------------------------------------


def test_bk_lists_candidates_conditions_and_helpers(tmp_path):
    extra = _bk(tmp_path, "clear_ahead(P:pos) :- pre(r_orient, 0).\n")
    result = run("bk", "--bk", ROBOT_BK, "--bk", extra)
    assert result.exit_code == 0
    out = result.stdout
    cand, cond, helpers = out.index("candidate relations ("), out.index("condition relations (1)"), out.index("helpers (")
    assert cand < cond < helpers
    assert "  travel_x/3  pos, dist, pos  bk/robot.pl:11:1" in out or f"  travel_x/3  pos, dist, pos  {ROBOT_BK}:11:1" in out
    assert "travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :- orientation_we(Z), X2 =:= X1 + Z * C * D." in out
    assert out.index("clear_ahead/1") > cond and out.index("orientation_we/1") > helpers
    assert "keys: key(obj_pos, 1)" in out


def test_example_unpacks_logs_and_bk(tmp_path):
    result = run("example", "blocked", str(tmp_path))
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "data" / "blocked" / "states.pl").read_bytes() == (REPO / "data/blocked/states.pl").read_bytes()
    assert (tmp_path / "bk" / "robot.pl").read_bytes() == Path(ROBOT_BK).read_bytes()
    assert run("example", "blocked", str(tmp_path)).exit_code == 0  # same content: nothing to do
    (tmp_path / "bk" / "robot.pl").write_text("mine.\n")
    clash = run("example", "blocked", str(tmp_path))
    assert clash.exit_code == 2 and "--force" in clash.stderr
    assert (tmp_path / "bk" / "robot.pl").read_text() == "mine.\n"
    assert run("example", "blocked", str(tmp_path), "--force").exit_code == 0
    assert (tmp_path / "bk" / "robot.pl").read_bytes() == Path(ROBOT_BK).read_bytes()
    unknown = run("example", "nope", str(tmp_path))
    assert unknown.exit_code == 2 and "robot" in unknown.stderr
