"""The wheel is self-contained (issues 2 and 14): grammar, bk/ and the examples ship inside it.

Builds the wheel from the checkout (no network, no build isolation), checks
its contents, installs it into a fresh virtual environment and runs
``evolt check`` on the shipped data from a directory outside the checkout;
then, as a new user with nothing but the installed wheel would, unpacks
``evolt example robot .`` in an empty folder and runs every ``Example:`` line
of ``evolt --help`` and of each command's ``--help``, in order: each must
exit 0.

The fresh venv has no pip and no site packages of its own; lark, click and
rich come from the outer venv through a ``.pth`` line naming its
site-packages directory.  A plain path line adds the directory without
processing the ``.pth`` files inside it, so the outer venv's editable install
(which would put the checkout on ``sys.path``) stays out, and the ``evolt``
that runs is the installed wheel alone.  (``venv --system-site-packages``
would not do: it exposes the *base* interpreter's packages, not the outer
venv's.)
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def _run(cmd, **kwargs) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["COLUMNS"] = "200"
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=180, env=env, **kwargs)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    result = _run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", out, REPO], cwd=REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    (whl,) = out.glob("evolt-*.whl")
    return whl


@pytest.fixture(scope="module")
def venv(tmp_path_factory, wheel) -> Path:
    root = tmp_path_factory.mktemp("venv") / "v"
    result = _run([sys.executable, "-m", "venv", "--without-pip", root])
    assert result.returncode == 0, result.stderr
    bindir = root / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / "python"
    site = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    (site / "outer_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n", encoding="utf-8")
    result = _run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--no-index",
                   "--disable-pip-version-check", wheel])
    assert result.returncode == 0, result.stdout + result.stderr
    return root


def test_wheel_contains_grammar_and_standard_bk(wheel):
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        assert "evolt_cli/grammar/evolt.lark" in names
        assert "evolt_cli/bk/std.pl" in names
        assert "evolt_cli/cli/__init__.py" in names and "evolt_cli/syntax/parser.py" in names
        for example in ("robot", "robot-noisy", "blocked"):
            for part in ("states.pl", "actions.pl", "options.txt", "expected.pl"):
                assert f"evolt_cli/data/{example}/{part}" in names
        assert zf.read("evolt_cli/data/robot/states.pl") == (REPO / "data" / "robot" / "states.pl").read_bytes()
        assert "evolt_cli/bk/robot.pl" in names
        licence = [n for n in names if n.endswith("/LICENSE") and ".dist-info/" in n]
        assert licence and zf.read(licence[0]) == (REPO / "LICENSE").read_bytes()
        assert zf.read("evolt_cli/grammar/evolt.lark") == (REPO / "grammar" / "evolt.lark").read_bytes()
        assert zf.read("evolt_cli/bk/std.pl") == (REPO / "bk" / "std.pl").read_bytes()
        entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
        assert "evolt = evolt_cli.cli:main" in zf.read(entry_points).decode()
        metadata = zf.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
        for dep in ("lark", "click", "rich"):
            assert f"Requires-Dist: {dep}" in metadata
        assert not any(n.startswith(("tests/", "data/")) for n in names)


def test_installed_wheel_is_used_not_the_checkout(venv, tmp_path):
    python = venv / "bin" / "python"
    code = (
        "import evolt_cli, evolt_cli.resources as r; print(evolt_cli.__file__); "
        "print(r.in_package('grammar', 'evolt.lark'), r.in_package('bk', 'std.pl'))"
    )
    result = _run([python, "-c", code], cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    where, flags = result.stdout.splitlines()
    assert Path(where).resolve().is_relative_to(venv.resolve())
    assert flags == "True True"


def test_evolt_check_from_another_directory(venv, tmp_path):
    evolt = venv / "bin" / "evolt"
    data = REPO / "data" / "robot"
    result = _run([evolt, "check", data / "states.pl", data / "actions.pl", "--bk", REPO / "bk" / "robot.pl"],
                  cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stderr.startswith("ok: 2 log file(s)")
    # the standard knowledge alone, found inside the package
    result = _run([evolt, "check", data / "states.pl", data / "actions.pl"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr


def test_installed_evolt_reports_errors_without_traceback(venv, tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("state_spec(1, [[x, 3:dst]]).\n", encoding="utf-8")
    result = _run([venv / "bin" / "evolt", "check", "bad.pl"], cwd=tmp_path)
    assert result.returncode == 2
    assert "bad.pl:1:22: error: unknown type 'dst'" in result.stderr
    assert "Traceback" not in result.stderr


COMMANDS = ("learn", "check", "diff", "explain", "test", "bk", "example", "import", "export")


def help_examples(help_text: str) -> list[str]:
    """The command lines of the ``Example:`` block of a ``--help`` text."""
    lines = help_text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "Example:")
    out = []
    for line in lines[start + 1:]:
        if not line.strip().startswith("evolt "):
            break
        out.append(line.strip())
    return out


def test_help_examples_parse():
    assert help_examples("Usage: x\n\n  Example:\n    evolt a b\n    evolt c\n\nOptions:\n") == ["evolt a b", "evolt c"]


def test_every_help_example_runs_after_evolt_example(venv, tmp_path):
    import shlex

    evolt = venv / "bin" / "evolt"
    work = tmp_path / "newcomer"
    work.mkdir()
    result = _run([evolt, "example", "robot", "."], cwd=work)
    assert result.returncode == 0, result.stderr
    assert (work / "data" / "robot" / "states.pl").is_file() and (work / "bk" / "robot.pl").is_file()
    ran = []
    for command in ("", *COMMANDS):
        helped = _run([evolt, *([command] if command else []), "--help"], cwd=work)
        assert helped.returncode == 0, helped.stderr
        examples = help_examples(helped.stdout)
        assert examples, f"evolt {command} --help has no Example: block"
        for line in examples:
            words = shlex.split(line)
            assert words[0] == "evolt"
            result = _run([evolt, *words[1:]], cwd=work)
            assert result.returncode == 0, f"{line}\n{result.stdout}\n{result.stderr}"
            assert "Traceback" not in result.stderr
            ran.append(line)
    assert len(ran) >= 12
    assert (work / "theory.pl").is_file()
    # the header records paths relative to the folder, not where it lives
    assert "% inputs: data/robot/actions.pl data/robot/states.pl; bk: bk/std.pl bk/robot.pl" in (
        work / "theory.pl").read_text()


def test_sdist_carries_the_licence_and_the_user_guide(tmp_path):
    import re
    import tarfile

    result = _run([sys.executable, "-m", "build", "--sdist", "--no-isolation", "--outdir", tmp_path, REPO], cwd=REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    (sdist,) = tmp_path.glob("evolt-*.tar.gz")
    with tarfile.open(sdist) as tf:
        names = {n.split("/", 1)[1] for n in tf.getnames() if "/" in n}
        readme = tf.extractfile(next(m for m in tf.getmembers() if m.name.endswith("/README.md")
                                     and m.name.count("/") == 1)).read().decode()
    assert "LICENSE" in names and "docs/std.md" in names and "docs/DESIGN.md" in names
    for target in re.findall(r"\]\(([^)#\s:]+)(?:#[^)]*)?\)", readme):
        assert target in names, f"README links to {target}, which the sdist lacks"
