"""The planning commands: ``evolt import pddl`` and ``evolt export pddl``.

Two click groups, ``import`` and ``export``, each with one subcommand for
now (``pddl``), so that other formats can join later.  The work is done in
:mod:`evolt_cli.pddl.importer` (PDDL domain and trajectories to logs) and
:mod:`evolt_cli.pddl.exporter` (theory to PDDL domain); this module only
reads the options, writes the files atomically, and says on stderr what was
written and what was left out.
"""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import UsageError
from .options import handles_errors
from .output import refuse_clashes, write_atomically


@click.group("import")
def import_() -> None:
    """Turn data of other tools into EVOLT logs.

    \b
    Example:
      evolt example logistics .
      evolt import pddl data/logistics/domain.pddl data/logistics/delivery1.trajectory data/logistics/delivery2.trajectory -o logistics
    """


@import_.command("pddl")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out_dir", required=True, type=click.Path(file_okay=False), metavar="DIR", help="Folder for states.pl, actions.pl and domain.pl (created if missing).")
@click.option("--force", is_flag=True, help="Replace files in DIR that exist with other content (an edited or older import).")
@handles_errors
def import_pddl(domain, files, out_dir, force) -> None:
    """Turn a PDDL domain and trajectories or plans into logs.

    FILES are N-SAM/SAM trajectories, ((:init ...) (operator: (name obj ...))
    (:state ...) ...), and PROBLEM PLAN pairs: a plan, one (name obj ...) a
    line, is simulated from its problem's :init (an inapplicable step is an
    error). Each becomes one episode named after the trajectory or plan file.
    Writes DIR/states.pl (numeric fluents as num, predicates as 1:bool /
    0:bool, the objects naming them untyped), DIR/actions.pl (objects with their PDDL
    types) and DIR/domain.pl (the types, key/2 and closed_world/2
    declarations and the signature, for --bk).

    \b
    Example:
      evolt import pddl data/logistics/domain.pddl data/logistics/*.trajectory -o logistics
      evolt import pddl domain.pddl p1.pddl p1.plan p2.pddl p2.plan -o logs
      evolt learn logistics/states.pl logistics/actions.pl --bk logistics/domain.pl
    """
    from .. import api

    result = api.import_pddl(domain, files)
    folder = Path(out_dir)
    plan = [(folder / name, text) for name, text in
            (("states.pl", result.states), ("actions.pl", result.actions), ("domain.pl", result.domain))]
    refuse_clashes([(path, text.encode("utf-8")) for path, text in plan], force)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for path, text in plan:
            write_atomically(str(path), text)
    except OSError as err:
        raise UsageError(f"cannot write into {out_dir}: {err.strerror or err}", hint="choose another -o folder") from err
    learn = f"evolt learn {folder / 'states.pl'} {folder / 'actions.pl'} --bk {folder / 'domain.pl'}"
    click.echo(
        f"wrote {folder}/: {result.episodes} episode(s), {result.snapshots} snapshots, {result.steps} actions\n"
        f"next: {learn}",
        err=True,
    )


@click.group("export")
def export() -> None:
    """Write a theory in the format of other tools.

    \b
    Example:
      evolt example logistics .
      evolt learn data/logistics/states.pl data/logistics/actions.pl --bk data/logistics/domain.pl -o logistics.pl
      evolt export pddl logistics.pl --bk data/logistics/domain.pl -o domain.pddl
    """


@export.command("pddl")
@click.argument("theory", type=click.Path(dir_okay=False))
@click.option("--bk", "bk_files", multiple=True, type=click.Path(dir_okay=False), metavar="FILE", help="Background knowledge the theory was learned with (repeatable): a relation it redefines is not taken for the standard one.")
@click.option("--no-std", is_flag=True, help="Do not load the standard background knowledge bk/std.pl.")
@click.option("--name", default=None, metavar="NAME", help="The PDDL domain's name (default: the theory file's name).")
@click.option("--unsafe", is_flag=True, help="Write every action with what has a PDDL form, instead of leaving out the actions a part of which is not safe for a planner (the file says so).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), help="Write the domain here (atomically); default stdout.")
@handles_errors
def export_pddl(theory, bk_files, no_std, name, unsafe, output) -> None:
    """Write a PDDL 2.1 domain whose actions are the theory's, safe for a planner.

    Parameters are typed with the theory's types (the object types of --bk's
    type/2 facts become (:types ...)). became_true / became_false become add /
    delete effects, the standard arithmetic relations increase, decrease and
    assign with exact numbers; action_requires become preconditions (tests
    naming objects that are not parameters are left out) and action_when
    (when ...) effects. An action with a part that is not safe (an effect
    that happened only sometimes with no condition, candidates that disagree,
    a test with no PDDL form) is left out whole, with a ';' comment saying
    why; --unsafe writes it anyway.

    \b
    Example:
      evolt learn data/logistics/states.pl data/logistics/actions.pl --bk data/logistics/domain.pl -o theory.pl
      evolt export pddl theory.pl --bk data/logistics/domain.pl -o domain.pddl
    """
    from .. import api

    result = api.export_pddl(Path(theory), list(bk_files), std=not no_std, name=name, unsafe=unsafe)
    if output:
        try:
            write_atomically(output, result.text)
        except OSError as err:
            raise UsageError(f"cannot write {output}: {err.strerror or err}", hint="choose another -o file") from err
    else:
        click.echo(result.text, nl=False)
    if result.actions_left_out:
        click.echo(
            f"note: {result.actions_left_out} action(s) are not safe for a planner and were left out (see the ';' comments; --unsafe writes them)",
            err=True,
        )
    if result.left_out:
        click.echo(
            f"note: {result.left_out} candidate(s) or test(s) have no PDDL form and were left out (see the ';' comments)",
            err=True,
        )
