"""The text report of ``evolt test``: plain text, line by line.

:func:`report_lines` builds the plain report (the one piped output, CI logs
and ``data/robot-heldout/expected-test.txt`` hold, byte for byte)::

    theory: data/blocked/theory.pl; inputs: actions.pl states.pl; bk: bk/std.pl bk/robot.pl
    action        seen  tested  consistent  changes  adds  ...  requires  skipped
    move_forward     7       7           5        2     0  ...         0        0
    unknown actions (not in the theory): beep (1)

    move_forward: 2 refuted claims in 2 of 7 occurrences, 2 shown
      relation r_pos where(travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos), ['C' = 2]): not proved
        before [7, 8]  after [10, 8]  params [1]
        predicted [9, 8] (C = 2), logged [10, 8]; C = 3 would fit
        at actions.pl:5:1 (episode default, time 6)
      ...

    move_forward: 2 unchecked claims (no tested occurrence could check them)
      preserves obj_pos(cup): the feature occurs in no tested occurrence
      ...

    move_forward: 1 narrowed candidate (refuted where another candidate holds)
      r_battery where(offset(X:num, Y:num), ['C' = -2]): refuted in 3 occurrences, first:
          before 48  after 44  params [4]
          predicted 46 (C = -2), logged 44; C = -4 would fit
          at actions.pl:7:1 (episode default, time 6)

    wait: 1 unexplained effect (the theory says nothing about it)
      obj_pos(ball): changed in 2 of 2 occurrences, first:
          before [3, 3]  after [4, 3]  params []
          at actions.pl:12:1 (episode default, time 11)

    fly: 1 of 2 pre-states outside the numeric region (the model is conservative there, not wrong)
      first: fuel(param(1)) - 4 * distance(param(2), param(3)) >= 0 does not hold (fuel(param(1)) = 30, distance(param(2), param(3)) = 10)
          params [p1, a, b]
          at actions.pl:2:1 (episode e0, time 2)

    9 tested, 7 consistent (77.8%), 0 skipped, 1 unknown; required 100%; 2 unchecked, 1 unexplained, 1 narrowed (allowed), 1 outside the region (allowed): FAIL

The table counts, per claim kind, the occurrences that refute it; each
failure line is one refuted claim (feature, candidate or tests, the reason),
its values before / after and the parameters, for a refuted candidate what
it predicted, what was logged and which constants would fit
(:func:`prediction_text`), and the place of the action fact.  Then, per
action, the claims no occurrence checked, the narrowed candidates (each with
its first counter-example), the unexplained effects (each with its first
occurrence) and the pre-states outside the numeric region (their count and
the first, with the region's tests that fail there: not refutations, so they
do not lower the accuracy).  The last line gives the verdict: the accuracy, then the
findings that decide it with it (``(allowed)`` when an option lets them
pass).  ``--quiet`` keeps only the last line.

The CLI prints the same on a terminal with the table as a rich table
(``evolt_cli.cli.render.render_report``), from :func:`header_line`,
:func:`table_rows`, :func:`unknown_lines` and :func:`failure_block`.
"""

from __future__ import annotations

from ..tasks.claims import CLAIMS
from ..tasks.tester import ActionReport, Failure, TheoryTestReport
from ..sld.constants import is_binding
from ..syntax.printer import format_number, term_to_text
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
    lines = [head, "    " + "  ".join(values)]
    if r.claim == "relation" and r.candidate is not None and r.feature is not None:
        lines.append("    " + prediction_text(r))
    return lines + [f"    at {where} (episode {f.episode}, time {f.time})"]


def _constants_text(constants) -> str:
    return ", ".join(f"{n} = {term_to_text(v) if is_binding(v) else format_number(v)}" for n, v in constants)


def prediction_text(r) -> str:
    """``predicted 21.0 (C = 0.15), logged 22.0; C = 0.2 would fit`` for a refuted candidate."""
    constants = r.candidate.constants
    shown = f" ({_constants_text(constants)})" if constants else ""
    predicted = "predicted nothing" if r.predicted is None else f"predicted {term_to_text(r.predicted)}"
    text = f"{predicted}{shown}, logged {_value(r.after)}"
    if r.fit is not None:
        text += f"; {_constants_text(r.fit)} would fit"
    elif constants:
        text += "; no constants of these names fit"
    return text


def _findings_block(a: ActionReport) -> list[str]:
    """An action's unchecked claims, narrowed candidates and unexplained effects."""
    out = []
    if a.unchecked:
        n = len(a.unchecked)
        out += ["", f"{a.name}: {n} unchecked claim{'' if n == 1 else 's'} (no tested occurrence could check {'it' if n == 1 else 'them'})"]
        out += [f"  {kind} {feature_text(f)}: {why}" for kind, f, why in a.unchecked]
    if a.narrowed:
        n = len(a.narrowed)
        out += ["", f"{a.name}: {n} narrowed candidate{'' if n == 1 else 's'} (refuted where another candidate holds)"]
        for (f, text), (count, first) in sorted(a.narrowed.items(), key=lambda e: (feature_text(e[0][0]), e[0][1])):
            out.append(f"  {feature_text(f)} {text}: refuted in {count} occurrence{'' if count == 1 else 's'}, first:")
            out += ["  " + line for line in failure_lines(first)[1:]]
    if a.unexplained:
        n = len(a.unexplained)
        out += ["", f"{a.name}: {n} unexplained effect{'' if n == 1 else 's'} (the theory says nothing about {'it' if n == 1 else 'them'})"]
        for f, (count, first) in sorted(a.unexplained.items(), key=lambda e: feature_text(e[0])):
            r = first.refutation
            why = r.reason.split(";")[0]
            out.append(f"  {feature_text(f)}: {why} in {count} of {a.tested} occurrences, first:")
            out += ["  " + line for line in failure_lines(first)[1:]]
    if a.outside and a.outside_first is not None:
        n = a.outside
        out += ["", f"{a.name}: {n} of {a.tested} pre-states outside the numeric region (the model is conservative "
                    "there, not wrong)"]
        tests = ", ".join(term_to_text(t) for t in a.outside_first.refutation.tests)
        values = ", ".join(f"{feature_text(f)} = {_value(v)}" for f, v in a.outside_first.refutation.values)
        out.append(f"  first: {tests} does not hold" + (f" ({values})" if values else ""))
        out += ["  " + line for line in failure_lines(a.outside_first)[1:]]
    return out


def _actionfailure_block(a: ActionReport) -> list[str]:
    plural = "" if a.refutations == 1 else "s"
    out = ["", f"{a.name}: {a.refutations} refuted claim{plural} in {a.tested - a.consistent} of {a.tested} occurrences, {len(a.failures)} shown"]
    for f in a.failures:
        out.extend(failure_lines(f))
    return out


def _findings_text(report: TheoryTestReport) -> str:
    """``; 2 unchecked, 1 narrowed (allowed)`` -- the findings that decide the verdict with the accuracy."""
    parts = []
    for count, what, allowed in (
        (report.unchecked, "unchecked", report.allow_unchecked),
        (report.unexplained, "unexplained", report.allow_unexplained),
        (report.narrowed, "narrowed", not report.strict),
        (report.outside, "outside the region", not report.strict),
    ):
        if count:
            parts.append(f"{count} {what}" + (" (allowed)" if allowed else ""))
    return "; " + ", ".join(parts) if parts else ""


def summary_line(report: TheoryTestReport) -> str:
    unknown = sum(n for _, n in report.unknown)
    verdict = "PASS" if report.passed else "FAIL"
    required = f"required {report.min_accuracy * 100:g}%" + _findings_text(report)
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
    """Each action's refuted claims, then each action's unchecked, narrowed and unexplained findings."""
    return [line for a in report.actions if a.refutations for line in _actionfailure_block(a)] + [
        line for a in report.actions for line in _findings_block(a)
    ]


def report_lines(report: TheoryTestReport, quiet: bool = False) -> list[str]:
    """The plain text report, line by line (``quiet``: the summary line only)."""
    if quiet:
        return [summary_line(report)]
    return [header_line(report)] + _plain_table(report) + unknown_lines(report) + failure_block(report) + ["", summary_line(report)]
