"""docs/commands.md and every command's ``--help`` list the same commands, options and examples (issue 25, item 9).

Generic: the commands are found by walking the click group, so a command or
option added later without its documentation fails here.

* every command (``evolt import pddl`` included) has a synopsis in the first
  code block and a section whose heading names it;
* the synopsis of a command names every one of its options (``--lift`` /
  ``--no-lift`` both), and no option it does not have;
* every ``Example:`` line of ``--help`` is in the command's section, and
  every ``evolt ...`` line of the document uses only options its command has;
* no help shows click's type names (``INTEGER RANGE``) where the others show
  ``N``, ``P`` or ``X``.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import click
import pytest

from evolt_cli.cli import main

DOC = (Path(__file__).resolve().parent.parent / "docs" / "commands.md").read_text()
GLOBAL = {"--help", "-h", "--debug", "--max-errors"}  # documented once, for every command


def _leaves(group: click.Group, path: tuple[str, ...] = ()) -> dict[str, click.Command]:
    out: dict[str, click.Command] = {}
    for name, command in sorted(group.commands.items()):
        if isinstance(command, click.Group):
            out.update(_leaves(command, (*path, name)))
        else:
            out[" ".join(("evolt", *path, name))] = command
    return out


COMMANDS = _leaves(main)


def _options(command: click.Command) -> set[str]:
    """Every name of every option (``-o`` and ``--output``, ``--lift`` and ``--no-lift``)."""
    names: set[str] = set()
    for param in command.params:
        if isinstance(param, click.Option):
            names.update((*param.opts, *param.secondary_opts))
    return names - GLOBAL


def _option_groups(command: click.Command) -> list[tuple[str, ...]]:
    """Per option, the names of which one must be written (``-o`` or ``--output``); a flag's off switch apart."""
    groups: list[tuple[str, ...]] = []
    for param in command.params:
        if isinstance(param, click.Option) and not set(param.opts) & GLOBAL:
            groups.append(tuple(param.opts))
            if param.secondary_opts:
                groups.append(tuple(param.secondary_opts))
    return groups


def _synopsis_block() -> str:
    return re.search(r"^```\n(.*?)^```", DOC, re.M | re.S).group(1)


def _synopsis(path: str) -> str:
    """The synopsis of ``path``: its line in the first code block and the indented lines that continue it."""
    lines = _synopsis_block().splitlines()
    for i, line in enumerate(lines):
        if re.match(re.escape(path) + r"( |$)", line):
            block = [line]
            for follow in lines[i + 1 :]:
                if not follow.startswith(" "):
                    break
                block.append(follow)
            return "\n".join(block)
    return ""


def _section(path: str) -> str:
    """The text under the ``##`` heading that names ``path`` in backquotes, up to the next ``##``."""
    for m in re.finditer(r"^## (.*)$", DOC, re.M):
        if f"`{path}`" in m.group(1):
            rest = DOC[m.end() :]
            stop = re.search(r"^## ", rest, re.M)
            return rest[: stop.start()] if stop else rest
    return ""


def _examples(command: click.Command) -> list[str]:
    text = command.help or ""
    after = text.split("Example:", 1)[1] if "Example:" in text else ""
    return [line.strip() for line in after.splitlines() if line.strip().startswith("evolt ")]


@pytest.mark.parametrize("path", sorted(COMMANDS))
def test_every_command_has_a_synopsis_and_a_section(path):
    assert _synopsis(path), f"{path}: no synopsis line in the first code block of docs/commands.md"
    assert _section(path), f"{path}: no '## `{path}`' section in docs/commands.md"


@pytest.mark.parametrize("path", sorted(COMMANDS))
def test_the_synopsis_names_every_option_and_no_other(path):
    synopsis = _synopsis(path)
    named = set(re.findall(r"(?<![\w-])(--?[a-z][a-z-]*)", synopsis))
    missing = [g for g in _option_groups(COMMANDS[path]) if not named & set(g)]
    assert not missing, f"{path}: options missing from the synopsis: {missing}"
    assert named - _options(COMMANDS[path]) == set(), f"{path}: the synopsis names options the command does not have"


@pytest.mark.parametrize("path", sorted(COMMANDS))
def test_the_help_examples_are_in_the_section(path):
    examples = _examples(COMMANDS[path])
    assert examples, f"{path}: its --help has no Example: lines"
    section = _section(path)
    missing = [e for e in examples if e not in section]
    assert not missing, f"{path}: examples of --help missing from its docs/commands.md section"


def _doc_command_lines() -> list[str]:
    """The ``evolt ...`` lines of every code block but the synopsis (and JSON ones)."""
    lines: list[str] = []
    fence: str | None = None
    blocks = 0
    for line in DOC.splitlines():
        if line.startswith("```"):
            if fence is None:
                fence, blocks = line[3:].strip(), blocks + 1
            else:
                fence = None
        elif fence is not None and fence != "json" and blocks > 1 and line.strip().startswith("evolt "):
            lines.append(line.strip())
    return lines


def _command_of(words: list[str]) -> str | None:
    for n in (3, 2):
        path = " ".join(words[:n])
        if path in COMMANDS:
            return path
    return None


def test_every_documented_command_line_uses_real_options():
    lines = _doc_command_lines()
    assert len(lines) >= len(COMMANDS)
    for line in lines:
        words = shlex.split(line.split(" | ")[0])
        path = _command_of(words)
        assert path is not None, f"not a command: {line}"
        used = {w.split("=")[0] for w in words if re.match(r"--?[a-z]", w)}
        assert used <= _options(COMMANDS[path]) | GLOBAL, f"{line}: unknown options {used - _options(COMMANDS[path])}"


def test_options_show_short_metavars():
    for path, command in COMMANDS.items():
        with click.Context(command, info_name=path) as ctx:
            text = command.get_help(ctx)
        assert not re.search(r"INTEGER|FLOAT|RANGE|TEXT\b", text), f"{path} --help shows a click type name"


def test_the_exit_code_table_covers_test_and_diff():
    table = DOC[DOC.index("| exit code |") :]
    row = re.search(r"^\| 1 \|(.*)$", table, re.M).group(1)
    assert "diff" in row and "test" in row and "only" not in row


# -- the examples: listed where they are offered, and all of them unpack ------------------------

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def _shipped() -> set[str]:
    from evolt_cli.cli.bk_and_example import _examples

    return set(_examples())


def _named_in(text: str) -> set[str]:
    return set(re.findall(r"`([a-z][a-z-]*)`", text))


def test_every_list_of_examples_names_all_shipped():
    shipped = _shipped()
    assert {"robot", "robot-heldout", "minigrid", "trucks", "zenotravel"} <= shipped
    help_text = " ".join((COMMANDS["evolt example"].help or "").split())
    listed = set(re.search(r"Examples: ([^.]*)\.", help_text).group(1).replace(",", " ").split())
    assert listed == shipped
    readme = README[README.index("`evolt example NAME DIR` unpacks"):]
    assert shipped <= _named_in(readme[: readme.index("\n\n")])
    assert shipped <= _named_in(_section("evolt example"))
    table = README[README.index("| folder | what it shows |"):]
    assert {m for m in re.findall(r"^\| `([a-z-]+)` \|", table, re.M)} == shipped


@pytest.mark.parametrize("name", ["robot-heldout", "minigrid"])
def test_examples_without_a_top_level_log_unpack(tmp_path, name):
    from click.testing import CliRunner

    done = CliRunner().invoke(main, ["example", name, str(tmp_path)])
    assert done.exit_code == 0, done.output
    data = tmp_path / "data" / name
    if name == "minigrid":
        assert (data / "train" / "states.pl").is_file() and (data / "heldout" / "actions.pl").is_file()
        assert (tmp_path / "bk" / "minigrid.pl").is_file()
        assert "next: " in done.stderr and "data/minigrid/train/states.pl" in done.stderr
    else:
        assert (data / "new-states.pl").is_file() and (tmp_path / "bk" / "robot.pl").is_file()


def test_the_first_steps_use_the_example_they_unpack():
    steps = README[README.index("## First steps"):]
    steps = steps[: steps.index("\n## ", 5)]
    assert "evolt example robot ." in steps
    walk = README[README.index("To see how that theory came about"):]
    walk = walk[: walk.index("```", walk.index("```") + 3)]
    assert "data/robot/" in walk and "data/blocked" not in walk


def test_import_refuses_to_replace_an_edited_file_without_force(tmp_path):
    from click.testing import CliRunner

    root = Path(__file__).resolve().parent.parent / "data" / "logistics"
    args = ["import", "pddl", str(root / "domain.pddl"), *map(str, sorted(root.glob("*.trajectory"))), "-o", str(tmp_path)]
    assert CliRunner().invoke(main, args).exit_code == 0
    assert CliRunner().invoke(main, args).exit_code == 0  # the same content: left alone
    edited = tmp_path / "domain.pl"
    edited.write_text(edited.read_text() + "% my note\n")
    again = CliRunner().invoke(main, args)
    assert again.exit_code == 2 and "exist with other content" in again.stderr and "--force" in again.stderr
    assert edited.read_text().endswith("% my note\n")
    assert CliRunner().invoke(main, [*args, "--force"]).exit_code == 0
    assert not edited.read_text().endswith("% my note\n")
