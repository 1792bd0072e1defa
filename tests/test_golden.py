"""Golden theories: every task folder in data/ learns exactly its expected theory."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.tasks.diff import diff_theories
from evolt_cli.theory import read_theory
from evolt_cli.sld.tolerance import Tolerance

from golden import ROOT, Golden, goldens

GOLDENS = goldens()


def learn_text(inputs: list[str], args: list[str]) -> str:
    result = CliRunner().invoke(main, ["learn", *inputs, *args, "-q"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.stdout


pytestmark = pytest.mark.usefixtures("at_root")  # conftest.py: run from the repository root


def test_there_are_tasks():
    assert {g.domain for g in GOLDENS} >= {"robot", "robot-noisy", "blocked"}


@pytest.mark.parametrize("golden", GOLDENS, ids=lambda g: g.id)
def test_learns_expected_theory(golden: Golden):
    assert learn_text(golden.inputs(), golden.args()) == golden.expected.read_text()


@pytest.mark.parametrize("golden", GOLDENS, ids=lambda g: g.id)
def test_file_order_does_not_matter(golden: Golden):
    assert learn_text(list(reversed(golden.inputs())), golden.args()) == golden.expected.read_text()


@pytest.mark.parametrize("golden", GOLDENS, ids=lambda g: g.id)
def test_golden_reads_back(golden: Golden):
    theory = read_theory(golden.expected)
    assert theory.actions, "a golden theory names at least one action"
    assert theory.refine == golden.mode


def test_noisy_log_learns_the_exact_theory():
    exact = read_theory(learn_text(Golden("robot", "intersect").inputs(), ["--bk", "bk/robot.pl", "--atol", "1e-6"]))
    noisy = read_theory(ROOT / "data/robot-noisy/expected.pl")
    assert diff_theories(exact, noisy, Tolerance(1e-6, 1e-9)).equal


def test_intersect_and_changed_differ_on_blocked_robot():
    intersect = read_theory(ROOT / "data/blocked/expected.pl")
    changed = read_theory(ROOT / "data/blocked/expected-changed.pl")
    assert not diff_theories(intersect, changed, Tolerance()).equal


@pytest.mark.skipif(shutil.which("swipl") is None, reason="SWI-Prolog is not installed")
@pytest.mark.parametrize("golden", GOLDENS, ids=lambda g: g.id)
def test_swipl_consults_golden(golden: Golden):
    proc = subprocess.run(
        ["swipl", "-q", "-g", f"consult('{golden.expected}'), halt(0)", "-t", "halt(1)"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    # no errors AND no warnings (singleton variables, discontiguous clauses, ...)
    assert proc.stderr == "", proc.stderr


def test_readme_quotes_the_real_robot_theory():
    readme = (ROOT / "README.md").read_text()
    quoted = readme.split("give, among others (`data/robot/expected.pl`):\n\n```prolog\n", 1)[1].split("```", 1)[0]
    assert quoted.strip() and quoted in (ROOT / "data/robot/expected.pl").read_text()
