"""``evolt diff`` and ``evolt explain``: reports about theories, on stdout.

Both print through :mod:`evolt_cli.cli.render` into a console that prints
data verbatim and never wraps (a pipe gets whole lines).  ``diff`` exits 0
when the theories mean the same, 1 when they differ, 2 on bad input; it reads
the Prolog and the JSON form of a theory.  ``explain`` shows the first
``--limit`` occurrences (20 unless told; 0 shows all) and says how many it
left out.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import click

from .. import defaults as D
from ..errors import EvoltError
from .options import bk_options, condition_options, handles_errors, learn_options, lift_option, tolerance_options
from .output import EXIT_DIFFERENT, EXIT_OK, read_inputs, stdout_console, write_output



@click.command(short_help="Compare two theories by meaning (exit 0 equal, 1 different).")
@click.argument("old", type=click.Path(dir_okay=True))
@click.argument("new", type=click.Path(dir_okay=True))
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@tolerance_options
@click.option("--ignore-counts", is_flag=True,
              help="Do not compare occurrence counts (used, seen, effect_support numbers): adding logs alone "
                   "is then no difference.")
@handles_errors
def diff(old, new, fmt, atol, rtol, ignore_counts) -> None:
    """Compare two theory files by meaning; exit 0 if equal, 1 if different.

    Comments, layout and order are ignored; constants are compared with the
    tolerance. Either file may be a Prolog or a JSON theory. When the two were
    learned with other options (refine, min-support, tolerances, max-steps),
    the report says so.

    \b
    Example:
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl -o theory.pl
      evolt diff data/robot/expected.pl theory.pl
      evolt diff data/robot/expected.pl theory.pl --ignore-counts --format json
    """
    from .. import api
    from .render import render_diff

    result = api.diff(Path(old), Path(new), atol=atol, rtol=rtol, ignore_counts=ignore_counts)
    if fmt == "json":
        write_output(None, result.to_json())
    else:
        render_diff(result.diff, stdout_console())
    sys.exit(EXIT_OK if result.equal else EXIT_DIFFERENT)


@click.command()
@click.argument("action")
@click.argument("files", nargs=-1, required=True)
@bk_options
@learn_options
@condition_options
@lift_option()
@click.option("--limit", type=click.IntRange(min=0), default=D.LIMIT, show_default=True, metavar="N",
              help="Show the first N occurrences (0: all); the summary says how many were left out.")
@click.option("--feature", "features", multiple=True, metavar="FEATURE",
              help="Tell only this feature's story, as the theory prints it, e.g. r_pos (repeatable).")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True)
@handles_errors
def explain(action, files, bk_files, no_std, refine, min_support, atol, rtol, max_steps, conditions, max_tests, precondition_degree, lift,
            limit, features, fmt) -> None:
    """Show, occurrence by occurrence, how ACTION's theory came about.

    For each occurrence: the features that changed, the candidates proved
    (with constants), and for every candidate eliminated, where and why.
    With --conditions, every test tried for each sometimes-effect, and the
    condition chosen.

    \b
    Example:
      evolt explain move_forward data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --limit 3
      evolt explain turn_left data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --format json
      evolt explain move_forward data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --conditions --limit 1
      evolt explain move_forward data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl --feature r_pos
    """
    from .. import api
    from .learning import located
    from .render import render_explanation

    options = api.learn_options(refine=refine, min_support=min_support, atol=atol, rtol=rtol, max_steps=max_steps,
                                conditions=conditions, max_tests=max_tests,
                                precondition_degree=precondition_degree, lift=lift)
    inputs = read_inputs(list(files))
    try:
        result = api.explain(action, list(inputs.files), list(bk_files), std=not no_std, options=options,
                             limit=limit or None, features=features)
    except EvoltError as err:
        raise located(err, inputs) from None
    finally:
        inputs.close()
    story = result.story
    if inputs.rename:  # name standard input '-' where the story says where an action was
        story.occurrences = [_renamed(occ, inputs.rename) for occ in story.occurrences]
    if fmt == "json":
        write_output(None, result.to_json())
    else:
        render_explanation(story, stdout_console())


def _renamed(occ, rename: dict[str, str]):
    where = occ.where
    for old, new in rename.items():
        where = where.replace(old, new)
    return dataclasses.replace(occ, where=where)
