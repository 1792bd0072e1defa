"""Rich rendering of reports (diff, explain, bk): the CLI's view of them.

The commands build plain data (styled line segments, explanation records,
the loaded background knowledge); this module turns them into lines of
:class:`rich.text.Text`.  Text from data is appended as ``Text`` segments,
never parsed as markup or emoji codes, so ``['C' = 2]`` and
``states.pl:100:23`` are shown as they are.  Every line is printed with
``soft_wrap=True``: a terminal wraps long lines, a pipe receives them whole
-- no table or rule is cut to the console width, and no location is
shortened with an ellipsis.
"""

from __future__ import annotations

from typing import Iterable

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..tasks.diff import TheoryDiff
from ..reports.diff import report_lines
from ..reports.testrun import COLUMNS, failure_block, header_line, summary_line, table_rows, unknown_lines
from ..tasks.tester import TheoryTestReport
from ..tasks.explain import Explanation


def _line(*segments: tuple[str, str | None]) -> Text:
    text = Text()
    for segment, style in segments:
        text.append(segment, style=style or None)
    return text


def _print(console: Console, lines: Iterable[Text]) -> None:
    for text in lines:
        console.print(text, markup=False, emoji=False, highlight=False, soft_wrap=True)


# -- diff ----------------------------------------------------------------------------


def render_text(diff: TheoryDiff) -> tuple[Text, ...]:
    """The report as rich :class:`~rich.text.Text` lines (styles, never markup)."""
    return tuple(_line(*line) for line in report_lines(diff))


def render_diff(diff: TheoryDiff, console: Console) -> None:
    """Print the coloured report into ``console``."""
    _print(console, render_text(diff))


# -- explain -------------------------------------------------------------------------


def columns(rows: list[tuple[str, ...]], indent: str = "  ") -> list[str]:
    """Rows padded to aligned columns (no width limit, nothing cut)."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    return [indent + "  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]


def explanation_lines(story: Explanation) -> list[Text]:
    params = ", ".join(f"P{i}:{t}" for i, t in enumerate(story.params, 1))
    out = [_line((f"{story.action}({params})", "bold"),
                 (f"  refine={story.refine}  seen={story.seen} used={story.used} skipped={story.skipped}", None))]
    for occ in story.occurrences:
        out.append(_line((f"-- t = {occ.time}  (episode {occ.episode}, {occ.where})", "cyan")))
        if occ.skipped:
            out.append(_line(("  skipped", "yellow"), (f": {occ.skipped}", None)))
            continue
        if occ.changes:
            out += [_line((row, None)) for row in columns([("feature", "before", "after"), *occ.changes])]
        for label, items in (("appeared", occ.appeared), ("disappeared", occ.disappeared)):
            if items:
                out.append(_line((f"  {label}: {', '.join(items)}", None)))
        if not (occ.changes or occ.appeared or occ.disappeared):
            out.append(_line(("  no effect", None)))
        out += [_line(("  proved", "green"), (f"  {text}", None)) for text in occ.proved]
        out += [_line(("  eliminated", "red"), (f"  {e.candidate}", None), (f"  ({e.reason})", "dim"))
                for e in occ.eliminated]
    out.append(_line(("-- summary", "cyan")))
    if story.shown < story.seen:
        left = story.seen - story.shown
        out.append(_line((f"  showed {story.shown} of {story.seen} occurrences; {left} not shown "
                          f"(--limit N shows more, --limit 0 all)", "yellow")))
    out.append(_line((f"  eliminated: {story.eliminated_total} candidate(s)", None)))
    if story.surviving:
        out += [_line(("  survives", "bold green"), (f"  {text}", None)) for text in story.surviving]
    else:
        out.append(_line(("  no candidate survives", None)))
    for c in story.conditions:
        out.append(_line((f"-- when does {c.feature} have an effect?", "cyan"),
                         (f"  {c.positives} positive, {c.negatives} negative occurrences", None)))
        rows = [("test", "true in positives", "true in negatives")]
        rows += [(t.test, f"{t.in_positives}/{c.positives}", f"{t.in_negatives}/{c.negatives}") for t in c.tried]
        out += [_line((row, None)) for row in columns(rows)]
        if c.chosen is None:
            out.append(_line(("  no condition", "yellow"), (f"  {c.why}", None)))
        else:
            out.append(_line(("  condition", "bold green"), (f"  [{', '.join(c.chosen)}]", None),
                             (f"  ({c.why})", "dim")))
    r = story.region
    if r is not None:
        out.append(_line(("-- where do its numbers allow it? (the safe numeric region)", "cyan"),
                         (f"  {r.points} distinct pre-states over {len(r.coordinates)} coordinates", None)))
        if r.coordinates:
            out.append(_line(("  coordinates", None), (f"  {', '.join(r.coordinates)}", None)))
        shape = f"  affine hull of dimension {r.dimension}: {r.equalities} equalities, {r.facets} facets"
        out.append(_line(("  hull" if r.fallback is None else "  part of the hull", "bold green" if r.fallback is None
                          else "yellow"), (shape, None)))
        if r.fallback is not None:
            out.append(_line(("  inside the hull of every observed point", "yellow"), (f"  ({r.fallback})", "dim")))
        out += [_line(("  requires", None), (f"  {t}", None)) for t in r.tests]
    return out


def render_explanation(story: Explanation, console: Console) -> None:
    _print(console, explanation_lines(story))


# -- bk ------------------------------------------------------------------------------


def render_lines(lines: Iterable[tuple[tuple[str, str | None], ...]], console: Console) -> None:
    """Print plain styled lines (``(text, style)`` segments) built by a command."""
    _print(console, (_line(*segments) for segments in lines))


def render_report(report: TheoryTestReport, console: Console, quiet: bool = False) -> None:
    """Print the report to ``console``: the table as a rich Table, the rest as plain text."""
    if quiet:
        console.print(Text(summary_line(report)), soft_wrap=True)
        return
    console.print(Text(header_line(report)), soft_wrap=True)
    table = Table(title="EVOLT test", title_justify="left")
    for col in COLUMNS:
        table.add_column(col, justify="left" if col == "action" else "right")
    for row in table_rows(report):
        table.add_row(*(Text(c) for c in row))
    console.print(table)
    for line in unknown_lines(report) + failure_block(report) + [""]:
        console.print(Text(line), soft_wrap=True)
    style = "bold green" if report.passed else "bold red"
    console.print(Text(summary_line(report), style=style), soft_wrap=True)
