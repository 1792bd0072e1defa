"""``evolt report``: a theory and its test on logs, as one self-contained HTML page.

The work is the public API's :func:`evolt_cli.api.report` (the test, the
learner's fold with an observer, the predictions: :mod:`evolt_cli.tasks.report`)
and the page its ``to_html()`` (:mod:`evolt_cli.reports.html`: matplotlib
plots as inline SVG, the optional extra ``evolt[report]``).  This module checks ``-o`` before any
work, passes input paths relative to the working directory (as ``learn``
does, so the page's numbers are those of ``learn`` and ``test`` on the same
paths) and writes the page atomically: bad input exits 2 with a located
error and leaves no file, and an existing one untouched.
"""

from __future__ import annotations

import click

from .. import defaults as D
from ..errors import EvoltError
from .options import bk_options, handles_errors
from .output import check_output, read_inputs, relative, say, stderr_console, write_output


@click.command("report", short_help="Write an HTML page of a theory and its test on logs, with plots.")
@click.argument("theory", type=click.Path(dir_okay=True))
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("-o", "--output", metavar="FILE", required=True,
              help="Write the page here (atomically; '-' is stdout).")
@click.option("--action", "actions", multiple=True, metavar="NAME",
              help="Show only this action (repeatable).")
@click.option("--feature", "features", multiple=True, metavar="FEATURE",
              help="Show only this feature, as the theory prints it, e.g. r_pos or obj_pos(param(1)) (repeatable).")
@click.option("--max-points", type=click.IntRange(min=10), default=D.REPORT_MAX_POINTS, show_default=True, metavar="N",
              help="Occurrences plotted per numeric effect at most (every k-th, plus every refuted one).")
@click.option("--limit", type=click.IntRange(min=0), default=D.REPORT_LIMIT, show_default=True, metavar="N",
              help="Refutations listed per action (0: all); the counts are complete.")
@click.option("-q", "--quiet", is_flag=True, help="No notes.")
@handles_errors
def report(theory, files, bk_files, no_std, output, actions, features, max_points, limit, quiet) -> None:
    """Write one HTML page about THEORY tested on the logs FILES.

    Per action: occurrences used and seen, the theory's facts, the
    candidates with their constants, the verdict of `evolt test` on FILES
    with every refutation's file:line:col; per numeric effect a plot of the
    logged post-value against each candidate's prediction; the tests tried
    for each condition; and how the candidates evolved occurrence by
    occurrence. The page needs no network; it needs pip install 'evolt[report]'.

    \b
    Example:
      evolt report data/robot/expected.pl data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o report.html
      evolt report data/robot/expected.pl data/robot-heldout/new-states.pl data/robot-heldout/new-actions.pl --bk bk/robot.pl --action move_forward -o held-out.html
    """
    from ..api import report as make_report
    from ..reports.plots import require
    from .learning import located

    require()  # the extra is missing: say so before any work
    check_output(output, [theory, *files, *bk_files])
    inputs = read_inputs([relative(f) for f in files])
    try:
        result = make_report(relative(theory), list(inputs.files), [relative(b) for b in bk_files], std=not no_std,
                             actions=actions, features=features, max_points=max_points, limit=limit or None)
        page = result.to_html()
    except EvoltError as err:
        raise located(err, inputs) from None
    finally:
        inputs.close()
    write_output(output, page)
    if not quiet:
        err = stderr_console()
        for note in result.report.notes:
            say(err, f"note: {note}")
        if output != "-":
            say(err, f"wrote {output}: {len(result.report.actions)} actions, {len(page.encode('utf-8')) // 1024} KiB")
