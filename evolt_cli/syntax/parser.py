"""Reading Prolog-syntax text into terms (SPEC section 1).

The grammar in ``grammar/evolt.lark`` is the single source of truth for the
syntax.  It is compiled once (``functools.cache``) into an LALR parser whose
transformer runs *inline*: every reduction builds a term at once, so no parse
tree is ever materialised and our own exceptions (for instance the nesting
limit) pass straight through Lark.

Errors are where a parser earns its keep.  Lark reports *what* token it did not
expect; :mod:`~evolt_cli.syntax.diagnose` turns the usual mistakes into what
a user would call them -- a missing ``.``, an unbalanced bracket, an
unterminated quoted atom or block comment -- with the line, a caret and a
hint.  To report every error in a
file rather than the first, :func:`parse_text_collect` blanks out the clause
that failed (keeping line and column numbers intact) and parses again, up to
:data:`MAX_ERRORS` times.

What EVOLT reads, SWI-Prolog reads the same way (SPEC 1); where the two
would differ EVOLT refuses with a located error.  So quoted atoms take SWI's
escapes (:func:`~evolt_cli.syntax.lexis.unquote`; an unknown escape such as
``\\q`` is an error); a name directly followed by ``(`` is a functor even
when it is a symbol (``-(1)^2`` is ``(-(1))^2``); a run of symbol characters is one token, so
``a=-1`` and ``1--1`` are refused (write ``a = -1``); a float that overflows
is an error; a byte-order mark at the start of a file is skipped.

Terms deeper than :data:`MAX_DEPTH` are refused while they are being built.
Lark's LALR parser keeps its stack in a list, so even 100 000 nested brackets
never reach Python's recursion limit, and everything downstream may safely
recurse over a term's structure.

>>> parse_text("p(X, [1, 2|T]) :- X = 3:dist.", "t.pl")[0]  # doctest: +ELLIPSIS
Struct(name=':-', args=(Struct(name='p', ...
>>> parse_text("q(-3, a-3).", "t.pl")[0].args
(Num(value=-3), Struct(name='-', args=(Atom(name='a'), Num(value=3))))
"""

from __future__ import annotations

import functools
import math
import sys
import threading
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark import __version__ as lark_version
from lark.exceptions import UnexpectedInput

from .. import resources
from ..errors import ErrorList, EvoltError, ParseError
from .diagnose import END_RE, MISSING_END, blank, clause_start, recovery_point, source_line, to_error
from .lexis import OPWORDS, QUOTED, BadEscape, unquote
from .terms import NIL, Atom, Num, Pos, Struct, Term, Var

__all__ = ["MAX_DEPTH", "MAX_DIGITS", "MAX_ERRORS", "QUOTED", "parse_file", "parse_text", "parse_text_collect", "read_source"]

MAX_DEPTH = 256
"""Deepest nesting of compound terms accepted (list tails do not count)."""

MAX_DIGITS = 4000
"""Longest integer literal accepted (CPython converts at most 4300 digits)."""

MAX_ERRORS = 50
"""Errors reported per file before giving up on it."""



def _depth(term: Term) -> int:
    return term.depth if isinstance(term, Struct) else 0


@v_args(inline=True)
class _ToTerms(Transformer):
    """One small method per grammar rule, each building a term."""

    def __init__(self) -> None:
        super().__init__()
        self.file = "<string>"
        self.anonymous = 0
        self.bare_opwords: set[int] = set()  # ids of atoms written as a bare is/mod/rem

    # -- helpers -----------------------------------------------------------
    def _pos(self, tok: Token) -> Pos:
        return Pos(self.file, tok.line, tok.column)

    def _struct(self, name: str, args: tuple[Term, ...], pos: Pos | None) -> Struct:
        depth = 1 + max(map(_depth, args), default=0)
        if depth > MAX_DEPTH:
            raise self._too_deep(pos)
        return Struct(name, args, pos, depth)

    @staticmethod
    def _too_deep(pos: Pos | None) -> ParseError:
        return ParseError(
            f"term nested more than {MAX_DEPTH} levels deep",
            pos,
            hint="EVOLT refuses absurdly deep terms; flatten the data",
        )

    # -- primaries ---------------------------------------------------------
    def number(self, tok: Token) -> Num:
        text = str(tok)
        value: int | float
        if "." in text or "e" in text or "E" in text:
            value = float(text)
            if math.isinf(value):
                raise ParseError(
                    "float overflow: the number is too large for a float",
                    self._pos(tok),
                    "floats go up to about 1.8e308",
                )
        elif len(text.lstrip("-")) > MAX_DIGITS:  # Python refuses to convert longer ones
            raise ParseError(
                f"integer with {len(text)} digits: more than EVOLT reads ({MAX_DIGITS})",
                self._pos(tok),
                "write it as a float (with a '.') if it really is that large",
            )
        else:
            value = int(text)
        return Num(value, self._pos(tok))

    def var(self, tok: Token) -> Var:
        if tok == "_":
            self.anonymous += 1
            return Var("_", -self.anonymous, self._pos(tok))
        return Var(str(tok), 0, self._pos(tok))

    def atom(self, tok: Token) -> Atom:
        atom = Atom(str(tok), self._pos(tok))
        if atom.name in OPWORDS:
            self.bare_opwords.add(id(atom))
        return atom

    def _name(self, tok: Token) -> str:
        try:
            return unquote(str(tok))
        except BadEscape as exc:
            pos = Pos(self.file, tok.line, tok.column + 1 + exc.offset)
            raise ParseError(
                str(exc), pos, "write a backslash as \\\\; known escapes: \\n \\t \\\\ \\' \\xHH\\"
            ) from None

    def qatom(self, tok: Token) -> Atom:
        return Atom(self._name(tok), self._pos(tok))

    def empty_list(self, lsqb: Token) -> Atom:
        return Atom("[]", self._pos(lsqb))

    def list(self, lsqb: Token, items: tuple[Term, ...], tail: Term = NIL) -> Term:
        pos = self._pos(lsqb)
        result = tail
        for i in range(len(items) - 1, -1, -1):
            item = items[i]
            depth = max(1 + _depth(item), _depth(result))
            if depth > MAX_DEPTH:
                raise self._too_deep(pos)
            # the whole list starts at its '[' (where a caret should point)
            result = Struct("[|]", (item, result), pos if i == 0 else item.pos or pos, depth)
        return result

    def args(self, *items: Term) -> tuple[Term, ...]:
        return items

    def tail(self, term: Term) -> Term:
        return term

    def compound(self, name: Token, args: tuple[Term, ...]) -> Struct:
        return self._struct(str(name), args, self._pos(name))

    def qcompound(self, name: Token, args: tuple[Term, ...]) -> Struct:
        return self._struct(self._name(name), args, self._pos(name))

    def paren(self, term: Term) -> Term:
        self.bare_opwords.discard(id(term))  # - (mod) is fine
        return term

    # -- operators ---------------------------------------------------------
    def infix_op(self, left: Term, op: Token, right: Term) -> Struct:
        return self._struct(str(op), (left, right), left.pos)

    def prefix_op(self, op: Token, arg: Term) -> Struct:
        if op == "-" and id(arg) in self.bare_opwords:
            # SWI-Prolog: `- mod` could be the atom - before an infix mod
            raise ParseError(
                f"the operator {arg.name} cannot be the operand of prefix -",  # type: ignore[union-attr]
                self._pos(op),
                f"write - ({arg.name}) or -'{arg.name}'",  # type: ignore[union-attr]
            )
        return self._struct(str(op), (arg,), self._pos(op))

    def _binary(name: str):  # noqa: N805 - a tiny factory for the fixed operators
        def build(self, left: Term, *rest: Term) -> Struct:
            right = rest[-1]  # the operator's token, when it has a name, comes first
            return self._struct(name, (left, right), left.pos)

        return build

    op_disj = _binary(";")
    op_ifthen = _binary("->")
    op_conj = _binary(",")
    op_typed = _binary(":")
    rule = _binary(":-")

    def directive(self, neck: Token, body: Term) -> Struct:
        return self._struct(":-", (body,), body.pos)

    # -- clauses -----------------------------------------------------------
    def clause(self, term: Term, end: Token) -> Term:
        return term

    def start(self, *clauses: Term) -> tuple[Term, ...]:
        return clauses


@functools.cache
def _parser() -> tuple[Lark, _ToTerms]:
    transformer = _ToTerms()
    # cache: the parser built once (with the strict check) is kept in the user's own cache directory
    # (never a shared one: it is a pickle), so that a later process loads it in milliseconds instead
    # of building it again (about 0.3 s); Lark checks the file against the grammar and its version
    cache = resources.cache_file(f"grammar-lark{lark_version}-py{sys.version_info[0]}{sys.version_info[1]}.cache")
    options = dict(parser="lalr", strict=True, transformer=transformer, maybe_placeholders=False, cache=cache or False)
    if resources.in_package("grammar", "evolt.lark"):
        lark = Lark.open_from_package(resources.PACKAGE, "evolt.lark", ("grammar",), **options)
    else:
        lark = Lark.open(str(resources.resource_path("grammar", "evolt.lark")), **options)
    return lark, transformer


_LOCK = threading.Lock()


def _parse_once(text: str, file: str) -> tuple[Term, ...]:
    lark, transformer = _parser()
    with _LOCK:
        transformer.file = file
        transformer.anonymous = 0
        transformer.bare_opwords.clear()
        try:
            result = lark.parse(text)
        finally:
            transformer.bare_opwords.clear()
    return result if isinstance(result, tuple) else ()



def parse_text_collect(text: str, file: str) -> tuple[tuple[Term, ...], list[EvoltError]]:
    """Parse ``text``, returning the clauses that parsed and every error found."""
    errors: list[EvoltError] = []
    while True:
        try:
            return _parse_once(text, file), errors
        except ParseError as err:  # our own (nesting limit)
            if err.source_line is None and err.pos:
                err.source_line = source_line(text, err.pos.line)
            errors.append(err)
            offset = _offset_of(text, err.pos)
            lark_err = None
        except UnexpectedInput as err:
            errors.append(to_error(err, text, file))
            offset = err.pos_in_stream if err.pos_in_stream is not None else len(text)
            lark_err = err
        if len(errors) >= MAX_ERRORS:
            return (), errors
        start = clause_start(text, offset)
        stop = recovery_point(text, lark_err, offset) if lark_err else END_RE.search(text, offset)
        if lark_err is not None and errors[-1].message == MISSING_END and offset > start:
            stop = offset  # the clause that lacks its '.' ends where the next one starts
        if hasattr(stop, "end"):
            stop = stop.end()  # type: ignore[union-attr]
        if stop is None:
            text = blank(text, start, len(text))
        else:
            text = blank(text, start, stop)  # type: ignore[arg-type]


def _offset_of(text: str, pos: Pos | None) -> int:
    if pos is None:
        return 0
    offset = 0
    for _ in range(pos.line - 1):
        nl = text.find("\n", offset)
        if nl < 0:
            break
        offset = nl + 1
    return offset + pos.column - 1


def parse_text(text: str, file: str = "<string>") -> tuple[Term, ...]:
    """Parse ``text``; raise :class:`ParseError` (or :class:`ErrorList`)."""
    clauses, errors = parse_text_collect(text, file)
    if len(errors) == 1:
        raise errors[0]
    if errors:
        raise ErrorList(errors)
    return clauses


def read_source(path: str | Path) -> str:
    """The UTF-8 text of ``path`` (without a leading byte-order mark), or a located error saying why it cannot be read."""
    name = str(path)
    p = Path(path)
    if p.is_dir():
        raise ParseError("is a directory, not a file", Pos(name, 0, 0), "give the .pl files inside it")
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise ParseError("no such file", Pos(name, 0, 0)) from None
    except OSError as exc:
        raise ParseError(f"cannot read the file: {exc.strerror}", Pos(name, 0, 0)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        bad = data[exc.start : exc.start + 1].hex()
        shown = data.split(b"\n")[line - 1].decode("utf-8", errors="replace")
        raise ParseError(
            f"the file is not valid UTF-8 (byte 0x{bad})",
            Pos(name, line, col),
            "save the file as UTF-8",
            source_line=shown,
        ) from None
    # SWI-Prolog skips a byte-order mark at the start of a file; so do we
    return text[1:] if text.startswith("\ufeff") else text


def parse_file(path: str | Path) -> tuple[Term, ...]:
    """Read and parse one file."""
    return parse_text(read_source(path), str(path))
