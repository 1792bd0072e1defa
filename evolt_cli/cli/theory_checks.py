"""``evolt test``: a committed theory checked against new logs.

The checking itself is :mod:`evolt_cli.tasks.tester`; this module reads
the options, shows progress on a terminal, prints the report (a rich table
on a terminal, plain lines when piped, JSON with ``--format json``) and turns
the verdict into the exit code: 0 when the consistent share of occurrences is
at least ``--min-accuracy``, 1 below it or when nothing could be tested, 2
for bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .. import defaults as D
from .learning import Bar
from .options import POSITIVE, TOLERANCE, bk_options, handles_errors, lift_option
from .output import EXIT_DIFFERENT, EXIT_OK, report_warnings, say, stderr_console, stdout_console, write_output


@click.command("test", short_help="Check a theory against new logs (exit 0 holds, 1 refuted).")
@click.argument("theory", type=click.Path(dir_okay=True))
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("--atol", type=TOLERANCE, default=None, help="Absolute tolerance (finite, >= 0).  [default: the theory's]")
@click.option("--rtol", type=TOLERANCE, default=None, help="Relative tolerance (finite, >= 0).  [default: the theory's]")
@click.option("--max-steps", type=POSITIVE, default=D.MAX_STEPS, show_default=True, metavar="N", help="Resolution steps per proof before it is abandoned.")
@click.option("--min-accuracy", type=float, default=D.MIN_ACCURACY, show_default=True, metavar="P", help="Pass when at least this fraction of occurrences is consistent (0 <= P <= 1).")
@click.option("--limit", type=click.IntRange(min=0), default=D.LIMIT, show_default=True, metavar="N", help="Failures shown per action (0: all).")
@lift_option("the theory's")
@click.option("--strict", is_flag=True, help="Fail when a candidate is narrowed (refuted where another candidate holds) or a pre-state is "
                   "outside its action's numeric region.")
@click.option("--allow-unchecked", is_flag=True, help="Do not fail for claims that no occurrence could check.")
@click.option("--allow-unexplained", is_flag=True, help="Do not fail for effects the theory says nothing about.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="Only the verdict line (text); no notes, warnings or progress.")
@handles_errors
def theory_test_command(theory, files, bk_files, no_std, atol, rtol, max_steps, min_accuracy, limit, lift, strict,
                        allow_unchecked, allow_unexplained, fmt, quiet) -> None:
    """Check THEORY against new logs; exit 0 if it holds, 1 if refuted.

    Every occurrence of every action the theory names is checked against its
    claims (changes, adds, deletes, preserves, relations with their
    constants, when, requires). Exit 0 when the consistent fraction is at
    least --min-accuracy, 1 below it or when nothing could be tested, 2 for
    bad input. A claim no occurrence could check (unchecked) and an effect
    the theory says nothing about (unexplained) also fail the run, unless
    allowed; a narrowed candidate, and a pre-state outside the action's
    numeric region (counted apart: not a refutation), fail it only with
    --strict.

    \b
    Example:
      evolt test data/robot/expected.pl data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
      evolt test data/robot/expected.pl data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --format json
    """
    from .. import api
    from .render import render_report

    err = stderr_console()
    kwargs = dict(std=not no_std, atol=atol, rtol=rtol, max_steps=max_steps, min_accuracy=min_accuracy,
                  limit=limit or None, lift=lift, strict=strict, allow_unchecked=allow_unchecked,
                  allow_unexplained=allow_unexplained)  # --limit 0: all, as in explain
    if quiet or not err.is_terminal:
        result = api.test(Path(theory), list(files), list(bk_files), **kwargs)
    else:
        from rich.progress import Progress

        with Progress(console=err, transient=True) as bar:
            result = api.test(Path(theory), list(files), list(bk_files), progress=Bar(bar), **kwargs)
    report = result.report
    if not quiet:
        for note in report.notes:
            say(err, f"note: {note}")
    report_warnings(report.warnings, err)
    if not report.tested:
        say(err, "warning: nothing tested: no occurrence of the theory's actions could be paired with states")
    out = stdout_console()
    if fmt == "json":
        write_output(None, result.to_json())
    elif out.is_terminal:
        render_report(report, out, quiet)
    else:
        write_output(None, result.to_text(quiet))
    sys.exit(EXIT_OK if report.passed else EXIT_DIFFERENT)
