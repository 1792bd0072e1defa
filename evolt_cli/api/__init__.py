"""The public Python API: EVOLT as a library, with the CLI as one of its clients (docs/api.md).

:mod:`.inputs` reads what the functions accept (paths, logs and BK in
memory, theories as text; load_bk, read_logs, parse_facts, read_theory),
:mod:`.calls` holds the functions of the tasks (learn, test, diff, explain,
report, check, list_bk, import_pddl, export_pddl), :mod:`.results` the
frozen result objects they return.  ``evolt_cli``
re-exports the public names, so ``import evolt_cli as evolt`` is enough.
"""

from __future__ import annotations

from .calls import (
    EvoltWarning,
    check,
    diff,
    explain,
    export_pddl,
    import_pddl,
    learn,
    learn_options,
    learn_report,
    list_bk,
    report,
    test,
)
from .inputs import load_bk, parse_facts, read_logs, read_theory
from .results import (
    BKListing, CheckReport, Explanation, LearnReport, Relation, ReportPage, TestReport, TheoryDiff,
)  # fmt: skip

__all__ = [
    "BKListing", "CheckReport", "EvoltWarning", "Explanation", "LearnReport", "Relation", "ReportPage", "TestReport",
    "TheoryDiff", "check", "diff", "explain", "export_pddl", "import_pddl", "learn", "learn_options", "learn_report",
    "list_bk", "load_bk", "parse_facts", "read_logs", "read_theory", "report", "test",
]  # fmt: skip
