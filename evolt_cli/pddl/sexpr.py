"""The small reader for what the ``pddl`` package does not read: trajectories and plans.

**S-expressions** (trajectories, in the format N-SAM and SAM publish):
:func:`parse_sexprs` splits the text into tokens -- ``(``, ``)`` and maximal
runs of anything else, with ``;`` comments to the end of the line -- and
builds nested :class:`SList` / :class:`Sym` nodes with an explicit stack (no
recursion, so any depth of nesting reads).  A node keeps the number of its
token, and its :class:`~evolt_cli.errors.Pos` is worked out from it only when
a message asks (one scan of the text then), so reading costs a string split
and a node per token: a trajectory of a few MB reads in a fraction of a
second.  Symbols are lower-cased (PDDL is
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

import bisect
import math
import re
from dataclasses import dataclass

from ..collector import paused_gc
from ..errors import DataError, ParseError, Pos

# --------------------------------------------------------------------------
# S-expressions with positions
# --------------------------------------------------------------------------


class _Source:
    """One text that was read: finds the position of its ``k``-th token when a message needs one.

    The reader keeps only token numbers; the offsets are worked out on the
    first call (one scan with :data:`_TOKEN`), so a text that reads without
    an error never pays for its positions.
    """

    __slots__ = ("file", "text", "_starts", "_lines")

    def __init__(self, file: str, text: str) -> None:
        self.file, self.text = file, text
        self._starts: list[int] | None = None
        self._lines: list[int] = []

    def pos(self, k: int) -> Pos:
        if self._starts is None:
            self._starts = [m.start() for m in _TOKEN.finditer(self.text) if m.group()[0] != ";"]
            self._lines = [m.start() for m in re.finditer("\n", self.text)]
        start = self._starts[k]
        line = bisect.bisect_left(self._lines, start)  # newlines before the token
        line_start = self._lines[line - 1] + 1 if line else 0
        return Pos(self.file, line + 1, start - line_start + 1)


class Sym:
    """One symbol or number token (lower-cased); ``pos`` is where it stands."""

    __slots__ = ("text", "_src", "_k")

    def __init__(self, text: str, src: _Source, k: int) -> None:
        self.text, self._src, self._k = text, src, k

    @property
    def pos(self) -> Pos:
        return self._src.pos(self._k)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sym) and (self.text, self.pos) == (other.text, other.pos)

    def __hash__(self) -> int:
        return hash((self.text, self.pos))

    def __repr__(self) -> str:
        return f"Sym(text={self.text!r}, pos={self.pos!r})"


class SList:
    """A parenthesised list; ``pos`` is where its ``(`` is.

    The reader gives a list its words as plain strings (``raw``); the
    :class:`Sym` nodes of ``items`` are made on the first look, numbered from
    the list's own token on (a nested list knows where it ends).  So a list
    of words only (most of a trajectory) costs one object, and
    :meth:`words` gives its words without making any.
    """

    __slots__ = ("_raw", "_items", "_flat", "_src", "_k", "_end")

    def __init__(self, raw: tuple["str | SList", ...], src: _Source, k: int, end: int, flat: bool) -> None:
        self._raw, self._items, self._flat = raw, None, flat
        self._src, self._k, self._end = src, k, end

    @property
    def items(self) -> tuple["SExpr", ...]:
        items = self._items
        if items is None:
            items = self._items = _nodes(self._raw, self._src, self._k + 1)
        return items

    @property
    def pos(self) -> Pos:
        return self._src.pos(self._k)

    @property
    def parts(self) -> tuple["str | SList", ...]:
        """``items`` as the reader holds them: a word as its string, a list as its node (no node is made)."""
        return self._raw

    def head(self) -> str | None:
        first = self._raw[0] if self._raw else None
        return first if type(first) is str else None

    def words(self) -> tuple[str, ...] | None:
        """The list's words when it holds words only (no nested list), else None."""
        return self._raw if self._flat else None  # type: ignore[return-value]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SList) and (self.items, self.pos) == (other.items, other.pos)

    def __hash__(self) -> int:
        return hash((self.items, self.pos))

    def __repr__(self) -> str:
        return f"SList(items={self.items!r}, pos={self.pos!r})"


def _nodes(raw: tuple["str | SList", ...], src: _Source, first: int) -> tuple["SExpr", ...]:
    """``raw`` as nodes: a word becomes a :class:`Sym` of its token number (``first`` for ``raw[0]``)."""
    out: list[SExpr] = []
    k = first
    for r in raw:
        if type(r) is str:
            out.append(Sym(r, src, k))  # type: ignore[arg-type]
            k += 1
        else:
            out.append(r)  # type: ignore[arg-type]
            k = r._end + 1  # type: ignore[union-attr]
    return tuple(out)


SExpr = Sym | SList

_TOKEN = re.compile(r"\(|\)|;[^\n]*|[^\s();]+")  # whitespace between tokens is skipped


def _tokens(text: str) -> list[str]:
    """The tokens of ``text``, lower-cased, comments left out: ``(``, ``)`` and maximal runs of anything else.

    Without a ``;`` the text is split by ``str.split`` around padded
    parentheses (the same tokens as :data:`_TOKEN`: ``\\s`` is ``str.isspace``,
    and lower-casing never makes or removes a space, a parenthesis or a
    ``;``; a property test compares the two ways).
    """
    low = text.lower()
    if ";" not in low:
        return low.replace("(", " ( ").replace(")", " ) ").split()
    return [t for t in _TOKEN.findall(low) if t[0] != ";"]


def parse_sexprs(text: str, file: str) -> list[SExpr]:
    """Every top-level s-expression of ``text``.

    >>> [str(x.pos) for x in parse_sexprs("(a (b 1)) c", "f.pddl")]
    ['f.pddl:1:1', 'f.pddl:1:11']
    >>> parse_sexprs("(a", "f.pddl")
    Traceback (most recent call last):
    evolt_cli.errors.ParseError: f.pddl:1:1: this '(' is never closed

    One pass over the tokens with an explicit stack; a node keeps its token
    number, and its position is found from it only when asked for; the
    words of a list become nodes only when its ``items`` are looked at
    (:class:`SList`).  The
    collector is paused while the nodes are made (they hold no cycles, and
    its passes over a growing heap of young nodes cost more than the
    reading; :func:`~evolt_cli.collector.paused_gc`).
    """
    src = _Source(file, text)
    tokens = _tokens(text)
    stack: list[tuple[list, bool]] = []
    opened: list[int] = []
    items: list = []  # words (strings) and lists
    flat = True  # no list among ``items`` so far
    shared: dict[str, str] = {}  # one string per distinct symbol
    with paused_gc():
        for k, token in enumerate(tokens):
            if token == "(":
                stack.append((items, flat))
                opened.append(k)
                items, flat = [], True
            elif token == ")":
                if not stack:
                    raise ParseError("unexpected ')': no '(' is open here", src.pos(k), "remove it, or add the missing '('")
                node = SList(tuple(items), src, opened.pop(), k, flat)
                items, flat = stack.pop()
                items.append(node)
                flat = False
            else:
                items.append(shared.setdefault(token, token))
    if stack:
        raise ParseError("this '(' is never closed", src.pos(opened[-1]), "add the missing ')' (parentheses must balance)")
    return list(_nodes(tuple(items), src, 0))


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


_INTEGER = re.compile(r"[-+]?\d+")
_DECIMAL = re.compile(r"[-+]?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?")
_NUMBERS: dict[str, int | float | None] = {}  # literal -> value: a trajectory repeats its values
_NUMBERS_LIMIT = 65_536


def number(text: str) -> int | float | None:
    """A PDDL number literal as ``int`` or ``float``; ``None`` for a name, ``inf`` when it overflows a float."""
    try:
        return _NUMBERS[text]
    except KeyError:
        pass
    value = _number(text)
    if len(_NUMBERS) >= _NUMBERS_LIMIT:
        _NUMBERS.clear()
    _NUMBERS[text] = value
    return value


def _number(text: str) -> int | float | None:
    if _INTEGER.fullmatch(text):
        sign = "-" if text.startswith("-") else ""
        digits = text.lstrip("+-").lstrip("0")
        if len(digits) > 308:  # beyond any float, and beyond what int() reads from a text
            return math.inf
        return int(sign + (digits or "0"))  # leading zeros count towards int()'s digit limit
    if _DECIMAL.fullmatch(text):
        value = float(text)
        return value if math.isfinite(value) else math.inf
    return None


def _where(near: Pos | SExpr) -> Pos:
    """``near`` may be the node that lacks an item: its position is found only for the message."""
    return near if isinstance(near, Pos) else near.pos


def expected(what: str, got: SExpr | None, near: Pos | SExpr, hint: str | None = None) -> ParseError:
    if got is None:
        return ParseError(f"expected {what}, found the end of the list", _where(near), hint)
    return ParseError(f"expected {what}, found {sexpr_text(got, 40)!r}", got.pos, hint)


def slist(x: SExpr | None, what: str, near: Pos | SExpr, hint: str | None = None) -> SList:
    if not isinstance(x, SList):
        raise expected(what, x, near, hint)
    return x


def sym(x: SExpr | None, what: str, near: Pos | SExpr, hint: str | None = None) -> Sym:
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
