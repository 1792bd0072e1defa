"""The default of every option, written once.

The CLI's options and their ``--help`` (:mod:`evolt_cli.cli.options`), the
public API's signatures (:mod:`evolt_cli.api`), the option objects of the
tasks (:class:`~evolt_cli.pipeline.settings.LearnOptions`), the theory header
(:mod:`evolt_cli.theory.model`) and the engine read these names;
``tests/test_defaults.py`` checks that docs/commands.md states the same
values.  :data:`DEFAULTS` is the table by option name, as the CLI spells it.
"""

from __future__ import annotations

from types import MappingProxyType

REFINE_MODES = ("intersect", "changed")  # the choices of --refine (docs/refinement.md)
REFINE = "intersect"  # --refine
MIN_SUPPORT = 1.0  # --min-support, with --refine changed
ATOL = 1e-9  # --atol (docs/refinement.md#tolerance)
RTOL = 1e-9  # --rtol
MAX_STEPS = 100_000  # --max-steps: resolution steps per proof (docs/background-knowledge.md#step-limit-and-errors)
CONDITIONS = False  # --conditions (docs/conditions.md)
MAX_TESTS = 2  # --max-tests: tests per condition at most
PRECONDITION_DEGREE = 1  # the safe numeric region over the features (2: and every product of two; docs/conditions.md#the-safe-numeric-region)
LIFT = True  # --lift / --no-lift (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids)
JOBS = 1  # --jobs: worker processes
MIN_ACCURACY = 1.0  # evolt test --min-accuracy
LIMIT = 20  # evolt test: failures shown per action; evolt explain: occurrences shown
MAX_ERRORS = 20  # --max-errors: errors shown in full
REPORT_MAX_POINTS = 2000  # evolt report --max-points: occurrences plotted per numeric effect before sampling
REPORT_LIMIT = 200  # evolt report --limit: refutations listed per action

DEFAULTS = MappingProxyType({
    "refine": REFINE,
    "min-support": MIN_SUPPORT,
    "atol": ATOL,
    "rtol": RTOL,
    "max-steps": MAX_STEPS,
    "conditions": CONDITIONS,
    "max-tests": MAX_TESTS,
    "precondition-degree": PRECONDITION_DEGREE,
    "lift": LIFT,
    "jobs": JOBS,
    "min-accuracy": MIN_ACCURACY,
    "limit": LIMIT,
    "max-errors": MAX_ERRORS,
    "max-points": REPORT_MAX_POINTS,
})  # fmt: skip
