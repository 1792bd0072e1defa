"""The command line: the only package that prints or chooses exit codes.

One click group (:class:`~evolt_cli.cli.options.EvoltGroup`), one small
function per command, in three modules: :mod:`.learning` (``learn``,
``check``), :mod:`.reports` (``diff``, ``explain``) and :mod:`.extras`
(``bk``, ``example``).  :mod:`.options` holds the shared options and their
validation, :mod:`.output` the consoles, error reports and output files,
:mod:`.render` the rich rendering of reports.

Every command turns :class:`~evolt_cli.errors.EvoltError` -- and click's own
usage errors -- into ``file:line:col: error: ...`` (or ``evolt: error: ...``)
on stderr with the source line, a caret and a hint, and exits 2; a Python
traceback appears only with ``--debug``.  The result goes to stdout or to
``-o FILE``; everything else goes to stderr, so piping the result stays clean.
"""

from __future__ import annotations

import click

from .. import __version__
from .extras import bk_command, example
from .learning import check, learn
from .options import EvoltGroup
from .output import EXIT_BAD, EXIT_DIFFERENT, EXIT_OK, write_atomically
from .reports import diff, explain


@click.group(cls=EvoltGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="evolt")
def main() -> None:
    """EVOLT learns what actions mean from logged states.

    It reads state snapshots and the actions issued between them, plus typed
    background knowledge, and writes per action a theory: which features the
    action changes and which background relation explains each change.

    \b
    Example:
      evolt example robot .
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt diff data/robot/expected.pl theory.pl
    """


for _command in (learn, check, diff, explain, bk_command, example):
    main.add_command(_command)

__all__ = ["EXIT_BAD", "EXIT_DIFFERENT", "EXIT_OK", "main", "write_atomically"]

# -- test --------------------------------------------------------------------


@main.command("test")
@click.argument("theory", type=click.Path(dir_okay=True))
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("--atol", type=float, default=None, help="Absolute tolerance  [default: the theory's]")
@click.option("--rtol", type=float, default=None, help="Relative tolerance  [default: the theory's]")
@click.option("--max-steps", type=int, default=100_000, show_default=True, help="Resolution steps per proof before it is abandoned.")
@click.option("--min-accuracy", type=float, default=1.0, show_default=True, help="Pass when at least this fraction of occurrences is consistent (0 <= P <= 1).")
@click.option("--limit", type=int, default=20, show_default=True, help="Failures shown per action.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="Only the verdict line (text); no notes, warnings or progress.")
@handles_errors
def test_command(theory, files, bk_files, no_std, atol, rtol, max_steps, min_accuracy, limit, fmt, quiet) -> None:
    """Check THEORY against new logs; exit 0 if it holds, 1 if refuted.

    Every occurrence of every action the theory names is checked against its
    claims (changes, adds, deletes, preserves, relations with their
    constants, when, requires). Exit 0 when the consistent fraction is at
    least --min-accuracy, 1 below it or when nothing could be tested, 2 for
    bad input.

    \b
    Example:
      evolt test theory.pl logs/*.pl --bk bk/robot.pl
      evolt test theory.pl new/states.pl new/actions.pl --bk bk/robot.pl --min-accuracy 0.95 --format json
    """
    from ..commands.tester import TesterOptions, report_to_json, check_theory
    from .test_report import render_report, report_lines

    if not 0 <= min_accuracy <= 1:
        raise UsageError(f"--min-accuracy must be in [0, 1], not {min_accuracy}")
    if max_steps < 1 or limit < 0:
        raise UsageError("--max-steps must be at least 1 and --limit at least 0")
    if (atol is not None and atol < 0) or (rtol is not None and rtol < 0):
        raise UsageError("tolerances must not be negative")
    options = TesterOptions(atol, rtol, max_steps, min_accuracy, limit)
    err = _stderr()
    kwargs = dict(bk_files=bk_files, use_std=not no_std, options=options)
    if quiet or not err.is_terminal:
        report = check_theory(theory, files, **kwargs)
    else:
        from rich.progress import Progress

        with Progress(console=err, transient=True) as bar:
            report = check_theory(theory, files, progress=_Bar(bar), **kwargs)
    if not quiet:
        for note in report.notes:
            err.print(f"note: {note}", markup=False, soft_wrap=True)
        sources = SourceCache()
        for warning in report.warnings:
            err.print(format_error(warning, sources).replace(": error: ", ": warning: ", 1), markup=False, soft_wrap=True)
        if not report.tested:
            err.print("warning: nothing tested: no occurrence of the theory's actions could be paired with states", markup=False)
    out = Console(markup=False, emoji=False, highlight=False)
    if fmt == "json":
        click.echo(report_to_json(report), nl=False)
    elif out.is_terminal:
        render_report(report, out, quiet)
    else:
        click.echo("\n".join(report_lines(report, quiet)))
    sys.exit(EXIT_OK if report.passed else EXIT_DIFFERENT)


if __name__ == "__main__":  # pragma: no cover
    main()
