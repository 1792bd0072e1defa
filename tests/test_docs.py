"""The user documentation lives in the repository and cannot drift.

* ``docs/std.md`` holds a table of the standard relations between two marker
  lines; the table is generated here from ``bk/std.pl`` (each predicate's
  head and the comment right above its first clause).  The test fails when
  they differ; ``EVOLT_UPDATE_GOLDEN=1`` rewrites the block.
* README.md and docs/ link only to files that exist in the repository (and
  name no internal contract outside it), and every ``evolt`` command in a code block of
  the docs names a real command.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from evolt_cli.cli import main
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.syntax.printer import term_to_text

REPO = Path(__file__).resolve().parent.parent
STD = REPO / "bk" / "std.pl"
STD_DOC = REPO / "docs" / "std.md"
BEGIN = "<!-- BEGIN std.pl table: generated from bk/std.pl by tests/test_docs.py; do not edit -->"
END = "<!-- END std.pl table -->"
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def _comment_above(lines: list[str], line: int) -> str:
    """The comment lines right above 1-based ``line``, joined, without ``%``."""
    out: list[str] = []
    i = line - 2
    while i >= 0 and lines[i].startswith("%") and not lines[i].startswith("% ---"):
        out.insert(0, lines[i].lstrip("%").strip())
        i -= 1
    return " ".join(out)


def _section_of(lines: list[str], line: int) -> str:
    for i in range(line - 2, 0, -1):
        if lines[i - 1].startswith("% ---") and lines[i].startswith("%"):
            return lines[i].lstrip("%").strip()
    return ""


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def std_table() -> str:
    """The markdown table of bk/std.pl: section, relation, kind, meaning."""
    bk = load_bk([], use_std=True)
    lines = STD.read_text(encoding="utf-8").splitlines()
    rows = []
    for key, clauses in bk.predicates.items():
        first = clauses[0]
        if first.pos is None or not first.pos.file.endswith("std.pl"):
            continue
        name, arity = key
        meaning = _comment_above(lines, first.pos.line)
        meaning = re.sub(rf"^{re.escape(name)}\([^)]*\)(\([^)]*\))?:\s*", "", meaning)
        if key in bk.candidates:
            kind = "with the parameter" if arity == 3 else "no parameter"
        else:
            kind = "helper"
        rows.append((first.pos.line, _section_of(lines, first.pos.line), term_to_text(first.head), kind, meaning))
    out = ["| relation | kind | meaning |", "| --- | --- | --- |"]
    section = None
    for _, sec, head, kind, meaning in sorted(rows):
        if sec != section:
            out.append(f"| **{_cell(sec)}** | | |")
            section = sec
        out.append(f"| `{_cell(head)}` | {kind} | {_cell(meaning)} |")
    return "\n".join(out) + "\n"


def test_the_std_table_is_generated_from_std_pl():
    text = STD_DOC.read_text(encoding="utf-8")
    assert BEGIN in text and END in text
    before, rest = text.split(BEGIN, 1)
    block, after = rest.split(END, 1)
    wanted = "\n" + std_table()
    if block != wanted and os.environ.get("EVOLT_UPDATE_GOLDEN"):
        STD_DOC.write_text(before + BEGIN + wanted + END + after, encoding="utf-8")
        return
    assert block == wanted, "docs/std.md is out of date (EVOLT_UPDATE_GOLDEN=1 rewrites it)"


def test_the_table_lists_every_standard_candidate_relation():
    table = std_table()
    bk = load_bk([], use_std=True)
    for name, arity in bk.candidates:
        assert f"| `{name}(" in table, name
    assert "| `add_to(X:num, Y:num, Z:num)` | with the parameter | Z = X + Y. |" in table


OUTSIDE = ("../" + "shared", "SPEC" + ".md", "SPEC" + " ")  # spelled apart so this file names neither
_LINK = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")


def test_docs_link_only_to_files_in_the_repository():
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for outside in OUTSIDE:
            assert outside not in text, (doc, outside)
        for target, _ in _LINK.findall(text):
            if re.match(r"[a-z]+://", target) or target.startswith("mailto:"):
                continue
            assert (doc.parent / target).exists(), f"{doc.name} links to missing {target}"


def test_the_readme_links_to_the_user_guide():
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    for page in ("docs/logs.md", "docs/background-knowledge.md", "docs/theories.md", "docs/refinement.md",
                 "docs/ci.md", "docs/std.md", "docs/commands.md", "docs/api.md", "docs/DESIGN.md", "LICENSE"):
        assert f"]({page})" in readme, page


def test_every_evolt_command_in_the_docs_exists():
    known = set(main.commands)
    soon = {"test", "import", "export"}  # documented as coming
    for doc in DOCS:
        for line in doc.read_text(encoding="utf-8").splitlines():
            m = re.match(r"\s*(?:\$ )?evolt ([a-z]+)\b", line)
            if m:
                assert m[1] in known | soon, f"{doc.name}: {line}"


def _slug(heading: str) -> str:
    """The anchor a Markdown heading gets on GitHub: lower case, punctuation dropped, spaces as '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


_CITE = re.compile(r"docs/([\w-]+\.md)(?:#([\w-]+))?")


def test_the_code_cites_sections_of_the_user_docs_that_exist():
    """Docstrings and comments cite ``docs/<file>.md#<section>``; each file and heading exists."""
    headings: dict[str, set[str]] = {}
    for md in (REPO / "docs").glob("*.md"):
        headings[md.name] = {_slug(line.lstrip("#")) for line in md.read_text(encoding="utf-8").splitlines()
                             if line.startswith("#")}
    cited = 0
    for py in [*sorted((REPO / "evolt_cli").rglob("*.py")), *sorted((REPO / "tests").glob("*.py"))]:
        text = py.read_text(encoding="utf-8")
        if py.name != "test_docs.py":
            for outside in OUTSIDE:
                assert outside not in text, (py, outside)
        for name, anchor in _CITE.findall(text):
            cited += 1
            assert name in headings, f"{py.relative_to(REPO)} cites missing docs/{name}"
            assert not anchor or anchor in headings[name], f"{py.relative_to(REPO)} cites missing docs/{name}#{anchor}"
    assert cited > 50  # the citations are there to be checked
