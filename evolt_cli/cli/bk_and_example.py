"""``evolt bk`` and ``evolt example``: looking around before learning.

``bk`` loads the background knowledge exactly as ``learn`` would and lists
it in three groups -- candidate relations (typed, arity 2 or 3: the
hypothesis space), condition relations (typed, arity 1) and helpers
(everything else) -- each with its declared types, where it is defined and
its first clause; the types, classes and keys come first.

``example NAME DIR`` unpacks a shipped example (``data/NAME``: the logs, the
expected theories, ``options.txt``) and the background knowledge files its
options name, keeping the checkout's layout (``DIR/data/NAME/...``,
``DIR/bk/...``), so every ``Example:`` of ``evolt --help`` runs in ``DIR``
after ``pip install evolt``.  Files that exist with other content are kept
unless ``--force``.
"""

from __future__ import annotations

import shlex
from pathlib import Path

import click

from ..errors import UsageError
from .options import bk_options, handles_errors
from .output import refuse_clashes, say, stderr_console, stdout_console, write_output


@click.command(name="bk")
@bk_options
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text", show_default=True,
              help="json: files, types, keys and every relation with its group, types, place and first clause.")
@handles_errors
def bk_command(bk_files, no_std, fmt) -> None:
    """List the relations of the loaded background knowledge.

    Candidate relations (typed heads, arity 2 or 3), condition relations
    (typed, arity 1) and helpers, each with its types, its place and its
    first clause.

    \b
    Example:
      evolt bk --bk bk/robot.pl
      evolt bk --bk bk/robot.pl --format json
      evolt bk
    """
    from .. import api
    from .render import render_lines

    listing = api.list_bk(list(bk_files), std=not no_std)
    if fmt == "json":
        write_output(None, listing.to_json())
    else:
        render_lines(bk_listing(listing), stdout_console())


_GROUPS = (("candidate", "candidate relations"), ("condition", "condition relations"), ("helper", "helpers"))


def bk_listing(listing) -> list[tuple[tuple[str, str | None], ...]]:
    """The listing of :func:`evolt_cli.api.list_bk` as styled lines (see :func:`evolt_cli.cli.render.render_lines`)."""
    lines: list[tuple[tuple[str, str | None], ...]] = []
    lines.append(((f"files: {' '.join(listing.files) or '(none)'}", None),))
    lines.append(((f"types: {', '.join(listing.types)}", None),))
    if listing.keys:
        lines.append((("keys: " + ", ".join(f"key({n}, {k})" for n, k in listing.keys), None),))
    for group, title in _GROUPS:
        members = listing.group(group)
        lines.append(((f"{title} ({len(members)})", "bold"),))
        for r in members:
            types = ", ".join(r.types)
            more = f", {r.clauses} clauses" if r.clauses > 1 else ""
            lines.append(((f"  {r.name}/{r.arity}", "green" if group != "helper" else None),
                          (f"  {types}" if types else "", "cyan"), (f"  {r.where}{more}", "dim")))
            lines.append(((f"      {r.first}", None),))
    return lines


# -- example -------------------------------------------------------------------------


def _examples() -> dict[str, Path]:
    from ..resources import resource_folder

    root = resource_folder("data")
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if p.is_dir() and _example_files(p)}


_SHIPPED = (".pl", ".txt", ".pddl", ".trajectory")


def _example_files(folder: Path) -> list[Path]:
    """The files an example is made of: logs, options, PDDL, also in subfolders (minigrid's train/, heldout/)."""
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix in _SHIPPED and "__pycache__" not in p.parts)


def _logs_of(source: Path) -> Path | None:
    """The folder whose states.pl and actions.pl the next step learns from (train/ where there is one)."""
    for folder in (source, source / "train"):
        if (folder / "states.pl").is_file() and (folder / "actions.pl").is_file():
            return folder
    return None


def _bk_files_of(options: Path) -> list[str]:
    words = shlex.split(options.read_text(encoding="utf-8")) if options.is_file() else []
    return [words[i + 1] for i, w in enumerate(words[:-1]) if w == "--bk"]


@click.command(short_help="Unpack a shipped example (logs and background knowledge).")
@click.argument("name")
@click.argument("folder", type=click.Path(file_okay=False))
@click.option("--force", is_flag=True, help="Overwrite files that exist with other content.")
@click.option("-q", "--quiet", is_flag=True, help="Do not list the files written.")
@handles_errors
def example(name, folder, force, quiet) -> None:
    """Unpack the shipped example NAME (logs, background knowledge) into FOLDER.

    The files keep the repository's layout: FOLDER/data/NAME/states.pl,
    actions.pl, the expected theories, options.txt, and the bk files it needs
    under FOLDER/bk/. Examples: robot, robot-noisy, robot-heldout, blocked,
    gridworld, logistics, trucks, zenotravel, minigrid.

    \b
    Example:
      evolt example robot .
      evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl
    """
    from ..resources import resource_path

    examples = _examples()
    if name not in examples:
        raise UsageError(f"no example named '{name}'", hint="examples: " + (", ".join(examples) or "none shipped"))
    source = examples[name]
    plan: list[tuple[Path, bytes]] = []
    target = Path(folder)
    for path in _example_files(source):
        plan.append((target / "data" / name / path.relative_to(source), path.read_bytes()))
    for bk in _bk_files_of(source / "options.txt"):
        rel = Path(bk)
        if rel.parts[:1] != ("bk",) or len(rel.parts) != 2:
            continue
        plan.append((target / rel, resource_path("bk", rel.name).read_bytes()))
    refuse_clashes(plan, force)
    console = stderr_console()
    for path, data in plan:
        if path.is_file() and path.read_bytes() == data:
            continue
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        except OSError as err:
            raise UsageError(f"cannot write {path}: {err.strerror}") from None
        if not quiet:
            say(console, f"wrote {path}")
    if not quiet:
        opts = " ".join(shlex.quote(w) for w in shlex.split((source / "options.txt").read_text(encoding="utf-8"))) \
            if (source / "options.txt").is_file() else ""
        logs = _logs_of(source)
        if logs is not None:
            base = Path("data") / name / logs.relative_to(source)
            where = "" if target.resolve() == Path.cwd().resolve() else f"cd {shlex.quote(folder)} && "
            say(console, f"next: {where}evolt learn {base / 'states.pl'} {base / 'actions.pl'} {opts}".rstrip())
