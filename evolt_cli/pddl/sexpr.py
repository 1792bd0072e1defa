"""The small reader for what the ``pddl`` package does not read: trajectories and plans.

**S-expressions** (trajectories, in the format N-SAM and SAM publish):
:func:`parse_sexprs` splits the text into tokens -- ``(``, ``)`` and maximal
runs of anything else, with ``;`` comments to the end of the line -- and
builds nested :class:`SList` / :class:`Sym` nodes with an explicit stack (no
recursion, so any depth of nesting reads), each carrying its
:class:`~evolt_cli.errors.Pos`.  Symbols are lower-cased (PDDL is
case-insensitive).  A ``)`` without its ``(`` and a ``(`` never closed are
:class:`~evolt_cli.errors.ParseError`\\ s.  :func:`sexpr_text` prints a node
back, iteratively too.

**Plans** (:func:`read_plan`), as planners write them: one ``(name obj ...)``
step a line, optionally after ``N:`` (a step number or a time), optionally
followed by ``[duration]``; ``;`` starts a comment (``; cost = 4 (unit
cost)``).  Any other line is a located error.

**Numbers** (:func:`number`): a literal becomes an exact
:class:`~fractions.Fraction`-backed ``int`` or ``float`` as before; a literal
whose float is not finite (``1e999999``) is refused, located, instead of being
written as a number no EVOLT file can hold.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import DataError, ParseError, Pos

# --------------------------------------------------------------------------
# S-expressions with positions
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Sym:
    """One symbol or number token (lower-cased)."""

    text: str
    pos: Pos


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list; ``pos`` is where its ``(`` is."""

    items: tuple["SExpr", ...]
    pos: Pos

    def head(self) -> str | None:
        return self.items[0].text if self.items and isinstance(self.items[0], Sym) else None


SExpr = Sym | SList

_TOKEN = re.compile(r"\s+|;[^\n]*|\(|\)|[^\s();]+")


def parse_sexprs(text: str, file: str) -> list[SExpr]:
    """Every top-level s-expression of ``text``.

    >>> [str(x.pos) for x in parse_sexprs("(a (b 1)) c", "f.pddl")]
    ['f.pddl:1:1', 'f.pddl:1:11']
    >>> parse_sexprs("(a", "f.pddl")
    Traceback (most recent call last):
    evolt_cli.errors.ParseError: f.pddl:1:1: this '(' is never closed
    """
    stack: list[tuple[Pos, list[SExpr]]] = [(Pos(file, 1, 1), [])]
    line, line_start = 1, 0
    for match in _TOKEN.finditer(text):
        token, start = match.group(), match.start()
        pos = Pos(file, line, start - line_start + 1)
        if token[0].isspace() or token[0] == ";":
            newlines = token.count("\n")
            if newlines:
                line += newlines
                line_start = start + token.rindex("\n") + 1
        elif token == "(":
            stack.append((pos, []))
        elif token == ")":
            if len(stack) == 1:
                raise ParseError("unexpected ')': no '(' is open here", pos, "remove it, or add the missing '('")
            opened, items = stack.pop()
            stack[-1][1].append(SList(tuple(items), opened))
        else:
            stack[-1][1].append(Sym(token.lower(), pos))
    if len(stack) > 1:
        opened = stack[-1][0]
        raise ParseError("this '(' is never closed", opened, "add the missing ')' (parentheses must balance)")
    return stack[0][1]


def sexpr_text(x: SExpr, limit: int | None = None) -> str:
    """The s-expression as PDDL text, on one line (the first ``limit`` characters only, when given)."""
    out: list[str] = []
    size = 0
    todo: list[SExpr | str] = [x]
    while todo and (limit is None or size < limit):
        item = todo.pop()
        if isinstance(item, str):
            word = item
        elif isinstance(item, Sym):
            word = item.text
        else:
            word = "("
            todo.append(")")
            for i, child in enumerate(reversed(item.items)):
                todo.append(child)
                if i < len(item.items) - 1:
                    todo.append(" ")
        out.append(word)
        size += len(word)
    text = "".join(out)
    return text if limit is None else text[:limit]


def number(text: str) -> int | float | None:
    """A PDDL number literal as ``int`` or ``float``; ``None`` for a name, ``inf`` when it overflows a float."""
    if re.fullmatch(r"[-+]?\d+", text):
        digits = text.lstrip("+-").lstrip("0")
        if len(digits) > 308:  # beyond any float, and beyond what int() reads from a text
            return math.inf
        return int(text)
    if re.fullmatch(r"[-+]?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?", text):
        value = float(text)
        return value if math.isfinite(value) else math.inf
    return None


def expected(what: str, got: SExpr | None, near: Pos, hint: str | None = None) -> ParseError:
    if got is None:
        return ParseError(f"expected {what}, found the end of the list", near, hint)
    return ParseError(f"expected {what}, found {sexpr_text(got, 40)!r}", got.pos, hint)


def slist(x: SExpr | None, what: str, near: Pos, hint: str | None = None) -> SList:
    if not isinstance(x, SList):
        raise expected(what, x, near, hint)
    return x


def sym(x: SExpr | None, what: str, near: Pos, hint: str | None = None) -> Sym:
    if not isinstance(x, Sym):
        raise expected(what, x, near, hint)
    return x




# --------------------------------------------------------------------------
# Plans
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class PlanStep:
    """One step of a plan: the action's name and objects, where its ``(`` stands and where each word does."""

    name: str
    args: tuple[str, ...]
    pos: Pos
    arg_pos: tuple[Pos, ...]
    name_pos: Pos


_STEP = re.compile(r"\s*(?:[0-9.]+\s*:\s*)?\((?P<body>[^();]*)\)\s*(?:\[[0-9.]*\])?\s*\Z")
_WORD = re.compile(r"[^\s()]+")


def read_plan(text: str, file: str) -> list[PlanStep]:
    """The steps of a plan file (module docstring); a line that is no step is a located error."""
    steps = []
    for number_, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0]
        if not line.strip():
            continue
        m = _STEP.match(line)
        if m is None:
            column = len(line) - len(line.lstrip()) + 1
            raise DataError(
                f"cannot read this plan line: {line.strip()[:40]!r}",
                Pos(file, number_, column),
                "a plan has one step a line, (name obj ...), optionally after 'N:'; ';' starts a comment",
            )
        start = m.start("body")
        words = [(w.group().lower(), Pos(file, number_, start + w.start() + 1)) for w in _WORD.finditer(m.group("body"))]
        paren = Pos(file, number_, start)
        if not words:
            raise DataError("an empty step ()", paren, "write (name obj ...)")
        (name, name_pos), *rest = words
        steps.append(PlanStep(name, tuple(w for w, _ in rest), paren, tuple(p for _, p in rest), name_pos))
    return steps
