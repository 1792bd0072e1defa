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

import click

from ..errors import UsageError
from .learning import Bar
from .options import POSITIVE, TOLERANCE, bk_options, handles_errors, lift_option
from .output import EXIT_DIFFERENT, EXIT_OK, report_warnings, say, stderr_console, stdout_console, write_output


@click.command("test", short_help="Check a theory against new logs (exit 0 holds, 1 refuted).")
@click.argument("theory", type=click.Path(dir_okay=True))
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("--atol", type=TOLERANCE, default=None, help="Absolute tolerance (finite, >= 0).  [default: the theory's]")
@click.option("--rtol", type=TOLERANCE, default=None, help="Relative tolerance (finite, >= 0).  [default: the theory's]")
@click.option("--max-steps", type=POSITIVE, default=100_000, show_default=True, help="Resolution steps per proof before it is abandoned.")
@click.option("--min-accuracy", type=float, default=1.0, show_default=True, help="Pass when at least this fraction of occurrences is consistent (0 <= P <= 1).")
@click.option("--limit", type=click.IntRange(min=0), default=20, show_default=True, help="Failures shown per action (0: all).")
@lift_option("the theory's")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="Only the verdict line (text); no notes, warnings or progress.")
@handles_errors
def test_command(theory, files, bk_files, no_std, atol, rtol, max_steps, min_accuracy, limit, lift, fmt, quiet) -> None:
    """Check THEORY against new logs; exit 0 if it holds, 1 if refuted.

    Every occurrence of every action the theory names is checked against its
    claims (changes, adds, deletes, preserves, relations with their
    constants, when, requires). Exit 0 when the consistent fraction is at
    least --min-accuracy, 1 below it or when nothing could be tested, 2 for
    bad input.

    \b
    Example:
      evolt test data/robot/expected.pl data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
      evolt test data/robot/expected.pl data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --format json
    """
    from ..tasks.tester import TesterOptions, report_to_json, check_theory
    from ..reports.testrun import report_lines
    from .render import render_report

    if not 0 <= min_accuracy <= 1:
        raise UsageError(f"--min-accuracy must be in [0, 1], not {min_accuracy}")
    options = TesterOptions(atol, rtol, max_steps, min_accuracy, limit or sys.maxsize, lift)  # 0: all, as in explain
    err = stderr_console()
    kwargs = dict(bk_files=bk_files, use_std=not no_std, options=options)
    if quiet or not err.is_terminal:
        report = check_theory(theory, files, **kwargs)
    else:
        from rich.progress import Progress

        with Progress(console=err, transient=True) as bar:
            report = check_theory(theory, files, progress=Bar(bar), **kwargs)
    if not quiet:
        for note in report.notes:
            say(err, f"note: {note}")
    report_warnings(report.warnings, err)
    if not report.tested:
        say(err, "warning: nothing tested: no occurrence of the theory's actions could be paired with states")
    out = stdout_console()
    if fmt == "json":
        write_output(None, report_to_json(report))
    elif out.is_terminal:
        render_report(report, out, quiet)
    else:
        write_output(None, "\n".join(report_lines(report, quiet)) + "\n")
    sys.exit(EXIT_OK if report.passed else EXIT_DIFFERENT)
