"""The Lark side of reading text: the grammar's parser, its transformer, error recovery.

:mod:`~evolt_cli.syntax.parser` is the public face of reading; this module
holds everything that needs Lark, so that importing the parser costs nothing
until text must really be parsed (a log read by the fast reader, background
knowledge found in the parse cache, a theory written: none needs Lark).

The grammar is compiled once per process (``functools.cache``) into an LALR
parser whose transformer runs *inline*: every reduction builds a term at
once.  :func:`parse_collect` reports every error in a text by blanking out
the clause that failed and parsing again.
"""

from __future__ import annotations

import functools
import math
import sys
import threading

from lark import Lark, Token, Transformer, v_args
from lark import __version__ as lark_version
from lark.exceptions import UnexpectedInput

from .. import resources
from ..errors import EvoltError, ParseError
from .diagnose import END_RE, MISSING_END, blank, clause_start, recovery_point, source_line, to_error
from .lexis import MAX_DEPTH, MAX_DIGITS, MAX_ERRORS, OPWORDS, BadEscape, unquote
from .terms import NIL, QUOTED_NIL, Atom, Num, Pos, Struct, Term, Var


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
        name = self._name(tok)
        if name == "[]":  # an atom, not the empty list (SWI-Prolog 7)
            name = QUOTED_NIL
        elif name == QUOTED_NIL:
            raise ParseError("this atom's name is the one EVOLT keeps for '[]'", self._pos(tok), "rename it")
        return Atom(name, self._pos(tok))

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



def parse_collect(text: str, file: str) -> tuple[tuple[Term, ...], list[EvoltError]]:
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
