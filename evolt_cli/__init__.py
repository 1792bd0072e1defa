"""EVOLT: learn what actions mean from logged states (Müller & Thosar's method).

The public API (docs/api.md)::

    import evolt_cli as evolt
    theory = evolt.learn(["data/robot/states.pl", "data/robot/actions.pl"], bk=["bk/robot.pl"])
    print(theory.to_prolog())

Importing the package is light: the names of :data:`__all__` are loaded from
:mod:`evolt_cli.api` (and the errors from :mod:`evolt_cli.errors`) on first
use, so ``evolt --help`` or a quiet ``evolt learn`` pays only for what it
runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .errors import BKError, DataError, ErrorList, EvoltError, ParseError, Pos, UsageError

__version__ = "0.1.0"

_API = (
    "BKListing", "CheckReport", "EvoltWarning", "Explanation", "LearnReport", "ReportPage", "TestReport", "TheoryDiff",
    "check", "diff", "explain", "export_pddl", "import_pddl", "learn", "learn_options", "learn_report", "list_bk",
    "load_bk", "parse_facts", "read_logs", "read_theory", "report", "test",
)  # fmt: skip
_THEORY = ("ActionTheory", "Candidate", "Theory")

__all__ = [
    "ActionTheory", "BKError", "BKListing", "Candidate", "CheckReport", "DataError", "ErrorList", "EvoltError",
    "EvoltWarning", "Explanation", "LearnReport", "ParseError", "Pos", "ReportPage", "TestReport", "Theory",
    "TheoryDiff", "UsageError", "__version__", "check", "diff", "explain", "export_pddl", "import_pddl", "learn",
    "learn_options", "learn_report", "list_bk", "load_bk", "parse_facts", "read_logs", "read_theory", "report", "test",
]  # fmt: skip

if TYPE_CHECKING:
    from .api import (
        BKListing, CheckReport, EvoltWarning, Explanation, LearnReport, ReportPage, TestReport, TheoryDiff, check, diff,
        explain, export_pddl, import_pddl, learn, learn_options, learn_report, list_bk, load_bk, parse_facts, read_logs,
        read_theory, report, test,
    )  # fmt: skip
    from .theory import ActionTheory, Candidate, Theory


def __getattr__(name: str) -> Any:
    """The API's names, imported on first use (PEP 562)."""
    if name in _API:
        from . import api

        return getattr(api, name)
    if name in _THEORY:
        from . import theory

        return getattr(theory, name)
    raise AttributeError(f"module 'evolt_cli' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
