"""The command line: the only module that prints or chooses exit codes.

One click group, one small function per command.  Every command turns
:class:`~evolt_cli.errors.EvoltError` into ``file:line:col: error: ...`` on
stderr with the source line, a caret and a hint, and exits 2; a Python
traceback appears only with ``--debug``.  The theory goes to stdout or to
``-o FILE``; everything else (summaries, notes, warnings, progress) goes to
stderr through a rich console, so piping the theory stays clean.
"""

from __future__ import annotations

import functools
import os
import sys
import tempfile
from pathlib import Path
from typing import Callable

import click
from rich.console import Console
from rich.table import Table

from .. import __version__
from ..errors import EvoltError, SourceCache, UsageError, flatten, format_error

EXIT_OK, EXIT_DIFFERENT, EXIT_BAD = 0, 1, 2


def _stderr() -> Console:
    return Console(stderr=True, highlight=False)


def report_errors(error: EvoltError, console: Console) -> None:
    sources = SourceCache()
    errors = flatten(error)
    for err in errors:
        console.print(format_error(err, sources), markup=False, highlight=False, soft_wrap=True)
    if len(errors) > 1:
        console.print(f"{len(errors)} errors", markup=False)


def handles_errors(func: Callable) -> Callable:
    """Turn EvoltError into a located report and exit 2 (tracebacks with --debug)."""

    @functools.wraps(func)
    def wrapper(*args, debug: bool = False, **kwargs):
        try:
            return func(*args, **kwargs)
        except EvoltError as err:
            if debug:
                raise
            report_errors(err, _stderr())
            sys.exit(EXIT_BAD)
        except KeyboardInterrupt:  # pragma: no cover - interactive
            _stderr().print("interrupted")
            sys.exit(130)

    return click.option("--debug", is_flag=True, help="Show Python tracebacks (for bug reports).")(wrapper)


def bk_options(func: Callable) -> Callable:
    func = click.option("--no-std", is_flag=True, help="Do not load the standard background knowledge bk/std.pl.")(
        func
    )
    return click.option(
        "--bk",
        "bk_files",
        multiple=True,
        type=click.Path(dir_okay=True),
        metavar="FILE",
        help="Background knowledge file (repeatable; later files replace earlier predicates).",
    )(func)


def tolerance_options(func: Callable) -> Callable:
    func = click.option("--rtol", type=float, default=1e-9, show_default=True, help="Relative tolerance.")(func)
    return click.option("--atol", type=float, default=1e-9, show_default=True, help="Absolute tolerance.")(func)


def write_atomically(path: str, text: str) -> None:
    """Write ``text`` to ``path`` so that a failure never leaves a partial file."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        if target.exists():
            os.chmod(tmp, target.stat().st_mode & 0o777)
        else:
            os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="evolt")
def main() -> None:
    """EVOLT learns what actions mean from logged states.

    It reads state snapshots and the actions issued between them, plus typed
    background knowledge, and writes per action a theory: which features the
    action changes and which background relation explains each change.

    \b
    Example:
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt diff theory.pl new-theory.pl
    """


# -- learn -------------------------------------------------------------------


def _summary_table(result) -> Table:
    table = Table(title="EVOLT summary", title_justify="left")
    for col in ("action", "seen", "used", "skipped", "changes", "candidates"):
        table.add_column(col, justify="left" if col == "action" else "right")
    for s in result.summary:
        table.add_row(s.name, str(s.seen), str(s.used), str(s.skipped), str(s.changed), str(s.candidates))
    return table


def _print_notes(result, console: Console) -> None:
    for note in result.notes:
        console.print(f"note: {note}", markup=False, soft_wrap=True)
    if result.inferred_keys:
        console.print(
            "note: keyed by their first component (they occur more than once in a snapshot): "
            + ", ".join(result.inferred_keys),
            markup=False,
            soft_wrap=True,
        )
    sources = SourceCache()
    for warning in result.warnings:
        text = format_error(warning, sources).replace(": error: ", ": warning: ", 1)
        console.print(text, markup=False, soft_wrap=True)


@main.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write the theory here (atomically).")
@click.option(
    "--refine",
    type=click.Choice(["intersect", "changed"]),
    default="intersect",
    show_default=True,
    help="intersect: keep what every occurrence proves; changed: per feature, only where it changed.",
)
@click.option("--min-support", type=float, default=1.0, show_default=True, help="With --refine changed: fraction of occurrences a candidate must explain (0 < P <= 1).")
@tolerance_options
@click.option("--max-steps", type=int, default=100_000, show_default=True, help="Resolution steps per proof before it is abandoned.")
@click.option("--jobs", type=int, default=1, show_default=True, help="Worker processes (the output is identical for any value).")
@click.option("--format", "fmt", type=click.Choice(["prolog", "json"]), default="prolog", show_default=True)
@click.option("-q", "--quiet", is_flag=True, help="No summary, notes or progress on stderr.")
@handles_errors
def learn(files, bk_files, no_std, output, refine, min_support, atol, rtol, max_steps, jobs, fmt, quiet) -> None:
    """Learn a theory for every action in the logs.

    FILES are state and action logs in any order (states and actions may share
    a file). The theory goes to stdout, or to -o FILE; a failed run leaves an
    existing FILE untouched.

    \b
    Example:
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt learn logs/*.pl --refine changed --min-support 0.8 --atol 1e-6
    """
    from ..commands.learn import LearnOptions
    from ..commands.learn import learn as run_learn
    from ..theory.model import to_json, to_prolog

    if not 0 < min_support <= 1:
        raise UsageError(f"--min-support must be in (0, 1], not {min_support}")
    if min_support < 1 and refine != "changed":
        raise UsageError("--min-support needs --refine changed")
    if max_steps < 1 or jobs < 1:
        raise UsageError("--max-steps and --jobs must be at least 1")
    if atol < 0 or rtol < 0:
        raise UsageError("tolerances must not be negative")
    options = LearnOptions(refine, min_support, atol, rtol, max_steps)
    console = _stderr()
    result = _run_with_progress(run_learn, files, bk_files, no_std, options, jobs, console, quiet)
    text = to_json(result.theory) if fmt == "json" else to_prolog(result.theory)
    if output:
        write_atomically(output, text)
    else:
        click.echo(text, nl=False)
    if not quiet:
        _print_notes(result, console)
        console.print(_summary_table(result))


class _Bar:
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


def _run_with_progress(run_learn, files, bk_files, no_std, options, jobs, console: Console, quiet: bool):
    kwargs = dict(bk_files=bk_files, use_std=not no_std, options=options)
    if jobs > 1:
        kwargs["jobs"] = jobs
    if quiet or not console.is_terminal:
        return run_learn(files, **kwargs)
    from rich.progress import Progress

    with Progress(console=console, transient=True) as bar:
        return run_learn(files, progress=_Bar(bar), **kwargs)


# -- check -------------------------------------------------------------------


@main.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@handles_errors
def check(files, bk_files, no_std) -> None:
    """Parse and validate logs and background knowledge; report every error.

    \b
    Example:
      evolt check data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
    """
    from ..commands.check import check_inputs

    summary = check_inputs(files, bk_files, use_std=not no_std)
    _stderr().print(summary, markup=False, soft_wrap=True)


# -- diff --------------------------------------------------------------------


@main.command()
@click.argument("old", type=click.Path(dir_okay=True))
@click.argument("new", type=click.Path(dir_okay=True))
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@tolerance_options
@handles_errors
def diff(old, new, fmt, atol, rtol) -> None:
    """Compare two theory files by meaning; exit 0 if equal, 1 if different.

    Comments, layout and order are ignored; constants are compared with the
    tolerance.

    \b
    Example:
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o new.pl
      evolt diff theory.pl new.pl
    """
    from ..commands.diff import diff_files, diff_to_json
    from .render import render_diff
    from ..knowledge.tolerance import Tolerance

    result = diff_files(old, new, Tolerance(atol, rtol))
    if fmt == "json":
        click.echo(diff_to_json(result), nl=False)
    else:
        render_diff(result, Console(highlight=False))
    sys.exit(EXIT_OK if result.equal else EXIT_DIFFERENT)


# -- explain -----------------------------------------------------------------


@main.command()
@click.argument("action")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=True))
@bk_options
@click.option("--refine", type=click.Choice(["intersect", "changed"]), default="intersect", show_default=True)
@tolerance_options
@click.option("--max-steps", type=int, default=100_000, show_default=True)
@click.option("--limit", type=int, default=None, help="Show at most N occurrences.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@handles_errors
def explain(action, files, bk_files, no_std, refine, atol, rtol, max_steps, limit, fmt) -> None:
    """Show, occurrence by occurrence, how ACTION's theory came about.

    For each occurrence: the features that changed, the transitions, the
    candidates proved (with constants), and for every candidate eliminated,
    where and why.

    \b
    Example:
      evolt explain move_forward data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
    """
    from ..commands.explain import explain_action, explanation_to_json
    from .render import render_explanation
    from ..commands.learn import LearnOptions

    options = LearnOptions(refine, 1.0, atol, rtol, max_steps)
    result = explain_action(action, files, bk_files, use_std=not no_std, options=options, limit=limit)
    if fmt == "json":
        click.echo(explanation_to_json(result), nl=False)
    else:
        render_explanation(result, Console(highlight=False))


if __name__ == "__main__":  # pragma: no cover
    main()
from .planning import export, import_
main.add_command(import_, "import"); main.add_command(export)
