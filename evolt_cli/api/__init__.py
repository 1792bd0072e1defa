"""The public Python API: EVOLT as a library, with the CLI as one of its clients (docs/api.md).

:mod:`.calls` holds the functions (learn, read_logs, load_bk, read_theory,
test, diff, explain, check, list_bk, import_pddl, export_pddl, report),
:mod:`.results` the frozen result objects they return.  ``evolt_cli``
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
    load_bk,
    parse_facts,
    read_logs,
    read_theory,
    report,
    test,
)
from .results import (
    BKListing, CheckReport, Explanation, LearnReport, Relation, ReportPage, TestReport, TheoryDiff,
)  # fmt: skip

__all__ = [
    "BKListing", "CheckReport", "EvoltWarning", "Explanation", "LearnReport", "Relation", "ReportPage", "TestReport",
    "TheoryDiff", "check", "diff", "explain", "export_pddl", "import_pddl", "learn", "learn_options", "learn_report",
    "list_bk", "load_bk", "parse_facts", "read_logs", "read_theory", "report", "test",
]  # fmt: skip
