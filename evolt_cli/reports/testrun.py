"""The text report of ``evolt test``: plain text, line by line.

:func:`report_lines` builds the plain report (the one piped output, CI logs
and ``data/robot-heldout/expected-test.txt`` hold, byte for byte)::

    theory: data/robot/expected.pl; inputs: new-actions.pl new-states.pl; bk: bk/std.pl bk/robot.pl
    action        seen  tested  consistent  changes  adds  ...  requires  skipped
    move_forward     3       3           2        0     0  ...         0        0
    unknown actions (not in the theory): beep (1)

    move_forward: 1 refuted claim in 1 of 3 occurrences, 1 shown
      relation r_pos where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2]): not proved
        before [7, 8]  after [10, 8]  params [1]
        at new-actions.pl:5:1 (episode default, time 6)

    9 tested, 8 consistent (88.9%), 0 skipped, 1 unknown; required 100%: FAIL

The table counts, per claim kind, the occurrences that refute it; each
failure line is one refuted claim (feature, candidate or tests, the reason),
its values before / after and the parameters, and the place of the action
fact.  ``--quiet`` keeps only the last line.

The CLI prints the same on a terminal with the table as a rich table
(``evolt_cli.cli.render.render_report``), from :func:`header_line`,
:func:`table_rows`, :func:`unknown_lines` and :func:`failure_block`.
"""

from __future__ import annotations

from ..tasks.claims import CLAIMS
from ..tasks.tester import ActionReport, Failure, TheoryTestReport
from ..syntax.printer import term_to_text
from ..theory import candidate_text, feature_text

COLUMNS = ("action", "seen", "tested", "consistent") + CLAIMS + ("skipped",)


def table_rows(report: TheoryTestReport) -> list[tuple[str, ...]]:
    return [
        (a.name, str(a.seen), str(a.tested), str(a.consistent), *(str(a.failed.get(k, 0)) for k in CLAIMS), str(a.skipped))
        for a in report.actions
    ]


def _plain_table(report: TheoryTestReport) -> list[str]:
    rows = [COLUMNS] + table_rows(report)
    widths = [max(len(r[i]) for r in rows) for i in range(len(COLUMNS))]
    out = []
    for r in rows:
        cells = [r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
        out.append("  ".join(cells).rstrip())
    return out


def _value(v) -> str:
    return "absent" if v is None else term_to_text(v.term)


def failure_lines(f: Failure) -> list[str]:
    """One failure: the claim, the values, the place of the action fact."""
    r = f.refutation
    subject = []
    if r.feature is not None:
        subject.append(feature_text(r.feature))
    if r.candidate is not None:
        subject.append(candidate_text(r.candidate))
    if r.tests:
        tests = ", ".join(term_to_text(t) for t in r.tests)
        subject.append(f"[{tests}]" if r.claim == "when" else tests)
    head = f"  {r.claim} {' '.join(subject)}: {r.reason}"
    values = []
    if r.feature is not None:
        values += [f"before {_value(r.before)}", f"after {_value(r.after)}"]
    values.append("params [" + ", ".join(term_to_text(p.term) for p in f.params) + "]")
    where = str(f.pos) if f.pos is not None else "unknown place"
    return [head, "    " + "  ".join(values), f"    at {where} (episode {f.episode}, time {f.time})"]


def _actionfailure_block(a: ActionReport) -> list[str]:
    plural = "" if a.refutations == 1 else "s"
    out = ["", f"{a.name}: {a.refutations} refuted claim{plural} in {a.tested - a.consistent} of {a.tested} occurrences, {len(a.failures)} shown"]
    for f in a.failures:
        out.extend(failure_lines(f))
    return out


def summary_line(report: TheoryTestReport) -> str:
    unknown = sum(n for _, n in report.unknown)
    verdict = "PASS" if report.passed else "FAIL"
    required = f"required {report.min_accuracy * 100:g}%"
    if not report.tested:
        return f"nothing tested: 0 occurrences of the theory's actions could be paired ({report.skipped} skipped, {unknown} unknown); {required}: {verdict}"
    share = f"{report.accuracy * 100:.1f}%"  # type: ignore[operator]
    return (
        f"{report.tested} tested, {report.consistent} consistent ({share}), "
        f"{report.skipped} skipped, {unknown} unknown; {required}: {verdict}"
    )


def header_line(report: TheoryTestReport) -> str:
    return f"theory: {report.theory}; inputs: {' '.join(report.inputs)}; bk: {' '.join(report.bk)}"


def unknown_lines(report: TheoryTestReport) -> list[str]:
    if not report.unknown:
        return []
    return ["unknown actions (not in the theory): " + ", ".join(f"{n} ({c})" for n, c in report.unknown)]


def failure_block(report: TheoryTestReport) -> list[str]:
    return [line for a in report.actions if a.refutations for line in _actionfailure_block(a)]


def report_lines(report: TheoryTestReport, quiet: bool = False) -> list[str]:
    """The plain text report, line by line (``quiet``: the summary line only)."""
    if quiet:
        return [summary_line(report)]
    return [header_line(report)] + _plain_table(report) + unknown_lines(report) + failure_block(report) + ["", summary_line(report)]
