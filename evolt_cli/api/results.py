"""The results of the public API: plain frozen dataclasses that render themselves.

Each result keeps the task's own data (the fields the CLI prints from) and
adds what a caller wants of it:

* ``to_json()``: the documented JSON form, the same bytes the CLI prints with
  ``--format json``; every document has a ``"format"`` (``evolt-test``,
  ``evolt-diff``, ``evolt-explain``, ``evolt-check``, ``evolt-bk``) and a
  ``"version"``;
* ``to_text()`` where the CLI has a plain-text form (``evolt diff``,
  ``evolt test`` when piped);
* ``_repr_html_()``: a small table, so that a result shows itself in Jupyter;
  every piece of text from the data is HTML-escaped;
* ``to_html()`` (``evolt report``): the whole self-contained page.

The JSON of a located error (:func:`error_json`) is ``{"kind", "message",
"file", "line", "column", "hint"}`` (``null`` where unknown).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from html import escape
from typing import Any, Callable, Iterable, Sequence

from typing import TYPE_CHECKING

from ..errors import EvoltError, UsageError
from ..knowledge.bk import BackgroundKnowledge
from ..theory import Theory

if TYPE_CHECKING:  # the tasks are imported where a result is rendered, so `evolt learn` loads none of the others
    from ..tasks import diff as diff_task
    from ..tasks import explain as explain_task
    from ..tasks import report as report_task
    from ..tasks import tester
    from ..tasks.learn import ActionSummary

JSON_VERSION = 1


def html_table(caption: str, header: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A small HTML table; every cell and the caption are escaped."""
    head = "".join(f"<th>{escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><caption>{escape(caption)}</caption><tr>{head}</tr>{body}</table>"


def error_json(error: EvoltError) -> dict[str, Any]:
    """A located error (or warning) as JSON data (module docs)."""
    return {
        "kind": error.kind,
        "message": error.message,
        "file": error.file,
        "line": error.line,
        "column": error.column,
        "hint": error.hint,
    }


def _dump(document: dict) -> str:
    return json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n"


@dataclass(frozen=True)
class LearnReport:
    """A learning run: the theory, the per-action summary, notes and warnings (what ``evolt learn`` prints)."""

    theory: Theory
    summary: tuple[ActionSummary, ...]
    inferred_keys: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    warnings: tuple[EvoltError, ...] = ()

    def to_json(self) -> str:
        """``{"format": "evolt-learn", "version", "summary": [...], "notes", "warnings", "inferred_keys"}``;
        the theory itself is ``self.theory.to_json()``."""
        return _dump({
            "format": "evolt-learn",
            "version": JSON_VERSION,
            "summary": [
                {"action": s.name, "seen": s.seen, "used": s.used, "skipped": s.skipped, "changes": s.changed,
                 "candidates": s.candidates, "skip_reasons": dict(s.skip_reasons)}
                for s in self.summary
            ],
            "inferred_keys": list(self.inferred_keys),
            "notes": list(self.notes),
            "warnings": [error_json(w) for w in self.warnings],
        })  # fmt: skip

    def _repr_html_(self) -> str:
        rows = [(s.name, s.seen, s.used, s.skipped, s.changed, s.candidates) for s in self.summary]
        return html_table("EVOLT summary", ("action", "seen", "used", "skipped", "changes", "candidates"), rows)


@dataclass(frozen=True)
class TestReport:
    """``evolt test``: a theory checked against logs (``report`` holds every count and failure)."""

    __test__ = False  # not a pytest test class, despite its name

    report: tester.TheoryTestReport
    page: Callable[..., ReportPage] | None = field(default=None, repr=False, compare=False)

    def to_html(self, **page_options) -> str:
        """The ``evolt report`` page of the theory and logs this report tested (options as for ``report()``)."""
        return _page_of(self.page, "test", **page_options).to_html()

    @property
    def passed(self) -> bool:
        """The verdict: accurate enough, nothing unchecked or unexplained unless allowed, no narrowing under strict."""
        return self.report.passed

    @property
    def accuracy(self) -> float | None:
        return self.report.accuracy

    @property
    def tested(self) -> int:
        return self.report.tested

    @property
    def consistent(self) -> int:
        return self.report.consistent

    def to_json(self) -> str:
        """The ``evolt test --format json`` document (docs/ci.md#testing-a-theory)."""
        from ..tasks import tester

        return tester.report_to_json(self.report)

    def to_text(self, quiet: bool = False) -> str:
        """The plain-text report ``evolt test`` prints into a pipe."""
        from ..reports.testrun import report_lines

        return "\n".join(report_lines(self.report, quiet)) + "\n"

    def _repr_html_(self) -> str:
        rows = [(a.name, a.seen, a.tested, a.consistent, a.skipped, a.refutations) for a in self.report.actions]
        verdict = "holds" if self.passed else "refuted"
        return html_table(f"EVOLT test of {self.report.theory}: {verdict}",
                          ("action", "seen", "tested", "consistent", "skipped", "refutations"), rows)


@dataclass(frozen=True)
class TheoryDiff:
    """``evolt diff``: what changed in meaning between two theories (``diff`` holds the details)."""

    diff: diff_task.TheoryDiff

    @property
    def equal(self) -> bool:
        """The two theories mean the same (within the tolerance)."""
        return self.diff.equal

    def to_json(self) -> str:
        """The ``evolt diff --format json`` document (docs/ci.md#what-counts-as-a-difference)."""
        from ..reports.diff import diff_to_json

        return diff_to_json(self.diff)

    def to_text(self) -> str:
        """The report ``evolt diff`` prints."""
        from ..reports.diff import to_text

        return to_text(self.diff)

    def _repr_html_(self) -> str:
        rows = [(name, "added") for name in self.diff.actions_added]
        rows += [(name, "removed") for name in self.diff.actions_removed]
        rows += [(a.name, "changed") for a in self.diff.actions]
        caption = f"EVOLT diff {self.diff.old} -> {self.diff.new}: " + ("equal" if self.equal else "different")
        return html_table(caption, ("action", "change"), rows)


@dataclass(frozen=True)
class Explanation:
    """``evolt explain``: occurrence by occurrence, how one action's theory came about."""

    story: explain_task.Explanation
    page: Callable[..., ReportPage] | None = field(default=None, repr=False, compare=False)

    def to_html(self, **page_options) -> str:
        """The ``evolt report`` page of this action in the theory learned from the same logs and options."""
        return _page_of(self.page, "explain", **page_options).to_html()

    def to_json(self) -> str:
        """The ``evolt explain --format json`` document: the story's fields, with ``format``/``version``."""
        from ..tasks import explain as explain_task

        document = json.loads(explain_task.explanation_to_json(self.story))
        return _dump({"format": "evolt-explain", "version": JSON_VERSION, **document})

    def _repr_html_(self) -> str:
        rows = [(o.episode, o.time, ", ".join(c[0] for c in o.changes), len(o.proved), len(o.eliminated),
                 o.skipped or "") for o in self.story.occurrences]
        caption = (f"EVOLT explain {self.story.action}: {self.story.used} used of {self.story.seen}, "
                   f"{len(self.story.surviving)} candidate(s) left")
        return html_table(caption, ("episode", "time", "changed", "proved", "eliminated", "skipped"), rows)


@dataclass(frozen=True)
class CheckReport:
    """``evolt check``: every error of the logs and BK, the warnings, and what was read."""

    errors: tuple[EvoltError, ...]
    warnings: tuple[EvoltError, ...]
    summary: str  # the "ok: ..." line ("" when there are errors)

    @property
    def ok(self) -> bool:
        """No errors (warnings allowed)."""
        return not self.errors

    def to_json(self) -> str:
        """``{"format": "evolt-check", "version", "ok", "summary", "errors": [...], "warnings": [...]}``."""
        return _dump({
            "format": "evolt-check",
            "version": JSON_VERSION,
            "ok": self.ok,
            "summary": self.summary,
            "errors": [error_json(e) for e in self.errors],
            "warnings": [error_json(w) for w in self.warnings],
        })  # fmt: skip

    def _repr_html_(self) -> str:
        rows = [(e.kind, str(e.pos or ""), e.message) for e in (*self.errors, *self.warnings)]
        return html_table("EVOLT check: " + (self.summary if self.ok else f"{len(self.errors)} error(s)"),
                          ("kind", "where", "message"), rows)


@dataclass(frozen=True)
class Relation:
    """One predicate of the BK as ``evolt bk`` lists it."""

    group: str  # "candidate" (arity 2 or 3, typed), "condition" (arity 1, typed) or "helper"
    name: str
    arity: int
    types: tuple[str, ...]  # declared head types ("?" for an untyped argument); () for helpers
    where: str  # file:line:col of the first clause
    clauses: int
    first: str  # the first clause, as text


@dataclass(frozen=True)
class BKListing:
    """``evolt bk``: the loaded background knowledge, grouped."""

    files: tuple[str, ...]
    types: tuple[str, ...]
    keys: tuple[tuple[str, int], ...]
    relations: tuple[Relation, ...]
    bk: BackgroundKnowledge  # the loaded knowledge itself, to learn with

    def group(self, name: str) -> tuple[Relation, ...]:
        return tuple(r for r in self.relations if r.group == name)

    def to_json(self) -> str:
        """``{"format": "evolt-bk", "version", "files", "types", "keys": [{"name", "arity"}], "relations": [...]}``."""
        return _dump({
            "format": "evolt-bk",
            "version": JSON_VERSION,
            "files": list(self.files),
            "types": list(self.types),
            "keys": [{"name": n, "arity": k} for n, k in self.keys],
            "relations": [
                {"group": r.group, "name": r.name, "arity": r.arity, "types": list(r.types), "where": r.where,
                 "clauses": r.clauses, "first": r.first}
                for r in self.relations
            ],
        })  # fmt: skip

    def _repr_html_(self) -> str:
        rows = [(r.group, f"{r.name}/{r.arity}", ", ".join(r.types), r.where) for r in self.relations]
        return html_table(f"EVOLT bk: {' '.join(self.files) or '(no files)'}", ("group", "relation", "types", "where"),
                          rows)


@dataclass(frozen=True)
class ReportPage:
    """``evolt report``: a theory, its test on logs and the learner's fold of them (``report`` holds it all)."""

    report: report_task.Report

    def to_html(self) -> str:
        """The page ``evolt report`` writes: self-contained HTML, the same bytes for the same inputs."""
        from ..reports.html import render

        return render(self.report)

    def to_json(self) -> str:
        """The page's JSON island: the test, learn and theory documents and what the page shows."""
        from ..reports.html import report_document

        return _dump(report_document(self.report))

    def _repr_html_(self) -> str:
        rows = [(p.name, p.test.seen, p.test.tested, p.test.consistent, p.test.refutations, len(p.numeric))
                for p in self.report.actions]
        verdict = "holds" if self.report.test.passed else "refuted"
        return html_table(f"EVOLT report of {self.report.theory_file}: {verdict}",
                          ("action", "seen", "tested", "consistent", "refutations", "numeric plots"), rows)


def _page_of(page: Callable[..., ReportPage] | None, made_by: str, **page_options) -> ReportPage:
    """The report page a result knows how to make; a located error for one built by hand."""
    if page is None:
        raise UsageError(f"this result was not made by evolt_cli.{made_by}(), so it does not know its inputs",
                         hint="call evolt_cli.report(theory, logs, bk) for the page")
    return page(**page_options)
