"""`evolt check` end to end (issue 2): every common mistake, as the user sees it.

Each mistake is one test that pins the whole report: ``file:line:col: error:
message``, the offending source line, a caret under the column, related
notes and the hint; the exit code is 2.  A file with three independent errors
reports all three; the shipped examples are clean (exit 0); a real process
shows no Python traceback unless ``--debug``.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.cli import main

from strategies import prologish_text

REPO = Path(__file__).resolve().parent.parent
ROBOT = [str(REPO / "data" / "robot" / "states.pl"), str(REPO / "data" / "robot" / "actions.pl")]
ROBOT_BK = str(REPO / "bk" / "robot.pl")
ERROR_LINE = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): error: (?P<msg>.*)$")


def run(*args: str):
    runner = CliRunner()
    return runner.invoke(main, list(args), catch_exceptions=False)


def check(tmp_path: Path, text: str | bytes, *extra: str, name: str = "log.pl"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path, run("check", str(path), *extra)


def reports(stderr: str) -> list[list[str]]:
    """The stderr split into one block of lines per error."""
    blocks: list[list[str]] = []
    for line in stderr.splitlines():
        if ": error: " in line and not line.startswith("    "):
            blocks.append([line])
        elif blocks:
            blocks[-1].append(line)
    return blocks


def assert_report(block: list[str], where: str, message: str, source: str | None, hint: str | None,
                  notes: tuple[str, ...] = ()):
    """One error report: header, source line with a caret at the column, notes, hint."""
    assert block[0] == f"{where}: error: {message}"
    rest = block[1:]
    if source is not None:
        col = int(where.rsplit(":", 1)[1])
        assert rest[0] == f"    {source}"
        assert rest[1] == "    " + " " * (col - 1) + "^"
        rest = rest[2:]
    for note in notes:
        assert rest[0].endswith(f": note: {note}"), rest
        rest = rest[1:]
    if hint is not None:
        assert rest[0] == f"hint: {hint}"
        rest = rest[1:]
    assert all(not line.startswith("hint:") for line in rest)
    assert not any("Traceback" in line for line in block)


def only_report(result, path: Path) -> list[str]:
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    blocks = reports(result.stderr)
    assert len(blocks) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert blocks[0][0].startswith(str(path))
    return blocks[0]


# -- one test per common mistake --------------------------------------------------


def test_missing_period(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, 1]])\nstate_spec(2, [[x, 2]]).\n")
    assert_report(only_report(result, path), f"{path}:1:24", "missing '.' at the end of the clause",
                  "state_spec(1, [[x, 1]])", "end every clause with '.'")


def test_unbalanced_parenthesis(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, 1]])).\n")
    assert_report(only_report(result, path), f"{path}:1:24", "unbalanced ')'", "state_spec(1, [[x, 1]])).",
                  "this bracket closes nothing that is open here")


def test_unbalanced_square_bracket(tmp_path):
    path, result = check(tmp_path, "action(go, 1, [3:dist]]).\n")
    assert_report(only_report(result, path), f"{path}:1:23",
                  "unbalanced ']': the '(' opened at line 1, column 7 is still open",
                  "action(go, 1, [3:dist]]).", "close the '(' with ')' first")


def test_missing_parenthesis_at_end_of_file(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, 1]]).\naction(go, 1, [3:dist]\n")
    assert_report(only_report(result, path), f"{path}:2:23", "missing ')' before the end of the file",
                  "action(go, 1, [3:dist]", "the '(' opened at line 2, column 7 is never closed")


def test_type_before_value(tmp_path):
    path, result = check(tmp_path, "state_spec(31, [[r_battery, num:5]]).\n")
    assert_report(only_report(result, path), f"{path}:1:29", "the type comes after the value: num:5",
                  "state_spec(31, [[r_battery, num:5]]).", "write 5:num")


def test_unknown_type(tmp_path):
    path, result = check(tmp_path, "action(move_forward, 32, [3:dsit]).\n")
    assert_report(only_report(result, path), f"{path}:1:29", "unknown type 'dsit'",
                  "action(move_forward, 32, [3:dsit]).",
                  "did you mean 'dist'? known types: angl, angle, bool, dist, num, obj, pos, truthVal")


def test_unknown_type_suggests_a_type_declared_in_the_bk(tmp_path):
    bk = tmp_path / "my.pl"
    bk.write_text("type(velocity, num).\n", encoding="utf-8")
    path, result = check(tmp_path, "state_spec(1, [[v, 3:velocty]]).\n", "--bk", str(bk))
    block = only_report(result, path)
    assert block[0] == f"{path}:1:22: error: unknown type 'velocty'"
    assert block[-1].startswith("hint: did you mean 'velocity'? known types: ")


def test_unterminated_quoted_atom(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[who, 'bob]]).\n")
    assert_report(only_report(result, path), f"{path}:1:22", "unterminated quoted atom",
                  "state_spec(1, [[who, 'bob]]).", "close it with ' on the same line")


def test_unterminated_block_comment(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, 1]]).\n/* the rest\nstate_spec(2, [[x, 2]]).\n")
    assert_report(only_report(result, path), f"{path}:2:1", "unterminated block comment", "/* the rest",
                  "close it with */")


def test_non_utf8_file(tmp_path):
    path, result = check(tmp_path, b"state_spec(1, [[who, caf\xe9]]).\n")
    block = only_report(result, path)
    assert block[0] == f"{path}:1:25: error: the file is not valid UTF-8 (byte 0xe9)"
    assert block[1].startswith("    state_spec(1, [[who, caf")
    assert block[2] == "    " + " " * 24 + "^"
    assert block[3] == "hint: save the file as UTF-8"


def test_missing_file(tmp_path):
    missing = tmp_path / "nope.pl"
    result = run("check", str(missing))
    assert result.exit_code == 2
    assert reports(result.stderr) == [[f"{missing}: error: no such file"]]


def test_directory_given_as_a_file(tmp_path):
    result = run("check", str(tmp_path))
    assert result.exit_code == 2
    assert reports(result.stderr) == [[f"{tmp_path}: error: is a directory, not a file",
                                        "hint: give the .pl files inside it"]]


def test_period_not_followed_by_whitespace(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, 1]]).state_spec(2, [[x, 2]]).\n")
    assert_report(only_report(result, path), f"{path}:1:24", "'.' must be followed by whitespace to end a clause",
                  "state_spec(1, [[x, 1]]).state_spec(2, [[x, 2]]).", "put a space or a newline after the '.'")


def test_untyped_non_literal_component(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[r_pos, [9, 14]]]).\n")
    assert_report(only_report(result, path), f"{path}:1:24", "the component [9, 14] has no type",
                  "state_spec(1, [[r_pos, [9, 14]]]).", "write it typed, for example [9, 14]:pos")


def test_duplicate_state_time_stamps(tmp_path):
    path, result = check(tmp_path, "state_spec(31, [[x, 1]]).\nstate_spec(33, [[x, 2]]).\nstate_spec(31, [[x, 3]]).\n")
    block = only_report(result, path)
    assert_report(block, f"{path}:3:1", "a second state at time 31 in episode default",
                  "state_spec(31, [[x, 3]]).",
                  "time stamps of states must be unique within an episode; mark episodes with episode(Id).",
                  notes=("the first one is here",))
    assert block[3] == f"{path}:1:1: note: the first one is here"


def test_repeated_key_in_one_snapshot(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [\n  [obj_pos, ball, [1, 2]:pos],\n  [obj_pos, ball, [3, 4]:pos]\n]).\n")
    block = only_report(result, path)
    assert_report(block, f"{path}:3:3", "a second obj_pos entry with the same key in one snapshot",
                  "  [obj_pos, ball, [3, 4]:pos]",
                  "if more components identify one obj_pos entry, declare key(obj_pos, N). in the background knowledge",
                  notes=("the first one is here",))
    assert block[3] == f"{path}:2:3: note: the first one is here"


def test_repeated_key_with_a_declared_key_has_no_key_hint(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[obj_pos, ball, [1, 2]:pos], [obj_pos, ball, [3, 4]:pos]]).\n",
                         "--bk", ROBOT_BK)
    block = only_report(result, path)
    assert block[0] == f"{path}:1:45: error: a second obj_pos entry with the same key in one snapshot"
    assert not any(line.startswith("hint:") for line in block)


def test_inconsistent_component_counts(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[w, 1:num]]).\nstate_spec(2, [[w, 1:num, 2:num]]).\n")
    block = only_report(result, path)
    assert_report(block, f"{path}:2:16", "w has 2 components here but 1 elsewhere",
                  "state_spec(2, [[w, 1:num, 2:num]]).", "every entry of a name needs the same components",
                  notes=("first seen here",))
    assert block[3] == f"{path}:1:16: note: first seen here"


def test_inconsistent_action_parameter_types(tmp_path):
    path, result = check(tmp_path, "action(go, 32, [3:dist]).\naction(go, 34, [left:obj]).\n")
    block = only_report(result, path)
    assert_report(block, f"{path}:2:1", "go takes parameters (obj) here but (dist) elsewhere",
                  "action(go, 34, [left:obj]).",
                  "an action must have the same number of parameters every time, and types with a common supertype",
                  notes=("first seen here",))
    assert block[3] == f"{path}:1:1: note: first seen here"


def test_parameter_types_are_compared_across_files(tmp_path):
    a = tmp_path / "a.pl"
    b = tmp_path / "b.pl"
    a.write_text("action(go, 1, [3:dist]).\n", encoding="utf-8")
    b.write_text("action(go, 2, [left:obj]).\n", encoding="utf-8")  # num and obj: no common supertype
    result = run("check", str(a), str(b))
    assert result.exit_code == 2
    (block,) = reports(result.stderr)
    assert block[0] == f"{b}:1:1: error: go takes parameters (obj) here but (dist) elsewhere"
    assert block[3] == f"{a}:1:1: note: first seen here"


# -- many errors at once ------------------------------------------------------------


THREE_ERRORS = """\
state_spec(31, [[r_pos, [9, 14]:pos]]).
state_spec(33, [[r_pos, [9, 15]:dst]]).
state_spec(35, [[r_pos, [9, 16]:pos]])
state_spec(31, [[r_pos, [9, 17]:pos]]).
"""


def test_three_independent_errors_are_all_reported(tmp_path):
    path, result = check(tmp_path, THREE_ERRORS)
    assert result.exit_code == 2
    blocks = reports(result.stderr)
    headers = sorted(b[0] for b in blocks)
    assert headers == sorted([
        f"{path}:2:33: error: unknown type 'dst'",
        f"{path}:3:39: error: missing '.' at the end of the clause",
        f"{path}:4:1: error: a second state at time 31 in episode default",
    ])
    for block in blocks:
        m = ERROR_LINE.match(block[0])
        line, col = int(m["line"]), int(m["col"])
        assert block[1] == "    " + THREE_ERRORS.splitlines()[line - 1]
        assert block[2] == "    " + " " * (col - 1) + "^"
    assert result.stderr.rstrip().endswith("3 errors")


def test_errors_of_bk_and_logs_are_reported_together(tmp_path):
    bk = tmp_path / "bad_bk.pl"
    bk.write_text("foo(X:nmu, Y:num) :- Y is X.\n", encoding="utf-8")
    path, result = check(tmp_path, "state_spec(1, [[x, 1:dst]]).\n", "--bk", str(bk))
    assert result.exit_code == 2
    headers = [b[0] for b in reports(result.stderr)]
    assert any(h.startswith(f"{bk}:1:7: error: unknown type 'nmu'") for h in headers)
    assert f"{path}:1:22: error: unknown type 'dst'" in headers


def test_many_syntax_errors_in_one_file(tmp_path):
    """Ten clauses without their '.': each is reported, none swallows the next."""
    text = "".join(f"state_spec({i}, [[x, {i}]])\n" for i in range(10)) + "state_spec(99, [[x, 1]]).\n"
    path, result = check(tmp_path, text)
    assert result.exit_code == 2
    headers = [b[0] for b in reports(result.stderr)]
    assert headers == [f"{path}:{i + 1}:24: error: missing '.' at the end of the clause" for i in range(10)]


# -- clean input ----------------------------------------------------------------------


@pytest.mark.parametrize("example", ["robot", "robot-noisy", "blocked"])
def test_shipped_data_is_clean(example):
    folder = REPO / "data" / example
    result = run("check", str(folder / "states.pl"), str(folder / "actions.pl"), "--bk", ROBOT_BK)
    assert result.exit_code == 0, result.output
    assert result.stdout == ""
    assert result.stderr.startswith("ok: 2 log file(s)")
    assert "error" not in result.stderr


def test_shipped_data_is_clean_with_the_standard_knowledge_alone():
    result = run("check", *ROBOT)
    assert result.exit_code == 0, result.output
    assert "ok:" in result.stderr


def test_shipped_bk_files_check_as_data_free_input(tmp_path):
    empty = tmp_path / "empty.pl"
    empty.write_text("% no facts\n", encoding="utf-8")
    result = run("check", str(empty), "--bk", ROBOT_BK, "--bk", str(REPO / "bk" / "std.pl"))
    assert result.exit_code == 0, result.output


def test_help_has_examples():
    for args in (["--help"], ["check", "--help"]):
        result = run(*args)
        assert result.exit_code == 0
        assert "Example:" in result.stdout


def test_no_files_is_bad_usage():
    result = CliRunner().invoke(main, ["check"])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


# -- robustness: never a traceback ----------------------------------------------------------


def test_100000_nested_brackets_exit_2(tmp_path):
    path, result = check(tmp_path, "state_spec(1, [[x, " + "[" * 100_000 + "]" * 100_000 + ":pos]]).\n")
    block = only_report(result, path)
    assert re.fullmatch(re.escape(str(path)) + r":1:\d+: error: term nested more than 256 levels deep", block[0])
    assert all(len(line) < 220 for line in block[1:3]), "a huge line is shown as a window around the caret"
    assert block[2].strip() == "^"
    assert "RecursionError" not in result.stderr


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                               HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(max_size=200), prologish_text.map(lambda t: t.encode("utf-8", "surrogatepass"))))
def test_arbitrary_bytes_never_crash_check(tmp_path, data):
    path = tmp_path / "fuzz.pl"
    path.write_bytes(data)
    result = CliRunner().invoke(main, ["check", str(path)], catch_exceptions=True)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code in (0, 2)
    if result.exit_code == 2:
        assert reports(result.stderr), result.stderr
        for block in reports(result.stderr):
            assert block[0].startswith(str(path))


def _evolt(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    env["COLUMNS"] = "200"
    return subprocess.run([sys.executable, "-m", "evolt_cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120, env=env)


def test_real_process_shows_no_traceback_unless_debug(tmp_path):
    path = tmp_path / "three.pl"
    path.write_text(THREE_ERRORS, encoding="utf-8")
    plain = _evolt("check", str(path), cwd=tmp_path)
    assert plain.returncode == 2
    assert plain.stdout == ""
    assert "Traceback" not in plain.stderr
    assert f"{path}:2:33: error: unknown type 'dst'" in plain.stderr
    assert "3 errors" in plain.stderr
    debug = _evolt("check", "--debug", str(path), cwd=tmp_path)
    assert debug.returncode != 0
    assert "Traceback" in debug.stderr
    assert "ErrorList" in debug.stderr


def test_real_process_on_shipped_data_from_another_directory(tmp_path):
    result = _evolt("check", *ROBOT, "--bk", ROBOT_BK, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr.startswith("ok: ")
