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

import dataclasses
import sys
from typing import TYPE_CHECKING

import click

from ..errors import ErrorList, EvoltError, UsageError, flatten
from .options import Jobs, bk_options, condition_options, handles_errors, learn_options, lift_option
from .output import (
    EXIT_BAD,
    check_output,
    read_inputs,
    relative,
    report_warnings,
    say,
    stderr_console,
    write_output,
)

if TYPE_CHECKING:
    from rich.console import Console

DEFAULTS = dict(refine="intersect", min_support=1.0, atol=1e-9, rtol=1e-9, max_steps=100_000, conditions=False,
                max_tests=2, lift=True)


def resolve_options(like: str | None, **given):
    """LearnOptions from explicit options, then ``--like``'s header, then defaults."""
    from ..tasks.learn import LearnOptions
    from ..theory import read_theory_file

    base = dict(DEFAULTS)
    if like:
        theory = read_theory_file(like)
        base.update(refine=theory.refine, min_support=theory.min_support, atol=theory.atol, rtol=theory.rtol)
        steps = getattr(theory, "max_steps", None)
        if steps:
            base["max_steps"] = steps
        if theory.max_tests is not None:
            base.update(conditions=True, max_tests=theory.max_tests)
        base["lift"] = theory.lift
    if given.get("max_tests") is not None and given.get("conditions") is None:
        given["conditions"] = True  # --max-tests says --conditions
    if given.get("refine") == "intersect" and given.get("min_support") is None:
        base["min_support"] = 1.0
    values = {k: (v if v is not None else base[k]) for k, v in given.items()}
    if not 0 < values["min_support"] <= 1:
        raise UsageError(f"--min-support must be in (0, 1], not {values['min_support']}")
    if values["min_support"] < 1 and values["refine"] != "changed":
        raise UsageError("--min-support below 1 needs --refine changed",
                         hint="add --refine changed, or leave --min-support out")
    return LearnOptions(**values)


def located(err: EvoltError, inputs) -> EvoltError:
    """The error as reported: a log file that is really BK becomes one error with the
    fix, and the temporary file standing for stdin is named ``-``."""
    from ..tasks.check import bk_given_as_log

    errors = bk_given_as_log(flatten(err), inputs.files)
    out = errors[0] if len(errors) == 1 else ErrorList(errors)
    out.rename = inputs.rename  # type: ignore[attr-defined]
    return out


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
@click.option("--jobs", type=Jobs(), default=1, show_default=True,
              help="Worker processes, or 'auto' for one per CPU (the output is identical for any value).")
@click.option("--dask", "dask", metavar="ADDRESS", envvar="EVOLT_DASK",
              help="Learn on the Dask scheduler at ADDRESS (tcp://host:port; also $EVOLT_DASK): workers read and "
                   "learn shares of the episodes; the paths must be visible to them. Needs pip install 'evolt[dask]'.")
@click.option("--format", "fmt", type=click.Choice(["prolog", "json"]), default="prolog", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="No summary, notes or progress (warnings and errors still print).")
@click.option("--strict", is_flag=True, help="Treat warnings as errors: exit 2 and write nothing (for CI).")
@handles_errors
def learn(files, bk_files, no_std, output, refine, min_support, atol, rtol, max_steps, conditions, max_tests, lift,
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
    from ..tasks.learn import learn as run_learn
    from ..theory import to_json, to_prolog

    options = resolve_options(like, refine=refine, min_support=min_support, atol=atol, rtol=rtol,
                              max_steps=max_steps, conditions=conditions, max_tests=max_tests, lift=lift)
    check_output(output, list(files) + list(bk_files))
    inputs = read_inputs([relative(f) for f in files])
    console = None if quiet else stderr_console()  # quiet and no warnings: nothing printed, rich not even imported
    try:
        runner = None
        if dask:
            from ..run.cluster import dask_runner, dask_workers

            runner = dask_runner(dask)
            jobs = max(jobs, dask_workers(dask))
        result = _run_with_progress(run_learn, inputs.files, [relative(b) for b in bk_files], no_std, options,
                                    jobs, console, quiet, runner)
    except EvoltError as err:
        raise located(err, inputs) from None
    finally:
        inputs.close()
    theory = result.theory
    if inputs.rename:
        theory = dataclasses.replace(theory, inputs=tuple(sorted(inputs.rename.get(f, f) for f in theory.inputs)))
    count = report_warnings(result.warnings, console or stderr_console(), inputs.rename) if result.warnings else 0
    if strict and count:
        _fail_on_warnings(count)
    text = to_json(theory) if fmt == "json" else to_prolog(theory)
    write_output(output, text)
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


def _run_with_progress(run_learn, files, bk_files, no_std, options, jobs, console: Console | None, quiet: bool,
                       runner=None):
    kwargs = dict(bk_files=bk_files, use_std=not no_std, options=options)
    if jobs > 1:
        kwargs["jobs"] = jobs
    if runner is not None:
        kwargs["runner"] = runner
    if quiet or console is None or not console.is_terminal:
        return run_learn(files, **kwargs)
    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        return run_learn(files, progress=Bar(bar), **kwargs)


# -- check -------------------------------------------------------------------


@click.command(short_help="Validate logs and background knowledge: every error and warning.")
@click.argument("files", nargs=-1, required=True)
@bk_options
@click.option("-q", "--quiet", is_flag=True, help="No summary line (warnings and errors still print).")
@click.option("--strict", is_flag=True, help="Treat warnings as errors: exit 2 (for CI).")
@handles_errors
def check(files, bk_files, no_std, quiet, strict) -> None:
    """Parse and validate logs and background knowledge; report every error.

    Also warns about what learn would silently ignore: calls to undefined
    helpers, typed relations that can never be candidates, untyped values
    that change the theory.

    \b
    Example:
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --strict
    """
    from ..tasks.check import check_all

    inputs = read_inputs(list(files))
    try:
        report = check_all(inputs.files, bk_files, use_std=not no_std)
    except EvoltError as err:
        raise located(err, inputs) from None
    finally:
        inputs.close()
    console = stderr_console()
    count = report_warnings(report.warnings, console, inputs.rename)
    if strict and count:
        _fail_on_warnings(count)
    if not quiet:
        say(console, report.summary + (f" ({count} warning{'s' if count != 1 else ''})" if count else ""))
