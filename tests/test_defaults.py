"""One table of defaults (evolt_cli/defaults.py) that the CLI's help, the API, the option objects and the docs show.

A default changed in the table changes everywhere or fails here: the help of
every command states it, the API's signatures and the tasks' option objects
use it, and docs/commands.md / docs/refinement.md state the same value.
"""

from __future__ import annotations

import inspect
import re

import pytest
from click.testing import CliRunner

import evolt_cli as evolt
from evolt_cli import defaults as D
from evolt_cli.cli import main
from evolt_cli.knowledge.engine import Engine
from evolt_cli.pipeline.settings import LearnOptions
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.tasks.tester import TheoryTestOptions
from evolt_cli.theory import Theory

from golden import ROOT


def _help(*command: str) -> str:
    result = CliRunner().invoke(main, [*command, "--help"], terminal_width=200)
    assert result.exit_code == 0, result.output
    return " ".join(result.output.split())


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def test_the_table_names_every_default():
    known = {
        "refine": D.REFINE, "min-support": D.MIN_SUPPORT, "atol": D.ATOL, "rtol": D.RTOL, "max-steps": D.MAX_STEPS,
        "conditions": D.CONDITIONS, "max-tests": D.MAX_TESTS, "lift": D.LIFT, "jobs": D.JOBS,
        "min-accuracy": D.MIN_ACCURACY, "limit": D.LIMIT, "max-errors": D.MAX_ERRORS,
    }  # fmt: skip
    assert {k: D.DEFAULTS[k] for k in known} == known  # (other options may join the table)
    constants = {name: value for name, value in vars(D).items() if name.isupper() and name != "DEFAULTS"}
    for option, value in D.DEFAULTS.items():
        assert any(v is value or v == value for v in constants.values()), f"{option}: not one of the module's names"
    assert D.REFINE in D.REFINE_MODES


@pytest.mark.parametrize("command, options", [
    (("learn",), ["refine", "min-support", "atol", "rtol", "max-steps", "max-tests", "precondition-degree", "jobs",
                  "max-errors"]),
    (("explain",), ["refine", "min-support", "atol", "rtol", "max-steps", "max-tests", "precondition-degree",
                    "limit"]),
    (("test",), ["max-steps", "min-accuracy", "limit"]),
    (("diff",), ["atol", "rtol"]),
    (("check",), ["max-errors"]),
])  # fmt: skip
def test_the_help_shows_the_table(command, options):
    text = _help(*command).split("Options:", 1)[1]
    for option in options:
        want = f"[default: {_fmt(D.DEFAULTS[option])}"
        part = text.split(f"--{option}", 1)[1][:400]
        assert want in part, f"evolt {' '.join(command)} --help: --{option} should say {want}]"


def test_the_api_and_the_option_objects_use_the_table():
    learn = inspect.signature(evolt.learn).parameters
    for name in ("refine", "min_support", "atol", "rtol", "max_steps", "conditions", "max_tests", "precondition_degree",
                 "lift", "jobs"):
        assert learn[name].default == D.DEFAULTS[name.replace("_", "-")], name
    test = inspect.signature(evolt.test).parameters
    assert (test["max_steps"].default, test["min_accuracy"].default, test["limit"].default) == (
        D.MAX_STEPS, D.MIN_ACCURACY, D.LIMIT)
    options = LearnOptions()
    assert (options.refine, options.min_support, options.atol, options.rtol, options.max_steps, options.conditions,
            options.max_tests, options.precondition_degree, options.lift) == (
        D.REFINE, D.MIN_SUPPORT, D.ATOL, D.RTOL, D.MAX_STEPS, D.CONDITIONS, D.MAX_TESTS, D.PRECONDITION_DEGREE, D.LIFT)
    assert evolt.learn_options() == options
    tester = TheoryTestOptions()
    assert (tester.max_steps, tester.min_accuracy, tester.limit) == (D.MAX_STEPS, D.MIN_ACCURACY, D.LIMIT)
    theory = Theory(())
    assert (theory.refine, theory.atol, theory.rtol, theory.min_support, theory.max_steps) == (
        D.REFINE, D.ATOL, D.RTOL, D.MIN_SUPPORT, D.MAX_STEPS)
    assert Tolerance() == Tolerance(D.ATOL, D.RTOL)
    assert inspect.signature(Engine).parameters["max_steps"].default == D.MAX_STEPS


def test_the_docs_state_the_same_defaults():
    commands = " ".join((ROOT / "docs/commands.md").read_text(encoding="utf-8").split())
    refinement = " ".join((ROOT / "docs/refinement.md").read_text(encoding="utf-8").split())
    expected = [
        (commands, rf"`--max-steps N`: resolution steps per proof \(default {D.MAX_STEPS}\)"),
        (commands, rf"`--max-tests` \(default {D.MAX_TESTS}, at least 1\)"),
        (commands, rf"`--precondition-degree D` \(1 or 2, default {D.PRECONDITION_DEGREE}\)"),
        (commands, rf"`--max-errors N` \(show the first N errors in full, default {D.MAX_ERRORS},"),
        (commands, rf"Shows the first {D.LIMIT} occurrences"),
        (commands, rf"the fraction `--min-accuracy P` \(default {_fmt(D.MIN_ACCURACY)}\) of tested occurrences"),
        (commands, r"`--lift` \(default\) / `--no-lift`" if D.LIFT else r"`--lift` / `--no-lift` \(default\)"),
        (refinement, rf"## `--refine {D.REFINE}` \(default\)"),
        (refinement, rf"\(`0 < P <= 1`, default {_fmt(D.MIN_SUPPORT)}: all of them\)"),
        (refinement, rf"\(`--atol`, `--rtol`, default `{_fmt(D.ATOL)}` each"),
    ]
    for text, pattern in expected:
        assert re.search(pattern.replace("1e-09", "1e-9"), text), pattern
    assert D.ATOL == D.RTOL  # the docs say "each"
