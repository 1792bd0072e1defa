"""Command-line options shared by the commands, and one style for every error.

Option values are checked by click parameter types, so a bad value names the
option it came from (``--jobs``, not ``--max-steps``): tolerances must be
finite and not negative (``nan``, ``inf`` and ``-1`` are refused), step limits
positive, ``--jobs`` a positive number or ``auto`` (the number of CPUs).

:class:`EvoltGroup` runs click in non-standalone mode and prints click's own
usage errors the way every other error is printed (``evolt: error: ...`` and
a hint), exits 2; it also makes a closed stdout (``evolt explain ... | head``)
a quiet exit 0, as Unix tools do.  :func:`handles_errors` turns an
:class:`~evolt_cli.errors.EvoltError` into the located report.
"""

from __future__ import annotations

import errno
import functools
import math
import os
import sys
from typing import Callable

import click

from .. import defaults as D
from ..errors import EvoltError, flatten
from .output import DEFAULT_MAX_ERRORS, EXIT_BAD, quiet_broken_pipe, report_errors, say, stderr_console


class FiniteFloat(click.ParamType):
    """A finite number >= ``low`` (tolerances, ``--min-support``)."""

    name = "X"

    def __init__(self, low: float = 0.0) -> None:
        self.low = low

    def convert(self, value, param, ctx):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            number = float(value)
        else:
            try:
                number = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value} is not a finite number", param, ctx)
        if number < self.low:
            self.fail(f"{value} is negative; give a number >= {self.low:g}", param, ctx)
        return number


class Jobs(click.ParamType):
    """A number of worker processes, at least 1, or ``auto`` (os.cpu_count())."""

    name = "N|auto"

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            number = value
        elif str(value).strip().lower() == "auto":
            return max(1, os.cpu_count() or 1)
        else:
            try:
                number = int(str(value))
            except ValueError:
                self.fail(f"{value!r} is neither a whole number nor 'auto'", param, ctx)
        if number < 1:
            self.fail(f"{number} is less than 1; give at least 1, or 'auto'", param, ctx)
        return number


TOLERANCE = FiniteFloat(0.0)
POSITIVE = click.IntRange(min=1)


class EvoltGroup(click.Group):
    """A click group whose usage errors look like every other EVOLT error."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):  # noqa: D401
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.exceptions.Abort:
            say(stderr_console(), "evolt: interrupted")
            sys.exit(130)
        except click.ClickException as err:
            show_click_error(err)
            sys.exit(EXIT_BAD)
        except BrokenPipeError:
            quiet_broken_pipe()
            sys.exit(0)
        except OSError as err:
            if err.errno != errno.EPIPE:
                raise
            quiet_broken_pipe()
            sys.exit(0)
        sys.exit(rv if isinstance(rv, int) else 0)


def show_click_error(err: click.ClickException) -> None:
    console = stderr_console()
    say(console, f"evolt: error: {err.format_message()}")
    ctx = getattr(err, "ctx", None)
    if ctx is not None:
        say(console, f"hint: see '{ctx.command_path} --help'")


def handles_errors(func: Callable) -> Callable:
    """Turn EvoltError into a located report and exit 2 (tracebacks with --debug)."""

    @functools.wraps(func)
    def wrapper(*args, debug: bool = False, max_errors: int = DEFAULT_MAX_ERRORS, **kwargs):
        try:
            return func(*args, **kwargs)
        except EvoltError as err:
            if debug:
                raise
            report_errors(flatten(err), stderr_console(), max_errors, getattr(err, "rename", None))
            sys.exit(EXIT_BAD)
        except KeyboardInterrupt:  # pragma: no cover - interactive
            say(stderr_console(), "evolt: interrupted")
            sys.exit(130)

    wrapper = click.option(
        "--max-errors",
        type=click.IntRange(min=0),
        default=DEFAULT_MAX_ERRORS,
        show_default=True,
        metavar="N",
        help="Show at most N errors in full, then how many more there were (0: all).",
    )(wrapper)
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


def tolerance_options(func: Callable, defaults: bool = True) -> Callable:
    """``--atol --rtol``: with their defaults, or None (so ``--like`` or a theory's header can fill them)."""
    def note(value: float) -> str:
        return "" if defaults else f"  [default: {value:g}]"

    func = click.option("--rtol", type=TOLERANCE, default=D.RTOL if defaults else None, show_default=defaults,
                        help="Relative tolerance (finite, >= 0)." + note(D.RTOL))(func)
    return click.option("--atol", type=TOLERANCE, default=D.ATOL if defaults else None, show_default=defaults,
                        help="Absolute tolerance (finite, >= 0)." + note(D.ATOL))(func)


def learn_options(func: Callable) -> Callable:
    """``--refine --min-support --atol --rtol --max-steps``, default None (so --like can fill them)."""
    func = click.option("--max-steps", type=POSITIVE, default=None, metavar="N",
                        help=f"Resolution steps per proof before it is abandoned.  [default: {D.MAX_STEPS}]")(func)
    func = tolerance_options(func, defaults=False)
    func = click.option("--min-support", type=FiniteFloat(0.0), default=None, metavar="P",
                        help="With --refine changed: fraction of occurrences a candidate must explain "
                             f"(0 < P <= 1).  [default: {D.MIN_SUPPORT:g}]")(func)
    return click.option(
        "--refine",
        type=click.Choice(D.REFINE_MODES),
        default=None,
        help="intersect: keep what every occurrence proves; changed: per feature, only where it changed.  "
             f"[default: {D.REFINE}]",
    )(func)


def condition_options(func: Callable) -> Callable:
    """``--conditions --max-tests --precondition-degree``, default None (so --like can fill them)."""
    func = click.option("--precondition-degree", type=click.IntRange(1, 2), default=None, metavar="D",
                        help="With --conditions: 2 also bounds the safe numeric region by every product of two "
                             "of the action's numeric features (implies --conditions).  "
                             f"[default: {D.PRECONDITION_DEGREE}]")(func)
    func = click.option("--max-tests", type=POSITIVE, default=None, metavar="N",
                        help="With --conditions: tests per condition at most (implies --conditions).  "
                             f"[default: {D.MAX_TESTS}]")(func)
    return click.option("--conditions", is_flag=True, default=None,
                        help="Also learn when each sometimes-effect happens (action_when) and what held every "
                             "time an action was taken (action_requires).")(func)


def lift_option(default: str = "--lift") -> Callable[[Callable], Callable]:
    """``--lift/--no-lift``, default None (so ``--like`` or the theory's header can fill it)."""
    return click.option(
        "--lift/--no-lift",
        default=None,
        help="Name a feature keyed by the action's object parameters through them: in grab(ball), "
             f"obj_pos(ball) is obj_pos(param(1)); --no-lift keeps plain ids.  [default: {default}]",
    )
