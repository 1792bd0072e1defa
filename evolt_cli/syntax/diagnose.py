"""Turning Lark's syntax errors into messages a user understands, and recovering.

Lark reports *what* token it did not expect; :func:`describe` turns the usual
mistakes into what a user would call them -- a missing ``.``, an unbalanced
bracket, an unterminated quoted atom or block comment, two operators glued
into one symbol token -- with the offset to point the caret at and a hint.

To report every error in a file, the parser blanks out the clause that failed
(:func:`blank`, keeping line and column numbers) from :func:`clause_start` to
:func:`recovery_point` and parses again.  Both use a light scanner that knows
quoted atoms, comments and numbers, so that a ``.`` inside them is not taken
for the end of a clause; every pattern matches a whole run at once, so the
scan is linear however long a digit run or a line is.
"""

from __future__ import annotations

import re

from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput

from ..errors import ParseError, Pos
from .lexis import BLOCK_COMMENT, END, QUOTED, SYMBOL_CHARS


END_RE = re.compile(END)


def line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    start = text.rfind("\n", 0, offset) + 1
    return line, offset - start + 1


def source_line(text: str, line: int) -> str:
    lines = text.split("\n")
    return lines[line - 1] if 0 < line <= len(lines) else ""


def _end_of_previous_token(text: str, offset: int) -> int:
    i = offset
    while i > 0 and text[i - 1].isspace():
        i -= 1
    return i


def describe(err: UnexpectedInput, text: str) -> tuple[str, int, str | None]:
    """Message, offset and hint for a Lark error."""
    offset = err.pos_in_stream if err.pos_in_stream is not None else len(text)
    rest = text[offset : offset + 2]
    if rest.startswith("'"):
        return "unterminated quoted atom", offset, "close it with ' on the same line"
    if rest.startswith("/*"):
        return "unterminated block comment", offset, "close it with */"
    if isinstance(err, UnexpectedCharacters):
        if rest.startswith('"'):
            return "double-quoted strings are not supported", offset, "write atoms in 'single quotes'"
        if rest.startswith("."):
            return (
                "'.' must be followed by whitespace to end a clause",
                offset,
                "put a space or a newline after the '.'",
            )
        char = text[offset] if offset < len(text) else ""
        run = _SYMBOL_RUN.match(text, offset)
        if run and len(run.group()) > 1:
            return (
                f"{run.group()!r} is one symbol token in Prolog, an operator EVOLT does not know",
                offset,
                "put a space between two operators, for example a = -1 rather than a=-1",
            )
        shown = repr(char) if char.isprintable() else f"U+{ord(char):04X}" if char else "end of file"
        return f"unexpected character {shown}", offset, None
    expected = set(getattr(err, "expected", ()) or ())
    token = getattr(err, "token", None)
    at_eof = isinstance(err, UnexpectedEOF) or (token is not None and token.type == "$END")
    if at_eof:
        offset = _end_of_previous_token(text, len(text))
    opened = _open_bracket(text, clause_start(text, offset), offset)
    if at_eof or (token is not None and token.type == "END"):
        if opened is not None:
            line, col = line_col(text, opened)
            return (
                f"missing {_MATCH[text[opened]]!r} before the end of the "
                + ("file" if at_eof else "clause"),
                offset,
                f"the {text[opened]!r} opened at line {line}, column {col} is never closed",
            )
        if at_eof and "END" in expected:
            return "missing '.' at the end of the last clause", offset, "end every clause with '.'"
        if at_eof:
            return "unexpected end of file in the middle of a clause", offset, None
        return "the clause ends too early", offset, "an operator or ',' is missing its right-hand side"
    assert token is not None
    if token.type in ("RPAR", "RSQB") and opened is None:
        return f"unbalanced {token.value!r}", offset, "this bracket closes nothing that is open here"
    if token.type in ("RPAR", "RSQB") and _MATCH[text[opened]] != token.value:
        line, col = line_col(text, opened)
        return (
            f"unbalanced {token.value!r}: the {text[opened]!r} opened at line {line}, column {col} is still open",
            offset,
            f"close the {text[opened]!r} with {_MATCH[text[opened]]!r} first",
        )
    if "END" in expected and opened is None:
        prev = _end_of_previous_token(text, offset)
        if text.count("\n", prev, offset):
            return MISSING_END, prev, "end every clause with '.'"
        return f"unexpected {token.value!r}: expected an operator, ',' or '.'", offset, None
    if opened is not None:
        line, col = line_col(text, opened)
        return (
            f"unexpected {token.value!r}",
            offset,
            f"the {text[opened]!r} opened at line {line}, column {col} is still open here",
        )
    return f"unexpected {token.value!r}", offset, None


_MATCH = {"(": ")", "[": "]"}
_SYMBOL_RUN = re.compile(f"[{re.escape(SYMBOL_CHARS)}]+")
MISSING_END = "missing '.' at the end of the clause"


def _open_bracket(text: str, start: int, stop: int) -> int | None:
    """Offset of the innermost bracket still open at ``stop``, if any."""
    stack: list[int] = []
    for match in _SCAN_RE.finditer(text, start, stop):
        chunk = match.group()
        if chunk[0] in "'%" or chunk.startswith("/*"):
            continue
        for i, c in enumerate(chunk):
            if c in "([":
                stack.append(match.start() + i)
            elif c in ")]" and stack:
                stack.pop()
    return stack[-1] if stack else None


def to_error(err: UnexpectedInput, text: str, file: str) -> ParseError:
    message, offset, hint = describe(err, text)
    line, col = line_col(text, offset)
    return ParseError(message, Pos(file, line, col), hint, source_line=source_line(text, line))


def blank(text: str, start: int, stop: int) -> str:
    """Replace ``text[start:stop]`` by spaces, keeping every newline."""
    return text[:start] + re.sub(r"[^\n]", " ", text[start:stop]) + text[stop:]


_SCAN_RE = re.compile(
    QUOTED + r"|%[^\n]*|" + BLOCK_COMMENT + r"|\d+(?:\.\d+)?|(?P<end>" + END + r")|[^'%/.\d]+|.",
    re.DOTALL,
)


def clause_start(text: str, offset: int) -> int:
    """Offset just after the last clause end before ``offset``.

    A light scanner that knows quoted atoms, comments and decimal numbers, so
    that a ``.`` inside them is not taken for the end of a clause.
    """
    start = 0
    for match in _SCAN_RE.finditer(text, 0, offset):
        if match.group("end"):
            start = match.end()
    return start


def recovery_point(text: str, err: UnexpectedInput, offset: int) -> int | None:
    if text.startswith("/*", offset):
        return None  # an unterminated comment swallows the rest of the file
    search_from = offset
    if text.startswith("'", offset):
        # The rest of the line is garbled; resume at the next line that starts
        # a clause in column 1 (a fact or rule name), else at the next end.
        newline = text.find("\n", offset)
        if newline < 0:
            return None
        match = END_RE.search(text, newline)
        fresh = _CLAUSE_START_RE.search(text, newline)
        if fresh and (match is None or fresh.start() < match.end()):
            return fresh.start() + 1
        return match.end() if match else None
    match = END_RE.search(text, search_from)
    return match.end() if match else None


_CLAUSE_START_RE = re.compile(r"\n(?=[a-z][A-Za-z0-9_]*(?:\(|\.\s|\s*:-)|:-)")

