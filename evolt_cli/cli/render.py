"""Rich rendering of reports (diff, explain): the CLI's view of them.

The commands build plain data (styled line segments, explanation records);
this module turns them into rich renderables.  Text from data is appended as
``Text`` segments, never as markup, so brackets in candidates are shown as
they are.
"""

from __future__ import annotations

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..commands.diff import TheoryDiff, report_lines
from ..commands.explain import Explanation


def render_text(diff: TheoryDiff) -> tuple[Text, ...]:
    """The report as rich :class:`~rich.text.Text` lines.

    Built with styles, never as markup, so brackets in candidates
    (``['C' = 2]``, ``[P1:dist]``) are shown as they are.
    """
    out = []
    for line in report_lines(diff):
        text = Text()
        for segment, style in line:
            text.append(segment, style=style or None)
        out.append(text)
    return tuple(out)


def render_diff(diff: TheoryDiff, console: Console) -> None:
    """Print the coloured report into ``console`` (the only place this module prints)."""
    for text in render_text(diff):
        console.print(text, highlight=False, soft_wrap=True)


def render_explanation(story: Explanation, console: Console) -> None:
    console.print(
        f"[bold]{story.action}[/bold]({', '.join(f'P{i}:{t}' for i, t in enumerate(story.params, 1))})"
        f"  refine={story.refine}  seen={story.seen} used={story.used} skipped={story.skipped}"
    )
    for occ in story.occurrences:
        console.rule(f"t = {occ.time}  (episode {occ.episode}, {occ.where})", align="left")
        if occ.skipped:
            console.print(f"  [yellow]skipped[/yellow]: {occ.skipped}")
            continue
        if occ.changes:
            table = Table(show_header=True, box=None, padding=(0, 2))
            for col in ("feature", "before", "after"):
                table.add_column(col)
            for row in occ.changes:
                table.add_row(*row)
            console.print(table)
        for label, items in (("appeared", occ.appeared), ("disappeared", occ.disappeared)):
            if items:
                console.print(f"  {label}: {', '.join(items)}", markup=False)
        if not (occ.changes or occ.appeared or occ.disappeared):
            console.print("  no effect")
        for text in occ.proved:
            console.print(f"  [green]proved[/green]  {text}", highlight=False)
        for e in occ.eliminated:
            console.print(f"  [red]eliminated[/red]  {e.candidate}  [dim]({e.reason})[/dim]", highlight=False)
    console.rule("summary", align="left")
    if story.shown < story.seen:
        console.print(f"  showed {story.shown} of {story.seen} occurrences (--limit)")
    console.print(f"  eliminated: {story.eliminated_total} candidate(s)")
    if story.surviving:
        for text in story.surviving:
            console.print(f"  [bold green]survives[/bold green]  {text}", highlight=False)
    else:
        console.print("  no candidate survives")
