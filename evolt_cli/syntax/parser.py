"""Reading Prolog-syntax text into terms (docs/logs.md#syntax-of-every-file).

The grammar in ``grammar/evolt.lark`` is the single source of truth for the
syntax.  It is compiled once (``functools.cache``) into an LALR parser whose
transformer runs *inline*: every reduction builds a term at once, so no parse
tree is ever materialised and our own exceptions (for instance the nesting
limit) pass straight through Lark.  That machinery is in
:mod:`~evolt_cli.syntax.larkparse`, imported on the first parse: a run whose
logs take the fast reader and whose background knowledge is in the parse
cache (:mod:`~evolt_cli.syntax.parsecache`) never loads Lark at all.

Errors are where a parser earns its keep.  Lark reports *what* token it did not
expect; :mod:`~evolt_cli.syntax.diagnose` turns the usual mistakes into what
a user would call them -- a missing ``.``, an unbalanced bracket, an
unterminated quoted atom or block comment -- with the line, a caret and a
hint.  To report every error in a
file rather than the first, :func:`parse_text_collect` blanks out the clause
that failed (keeping line and column numbers intact) and parses again, up to
:data:`MAX_ERRORS` times.

What EVOLT reads, SWI-Prolog reads the same way (docs/logs.md#syntax-of-every-file); where the two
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

from pathlib import Path

from ..errors import ErrorList, EvoltError, ParseError
from .lexis import MAX_DEPTH, MAX_DIGITS, MAX_ERRORS, QUOTED
from .terms import Pos, Term

__all__ = ["MAX_DEPTH", "MAX_DIGITS", "MAX_ERRORS", "QUOTED", "parse_file", "parse_text", "parse_text_collect", "read_source"]


def parse_text_collect(text: str, file: str) -> tuple[tuple[Term, ...], list[EvoltError]]:
    """Parse ``text``, returning the clauses that parsed and every error found (Lark imported here, once)."""
    from .larkparse import parse_collect

    return parse_collect(text, file)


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
