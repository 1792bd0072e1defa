"""Issue 11, CLI output safety: every bad ``-o`` is exit 2 with a message, before learning
where it can be, and an existing output is kept."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest
from click.testing import CliRunner

import evolt_cli.cli.output as output
from evolt_cli.cli import main

REPO = Path(__file__).resolve().parent.parent
STATES = str(REPO / "data" / "robot" / "states.pl")
ACTIONS = str(REPO / "data" / "robot" / "actions.pl")
ROBOT_BK = str(REPO / "bk" / "robot.pl")


def learn(*args: str):
    return CliRunner().invoke(main, ["learn", STATES, ACTIONS, "--bk", ROBOT_BK, "-q", *args],
                              catch_exceptions=False)


@pytest.fixture
def no_learning(monkeypatch):
    """Fail the test if learning starts: the checks must come first."""
    import evolt_cli.tasks.learn as module

    def boom(*args, **kwargs):
        raise AssertionError("learned before checking the output")

    monkeypatch.setattr(module, "learn", boom)


def test_missing_folders_are_made_as_import_makes_them(tmp_path):
    """One rule for every command that writes files (issue 25, item 9): missing folders are made."""
    result = learn("-o", str(tmp_path / "new" / "deeper" / "t.pl"))
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "new" / "deeper" / "t.pl").read_text().startswith("% EVOLT theory")


def test_a_failed_run_makes_no_folder(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("state(0, [x = 1]).\n")
    result = CliRunner().invoke(main, ["learn", str(bad), "-o", str(tmp_path / "new" / "t.pl")])
    assert result.exit_code == 2
    assert not (tmp_path / "new").exists()


def test_missing_folder_under_a_file(tmp_path, no_learning):
    plain = tmp_path / "file.pl"
    plain.write_text("x.\n")
    result = learn("-o", str(plain / "sub" / "t.pl"))
    assert result.exit_code == 2 and f"{plain} is not a folder" in result.stderr
    assert plain.read_text() == "x.\n"


def test_path_that_is_a_folder(tmp_path, no_learning):
    result = learn("-o", str(tmp_path))
    assert result.exit_code == 2 and "is a folder" in result.stderr


def test_folder_that_is_a_file(tmp_path, no_learning):
    plain = tmp_path / "file.pl"
    plain.write_text("x.\n")
    result = learn("-o", str(plain / "t.pl"))
    assert result.exit_code == 2 and f"{plain} is not a folder" in result.stderr
    assert plain.read_text() == "x.\n"


def test_read_only_folder(tmp_path, no_learning, monkeypatch):
    folder = tmp_path / "ro"
    folder.mkdir()
    existing = folder / "t.pl"
    existing.write_text("kept\n")
    if os.geteuid() == 0:  # root writes anywhere: simulate the refusal
        def refuse(*args, **kwargs):
            raise PermissionError(errno.EACCES, "Permission denied")

        monkeypatch.setattr(output.tempfile, "mkstemp", refuse)
    else:
        folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        result = learn("-o", str(existing))
    finally:
        folder.chmod(0o755)
    assert result.exit_code == 2
    assert f"cannot write into {folder}: Permission denied" in result.stderr
    assert existing.read_text() == "kept\n"


def test_full_disk_keeps_the_existing_output(tmp_path, monkeypatch):
    existing = tmp_path / "t.pl"
    existing.write_text("kept\n")

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(output.os, "replace", full)
    result = learn("-o", str(existing))
    assert result.exit_code == 2
    assert "cannot write: the disk is full" in result.stderr
    assert existing.read_text() == "kept\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.pl"]  # no temporary file left


@pytest.mark.parametrize("which", ["states", "bk"])
def test_output_that_is_an_input(tmp_path, no_learning, which):
    states = tmp_path / "states.pl"
    states.write_bytes(Path(STATES).read_bytes())
    bk = tmp_path / "robot.pl"
    bk.write_bytes(Path(ROBOT_BK).read_bytes())
    target = states if which == "states" else bk
    before = target.read_bytes()
    # the same file by another name: a relative path and a symbolic link
    link = tmp_path / "link.pl"
    link.symlink_to(target)
    for name in (str(target), os.path.relpath(target), str(link)):
        result = CliRunner().invoke(main, ["learn", str(states), ACTIONS, "--bk", str(bk), "-o", name],
                                    catch_exceptions=False)
        assert result.exit_code == 2, name
        assert "is also an input" in result.stderr
    assert target.read_bytes() == before


def test_special_file_is_written_to_not_replaced(tmp_path):
    import threading

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    result = learn("-o", str(fifo))
    reader.join(timeout=60)
    assert result.exit_code == 0, result.stderr
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)  # still the FIFO, not a file put in its place
    assert got and got[0].startswith(b"% EVOLT theory")


def test_dev_null_stays_a_device():
    if not stat.S_ISCHR(os.stat("/dev/null").st_mode):
        pytest.skip("/dev/null is not a character device on this machine")
    result = learn("-o", "/dev/null")
    assert result.exit_code == 0, result.stderr
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_good_output_is_written(tmp_path):
    out = tmp_path / "t.pl"
    assert learn("-o", str(out)).exit_code == 0
    assert out.read_text().startswith("% EVOLT theory")


def test_a_quiet_run_to_a_file_does_not_import_rich(tmp_path):
    """rich is imported when something is printed: a quiet run without warnings starts without it."""
    import subprocess
    import sys

    out = tmp_path / "theory.pl"
    code = (
        "import sys\n"
        "from evolt_cli.cli import main\n"
        "args = ['learn', 'data/robot/states.pl', 'data/robot/actions.pl', '--bk', 'bk/robot.pl', '-o', sys.argv[1]]\n"
        "try:\n"
        "    main(args + sys.argv[2:])\n"
        "except SystemExit as done:\n"
        "    assert not done.code, done.code\n"
        "print('rich' in sys.modules, file=sys.stderr)\n"
    )
    root = Path(__file__).resolve().parent.parent
    quiet = subprocess.run([sys.executable, "-c", code, str(out), "-q"], cwd=root, capture_output=True, text=True)
    assert quiet.stderr.strip() == "False" and out.read_text().startswith("% EVOLT theory")
    loud = subprocess.run([sys.executable, "-c", code, str(out)], cwd=root, capture_output=True, text=True)
    assert "EVOLT summary" in loud.stderr and loud.stderr.strip().endswith("True")


# -- issue 25, item 6 ---------------------------------------------------------------------


def test_a_symbolic_link_is_followed_not_replaced(tmp_path):
    real = tmp_path / "theories" / "t.pl"
    real.parent.mkdir()
    real.write_text("old\n")
    link = tmp_path / "t.pl"
    link.symlink_to(real)
    result = learn("-o", str(link))
    assert result.exit_code == 0, result.stderr
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text().startswith("% EVOLT theory")


def test_stdin_redirected_from_the_output_is_refused(tmp_path):
    import subprocess
    import sys

    log = tmp_path / "log.pl"
    text = Path(STATES).read_text() + Path(ACTIONS).read_text()
    log.write_text(text)
    with open(log) as stdin:
        done = subprocess.run([sys.executable, "-m", "evolt_cli", "learn", "-", "--bk", ROBOT_BK, "-o", str(log)],
                              stdin=stdin, capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 2, done.stderr
    assert "is also standard input" in done.stderr
    assert log.read_text() == text
    with open(log) as stdin:  # another -o is fine
        done = subprocess.run([sys.executable, "-m", "evolt_cli", "learn", "-", "--bk", ROBOT_BK, "-q", "-o",
                               str(tmp_path / "t.pl")], stdin=stdin, capture_output=True, text=True, cwd=REPO)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full on this machine")
@pytest.mark.parametrize("args", [
    ["learn", STATES, ACTIONS, "--bk", ROBOT_BK, "-q"],
    ["diff", str(REPO / "data/robot/expected.pl"), str(REPO / "data/robot/expected-changed.pl")],
    ["explain", "grab", STATES, ACTIONS, "--bk", ROBOT_BK],
    ["bk", "--bk", ROBOT_BK],
])
def test_stdout_to_a_full_disk_says_stdout(args):
    import subprocess
    import sys

    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "evolt_cli", *args], stdout=full, stderr=subprocess.PIPE,
                              text=True, cwd=REPO)
    assert done.returncode == 2, done.stderr
    assert "evolt: error: stdout: cannot write: the disk is full" in done.stderr
    assert "None" not in done.stderr and "Traceback" not in done.stderr
