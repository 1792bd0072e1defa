"""The fast reader's lexicon: recognising values and entries without Lark.

:mod:`~evolt_cli.logs.fastread` finds fact candidates in a log's text; this
module says what their pieces mean.  The patterns are the grammar's
terminals restricted to ASCII (numbers, plain atoms, layout, ``END``), and a
:class:`Recogniser` turns the text of a component, an entry, an entries list
or a parameter list into validated :class:`~evolt_cli.knowledge.types.Value` s
-- or says ``None`` at the least doubt, which sends the fact to Lark.

Robot logs repeat the same few component texts millions of times, so every
recognition is cached by its text in bounded dictionaries (:func:`remember`),
and the frozen records are built by :func:`builder`, which sets their slots
directly.
"""

from __future__ import annotations

import dataclasses
import math
import re
from array import array
from itertools import accumulate, repeat
from operator import add
from typing import TYPE_CHECKING, Any

from ..syntax.lexis import END as LEXIS_END
from ..syntax.parser import MAX_DIGITS
from ..syntax.printer import term_to_text
from ..syntax.terms import NIL, Atom, Num, Pos, Struct, Term
from ..knowledge.types import Value

from .records import Entry, Layout, OneALine

if TYPE_CHECKING:  # pragma: no cover
    from .records import Reader

# -- lexical pieces (the grammar's terminals, restricted to ASCII) -----------

WS = r"[ \t\r\n]*"
NUM = r"-?(?:[0-9]+\.[0-9]+(?:[eE][+-]?[0-9]+)?|[0-9]+[eE][+-]?[0-9]+|[0-9]+)"
ATOM = r"[a-z][A-Za-z0-9_]*"
# A quoted atom with nothing to unescape: PDDL names such as 'pkg-at' or 'truck-1' (issue 26: logs
# from `evolt import pddl` went to Lark whole).  Letters, digits, '_' and '-' only, so it holds no
# quote, escape, bracket, comment or '.', and stands for the name between its quotes.
QATOM = r"'[A-Za-z0-9_\-]+'"
NAME = rf"(?:{ATOM}|{QATOM})"
SCALAR = rf"(?:{NUM}|{NAME})"
END = LEXIS_END

# Words the grammar also knows as operators: left to Lark.
OPWORDS = frozenset({"is", "mod", "rem"})

# One state_spec entry: '[' name ... ']' with at most one level of brackets
# inside, then ',' (another entry follows) or ']' (the list ends).  Its text
# is checked strictly (and cached) by Recogniser.entry.
_ENTRY = re.compile(
    rf"{WS}(\[{WS}({NAME})[^\[\]]*(?:\[[^\[\]]*\][^\[\]]*)*\]){WS}([,\]])"
)
_ENTRY_NAME = re.compile(rf"\[{WS}({NAME}){WS},")
# The text _ENTRY's first group takes: one entry, '[' to its ']'.
_ENTRY_TEXT = re.compile(rf"\[{WS}{NAME}[^\[\]]*(?:\[[^\[\]]*\][^\[\]]*)*\]")
_INDENT = re.compile(r"\n([ \t]*)\[")

ONE_A_LINE = True
"""Split a body written one entry a line, or all on one line, at once (:meth:`Recogniser.one_a_line`,
:meth:`Recogniser.one_line`); False: entry by entry (tests)."""

# One component: number | atom | flat list, optional :type, then ',' or ']'.
_COMP = re.compile(
    rf"{WS}(?:({NUM})|({NAME})|\[{WS}({SCALAR}(?:{WS},{WS}{SCALAR})*){WS}\])"
    rf"(?:{WS}:{WS}({ATOM}))?{WS}([,\]])"
)
_SCALAR_ITEM = re.compile(rf"{WS}(?:({NUM})|({NAME})){WS}(?:,|$)")


def name_of(text: str) -> str:
    """The atom a :data:`NAME` match stands for (a quoted one holds nothing to unescape)."""
    return text[1:-1] if text[0] == "'" else text

_BLANK = re.compile(r"[ \t\r\n]*\Z")

_CACHE_LIMIT = 200_000


def remember(cache: dict, key: Any, value: Any) -> Any:
    """Store ``value`` under ``key`` in a bounded cache (emptied when it grows too large); return it."""
    if len(cache) > _CACHE_LIMIT:
        cache.clear()
    cache[key] = value
    return value


def builder(cls):
    """A constructor for a frozen, slotted dataclass that skips its ``__init__``.

    Frozen dataclasses set every field through ``object.__setattr__``; setting
    the slots directly builds the very same object about twice as fast.  Used
    only when the class is plain data (slots, no ``__post_init__``); otherwise
    the class itself is returned.
    """
    if not dataclasses.is_dataclass(cls) or hasattr(cls, "__post_init__") or not hasattr(cls, "__slots__"):
        return cls
    names = [f.name for f in dataclasses.fields(cls)]
    if any(f.init is False for f in dataclasses.fields(cls)):
        return cls
    scope: dict = {"_new": object.__new__, "_cls": cls}
    params = []
    for i, f in enumerate(dataclasses.fields(cls)):
        scope[f"_set{i}"] = cls.__dict__[f.name].__set__
        if f.default is not dataclasses.MISSING:
            scope[f"_default{i}"] = f.default
            params.append(f"{f.name}=_default{i}")
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            return cls
        else:
            params.append(f.name)
    body = "".join(f"    _set{i}(o, {n})\n" for i, n in enumerate(names))
    exec(f"def build({', '.join(params)}):\n    o = _new(_cls)\n{body}    return o\n", scope)  # noqa: S102
    return scope["build"]


make_pos = builder(Pos)
make_entry = builder(Entry)


LIST_POS_AT_BRACKET = True
"""Where the grammar's reader places a list: at its '[' (``larkparse._ToTerms.list``), not at its first element.

An entry's position is its list's position.  This is a fact of our own
transformer, stated here so that reading a log never needs Lark;
``tests/test_fastread.py`` asks Lark and fails if the two disagree."""


def number(text: str) -> Num:
    """The number a NUM match stands for; ValueError where the grammar's reader refuses it.

    Both readers share one limit (:data:`~evolt_cli.syntax.parser.MAX_DIGITS`)
    and both refuse a float that overflows, so the caller leaves such a fact
    to Lark, which reports the located error.
    """
    if "." in text or "e" in text or "E" in text:
        value = float(text)
        if math.isinf(value):
            raise ValueError("float overflow")
        return Num(value)
    if len(text) - text.startswith("-") > MAX_DIGITS:
        raise ValueError("too many digits")
    return Num(int(text))


class Recogniser:
    """Recognises the pieces of fast facts for one reader's types (caches by text); no side effect on the reader."""

    def __init__(self, reader: "Reader") -> None:
        self.reader = reader
        self.types = reader.types
        self.types_cache: dict[str, str | None] = {}
        self.values: dict[str, Value | None] = {}
        self.kv_values: dict[str, Value | None] = {}
        self.entries: dict[str, tuple | None] = {}
        self.bodies: dict[str, tuple | None] = {}
        self.body_chars: dict[str, int] = {"spent": 0}  # characters of the bodies remembered (fastread.BODY_CHARS)
        self.params_cache: dict[str, tuple | None] = {}
        self.episodes: dict[str, str] = {}

    # -- values --------------------------------------------------------------
    def type_of(self, name: str) -> str | None:
        try:
            return self.types_cache[name]
        except KeyError:
            pass
        types = self.types
        resolved = types.resolve(name)
        if resolved is None or not types.is_type(name) or name in OPWORDS:
            resolved = None
        self.types_cache[name] = resolved
        return resolved

    def value(self, num: str | None, atom: str | None, items: str | None, type_name: str | None) -> Value | None:
        """A validated component, or None when Lark must have a look."""
        try:
            if num is not None:
                content: Term = number(num)
                default = "num"
            elif atom is not None:
                if atom in OPWORDS:  # bare: an operator to the grammar ('is' quoted is a plain atom)
                    return None
                content = Atom(name_of(atom))
                default = "obj"
            else:
                terms = []
                for m in _SCALAR_ITEM.finditer(items):  # type: ignore[arg-type]
                    if m.group(1) is not None:
                        terms.append(number(m.group(1)))
                    elif m.group(2) in OPWORDS:
                        return None
                    else:
                        terms.append(Atom(name_of(m.group(2))))
                content = NIL
                for t in reversed(terms):
                    content = Struct("[|]", (t, content))
                default = None
        except ValueError:
            return None
        if type_name is None:
            type_name = default
            if type_name is None:
                return None  # an untyped list: Lark says it has no type
        resolved = self.type_of(type_name)
        if resolved is None:
            return None
        try:
            normal = self.types.validate(content, resolved)
        except ValueError:
            return None
        return Value(normal, resolved)

    def components(self, text: str, start: int, stop: int) -> tuple | None:
        """Components ``C, C, ... ]`` from ``start``; must end exactly at ``stop``."""
        values = []
        cache = self.values
        p = start
        while True:
            m = _COMP.match(text, p)
            if m is None:
                return None
            key = m.group()
            try:
                value = cache[key]
            except KeyError:
                value = remember(cache, key, self.value(m.group(1), m.group(2), m.group(3), m.group(4)))
            if value is None:
                return None
            values.append(value)
            p = m.end()
            if m.group(5) == "]":
                return tuple(values) if p == stop else None

    def entry(self, text: str) -> Entry | None:
        """The entry (without a position: one object for every snapshot that has this text) of one state_spec entry's text."""
        m = _ENTRY_NAME.match(text)
        if m is None or m.group(1) in OPWORDS:
            return None
        comps = self.components(text, m.end(), len(text))
        if comps is None:
            return None
        return make_entry(name_of(m.group(1)), comps)

    def body(self, body: str) -> tuple[tuple[Entry, ...], Layout] | None:
        """The entries of a state_spec list and where they lie, ``body`` being the text inside its brackets.

        Each entry is the one object for its text (:meth:`entry`); the
        :class:`~evolt_cli.logs.records.Layout` says, per entry, how many
        lines below the body's start its '[' is and at which column (on the
        body's first line: how many columns after the start).  Newlines are
        counted once each, so the work is linear in the body however many
        entries it has.
        """
        if _BLANK.match(body):
            return (), Layout(array("l"), array("l"))
        if ONE_A_LINE and LIST_POS_AT_BRACKET:
            found = self.one_a_line(body) if body[0] == "\n" else self.one_line(body)
            if found is not None:
                return found
        text = body + "]"
        stop = len(text)
        cache = self.entries
        group = 1 if LIST_POS_AT_BRACKET else 2  # where Lark puts the entry
        out = []
        lines = array("l")
        cols = array("l")
        p = 0
        dl = 0  # newlines before `seen`
        seen = 0
        last_nl = -1  # offset of the last newline before `seen`
        while True:
            em = _ENTRY.match(text, p)
            if em is None:
                return None
            etext = em.group(1)
            try:
                entry = cache[etext]
            except KeyError:
                entry = remember(cache, etext, self.entry(etext))
            if entry is None:
                return None
            off = em.start(group)
            nl = text.count("\n", seen, off)
            if nl:
                dl += nl
                last_nl = text.rfind("\n", seen, off)
            seen = off
            out.append(entry)
            lines.append(dl)
            cols.append(off - last_nl if dl else off)
            p = em.end()
            if em.group(3) == "]":
                return (tuple(out), Layout(lines, cols)) if p == stop else None

    def one_a_line(self, body: str) -> tuple[tuple[Entry, ...], Layout] | None:
        """:meth:`body` of a body written one entry a line, split in C; None: not so written, or any doubt.

        ``"\\n" I E1 ",\\n" I E2 ... En "\\n"``, ``I`` blanks (a planning
        log's snapshots: hundreds of entries, most of them seen before).  The
        body splits at ``",\\n" I``; if every piece is an entry text (``_ENTRY``
        takes exactly these pieces then, each followed by ``,`` or, the last,
        by the closing ``]``) of one line whose entry :meth:`entry` accepts, the entries are
        those :meth:`body` finds entry by entry, at lines 1, 2, ... of
        column ``len(I) + 1`` (:class:`~evolt_cli.logs.records.OneALine`).
        A piece seen before costs one dictionary look-up, in C.
        """
        if body[-1] != "\n":
            return None
        m = _INDENT.match(body)
        if m is None:
            return None
        pieces = body[m.end() - 1 : -1].split(",\n" + m.group(1))
        if body.count("\n") != len(pieces) + 1:
            return None  # an entry over several lines
        got = self.entries_of(pieces)
        return None if got is None else (got, OneALine(len(got), len(m.group(1)) + 1))

    def one_line(self, body: str) -> tuple[tuple[Entry, ...], Layout] | None:
        """:meth:`body` of a body written on one line, ``E1, E2, ..., En``; None: not so written, or any doubt.

        The entry texts are found in C (``_ENTRY_TEXT.findall``); if they
        tile the body with ``", "`` between them, ``_ENTRY`` takes exactly
        these pieces (see :meth:`one_a_line`), on the body's line at the
        offsets the pieces start at.
        """
        if "\n" in body:
            return None
        pieces = _ENTRY_TEXT.findall(body)
        if ", ".join(pieces) != body:
            return None
        got = self.entries_of(pieces)
        if got is None:
            return None
        cols = array("l", accumulate(map(add, map(len, pieces), repeat(2)), initial=0))
        cols.pop()
        return got, Layout(array("l", bytes(cols.itemsize * len(cols))), cols)

    def entries_of(self, pieces: list[str]) -> tuple[Entry, ...] | None:
        """The entries of entry texts (looked up in C; a new one recognised by :meth:`entry`); None at any doubt."""
        cache = self.entries
        got = list(map(cache.get, pieces))
        if not all(got):  # an entry is a true object: only None is false
            for i, piece in enumerate(pieces):
                if got[i] is None:
                    if piece in cache or _ENTRY_TEXT.fullmatch(piece) is None:
                        return None
                    entry = remember(cache, piece, self.entry(piece))
                    if entry is None:
                        return None
                    got[i] = entry
        return tuple(got)

    def params(self, text: str) -> tuple | None:
        if _BLANK.match(text):
            return ()
        return self.components(text + "]", 0, len(text) + 1)

    def episode_id(self, name: str) -> str:
        found = self.episodes.get(name)
        if found is None:
            found = self.episodes[name] = term_to_text(Atom(name))
        return found

