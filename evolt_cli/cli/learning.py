"""``evolt learn`` and ``evolt check``: from the files to a theory, or to a verdict.

``learn`` resolves its options (explicit ones win over ``--like THEORY``'s
recorded header, which wins over the defaults), checks the output path
before any work, reads ``-`` as standard input, passes input paths relative
to the working directory (so the theory header does not depend on where a
checkout lives), learns with a progress bar on a terminal, and then prints:
warnings always, notes and the summary table unless ``--quiet``.  With
``--strict`` a warning fails the run (exit 2, nothing written), for CI.

``check`` validates everything, reports every error (``--max-errors``), and
warns about what ``learn`` would silently ignore (see
:mod:`evolt_cli.tasks.check`); ``--strict`` makes the warnings fail it.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import click

from .. import defaults as D
from ..errors import ErrorList, EvoltError
from .options import Jobs, bk_options, condition_options, handles_errors, learn_options, lift_option
from .output import (
    EXIT_BAD,
    check_output,
    read_inputs,
    relative,
    renamed,
    report_warnings,
    say,
    stderr_console,
    write_output,
)

if TYPE_CHECKING:
    from rich.console import Console

def located(err: EvoltError, inputs) -> EvoltError:
    """The error as reported: the temporary file standing for stdin is named ``-``."""
    err.rename = inputs.rename  # type: ignore[attr-defined]
    return err


def _fail_on_warnings(count: int) -> None:
    say(stderr_console(), f"evolt: error: {count} warning{'s' if count != 1 else ''} and --strict: failing")
    sys.exit(EXIT_BAD)


# -- learn -------------------------------------------------------------------


@click.command()
@click.argument("files", nargs=-1, required=True)
@bk_options
@click.option("-o", "--output", metavar="FILE",
              help="Write the theory here (atomically; '-' is stdout; a device is written in place).")
@learn_options
@condition_options
@lift_option()
@click.option("--like", metavar="THEORY", type=click.Path(dir_okay=False),
              help="Use the options recorded in THEORY's header (refine, min-support, atol, rtol, max-steps, "
                   "conditions, lift); options given explicitly win.")
@click.option("--jobs", type=Jobs(), default=D.JOBS, show_default=True,
              help="Worker processes, or 'auto' for one per CPU (the output is identical for any value).")
@click.option("--dask", "dask", metavar="ADDRESS", envvar="EVOLT_DASK",
              help="Learn on the Dask scheduler at ADDRESS (tcp://host:port; also $EVOLT_DASK): workers read and "
                   "learn shares of the episodes; the paths must be visible to them. Needs pip install 'evolt[dask]'.")
@click.option("--format", "fmt", type=click.Choice(["prolog", "json"]), default="prolog", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="No summary, notes or progress (warnings and errors still print).")
@click.option("--strict", is_flag=True, help="Treat warnings as errors: exit 2 and write nothing (for CI).")
@handles_errors
def learn(files, bk_files, no_std, output, refine, min_support, atol, rtol, max_steps, conditions, max_tests, precondition_degree, lift,
          like, jobs, dask, fmt, quiet, strict) -> None:
    """Learn a theory for every action in the logs.

    FILES are state and action logs in any order (states and actions may share
    a file; '-' reads standard input). The theory goes to stdout, or to -o
    FILE; a failed run leaves an existing FILE untouched.

    \b
    Example:
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --refine changed --min-support 0.8 -o changed.pl
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --like theory.pl -o again.pl
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --conditions -o when.pl
    """
    from .. import api

    options = api.learn_options(like, refine=refine, min_support=min_support, atol=atol, rtol=rtol,
                                max_steps=max_steps, conditions=conditions, max_tests=max_tests,
                                precondition_degree=precondition_degree, lift=lift)
    check_output(output, list(files) + list(bk_files))
    inputs = read_inputs([relative(f) for f in files])
    console = None if quiet else stderr_console()  # quiet and no warnings: nothing printed, rich not even imported
    try:
        result = _run_with_progress(inputs, [relative(b) for b in bk_files], no_std, options, jobs, dask, console,
                                    quiet)
    except EvoltError as err:
        raise located(err, inputs) from None
    finally:
        inputs.close()
    theory = result.theory
    count = report_warnings(result.warnings, console or stderr_console(), inputs.rename) if result.warnings else 0
    if strict and count:
        _fail_on_warnings(count)
    write_output(output, theory.to_json() if fmt == "json" else theory.to_prolog())
    if not quiet:
        for note in result.notes:
            say(console, f"note: {note}")
        if result.inferred_keys:
            say(console, "note: keyed by their first component (they occur more than once in a snapshot): "
                + ", ".join(result.inferred_keys))
        print_summary(result, console)


_COLUMNS = ("action", "seen", "used", "skipped", "changes", "candidates")


def print_summary(result, console: Console) -> None:
    """The per-action summary: a rich table on a terminal, aligned plain lines
    otherwise (so a long action name is never folded or cut)."""
    rows = [(s.name, str(s.seen), str(s.used), str(s.skipped), str(s.changed), str(s.candidates))
            for s in result.summary]
    if not console.is_terminal:
        from .render import columns

        say(console, "EVOLT summary")
        for line in columns([_COLUMNS, *rows], indent=""):
            say(console, line)
        return
    from rich.table import Table

    table = Table(title="EVOLT summary", title_justify="left")
    for col in _COLUMNS:
        table.add_column(col, justify="left" if col == "action" else "right", overflow="fold")
    for row in rows:
        table.add_row(*row)
    console.print(table)


class Bar:
    """The learner's progress as a rich bar: one task per stage."""

    def __init__(self, bar) -> None:
        self.bar = bar
        self.task = None

    def stage(self, description: str, total: int | None) -> None:
        if self.task is not None:
            self.bar.remove_task(self.task)
        self.task = self.bar.add_task(description, total=total)

    def advance(self, n: int) -> None:
        if self.task is not None:
            self.bar.advance(self.task, n)


def _run_with_progress(inputs, bk_files, no_std, options, jobs, dask, console: Console | None, quiet: bool):
    """:func:`evolt_cli.api.learn_report` with a progress bar on a terminal; stdin's file is named ``-``."""
    from .. import api

    names = [inputs.rename.get(f, f) for f in inputs.files] if inputs.rename else None
    kwargs = dict(std=not no_std, options=options, jobs=jobs, dask=dask, inputs=names)
    if quiet or console is None or not console.is_terminal:
        return api.learn_report(list(inputs.files), bk_files, **kwargs)
    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        return api.learn_report(list(inputs.files), bk_files, progress=Bar(bar), **kwargs)


# -- check -------------------------------------------------------------------


@click.command(short_help="Validate logs and background knowledge: every error and warning.")
@click.argument("files", nargs=-1, required=True)
@bk_options
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True,
              help="json: the report on stdout (ok, summary, errors, warnings); errors still exit 2.")
@click.option("-q", "--quiet", is_flag=True, help="No summary line (warnings and errors still print).")
@click.option("--strict", is_flag=True, help="Treat warnings as errors: exit 2 (for CI).")
@handles_errors
def check(files, bk_files, no_std, fmt, quiet, strict) -> None:
    """Parse and validate logs and background knowledge; report every error.

    Also warns about what learn would silently ignore: calls to undefined
    helpers, typed relations that can never be candidates, untyped values
    that change the theory.

    \b
    Example:
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --strict
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --format json
    """
    from .. import api

    inputs = read_inputs(list(files))
    try:
        report = api.check(list(inputs.files), list(bk_files), std=not no_std)
    finally:
        inputs.close()
    if fmt == "json":
        write_output(None, renamed(report.to_json(), inputs.rename))
    if report.errors:
        errors = list(report.errors)
        raise located(errors[0] if len(errors) == 1 else ErrorList(errors), inputs)
    console = stderr_console()
    count = report_warnings(report.warnings, console, inputs.rename) if fmt == "text" else len(report.warnings)
    if strict and count:
        _fail_on_warnings(count)
    if not quiet and fmt == "text":
        say(console, report.summary + (f" ({count} warning{'s' if count != 1 else ''})" if count else ""))
