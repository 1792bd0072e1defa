"""The lexical rules EVOLT shares with SWI-Prolog: quoted atoms and their escapes.

Two pieces of the syntax are easier to state in Python than in the grammar:

* :data:`QUOTED`, the quoted-atom token, also used by the light scanners that
  find clause boundaries (:mod:`~evolt_cli.syntax.diagnose`, the fast log
  reader); a test keeps it equal to the grammar's ``QATOM``;
* :func:`unquote`, the name such a token stands for: SWI-Prolog's escapes,
  and an error (:class:`BadEscape`, with its offset) for an escape SWI-Prolog
  refuses.
"""

from __future__ import annotations

import re

MAX_DEPTH = 256
"""Deepest nesting of compound terms accepted (list tails do not count)."""

MAX_DIGITS = 4000
"""Longest integer literal accepted (CPython converts at most 4300 digits)."""

MAX_ERRORS = 50
"""Errors reported per file before giving up on it."""

SYMBOL_CHARS = "+-*/\\^<>=~:.?@#&$"

QUOTED = r"'(?:[^'\\\n]|\\(?>x[0-9a-fA-F]+\\?|[0-7]+\\?|[^\n])|\\\n|'')*'"
"""A quoted atom token, exactly as the grammar's ``QATOM`` (a test keeps them equal).

An escape is one unit, so ``'\\x41\\'`` ends at its second quote: the hex
escape takes its closing backslash, as in SWI-Prolog."""

COMMENT_DEPTH = 4
"""Block comments nest, as in SWI-Prolog (``/* a /* b */ c */`` is one comment); this deep at most."""


def _nested_comment(depth: int) -> str:
    element = r"[^*/]|\*(?!/)|/(?!\*)"  # neither the start of "/*" nor of "*/"
    pattern = r"/\*(?:" + element + r")*\*/"
    for _ in range(depth - 1):
        pattern = r"/\*(?:" + element + "|" + pattern + r")*\*/"
    return pattern


BLOCK_COMMENT = _nested_comment(COMMENT_DEPTH)
"""A block comment token, exactly as the grammar's ``BLOCK_COMMENT`` (a test keeps them equal).

Every alternative starts with another character, so matching is linear."""

END = r"\.(?=\s|%|$)"
"""The end of a clause: ``.`` followed by layout, ``%`` or the end of the text.

Not by ``/*``: SWI-Prolog reads ``a./*c*/`` as an unfinished clause."""

_ESCAPES = {
    "a": "\a", "b": "\b", "f": "\f", "n": "\n", "r": "\r", "t": "\t", "v": "\v",
    "e": "\x1b", "s": " ", "\\": "\\", "'": "'", '"': '"', "`": "`", "\n": "",
}  # fmt: skip
_NUMERIC_ESCAPE = re.compile(r"x([0-9a-fA-F]+)\\?|([0-7]+)\\?|u([0-9a-fA-F]{4})|U([0-9a-fA-F]{8})")


class BadEscape(ValueError):
    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.offset = offset


def unquote(text: str) -> str:
    r"""The name a quoted atom token stands for, with SWI-Prolog's escapes.

    ``\a \b \f \n \r \t \v \e \s \\ \' \" \``` and ``\`` before a newline (the
    atom continues on the next line); ``\NNN\`` (octal) and ``\xHH\`` (hex, the
    closing ``\`` optional as in SWI-Prolog), ``\uXXXX`` and ``\UXXXXXXXX``.
    Any other escape raises :class:`BadEscape` with its offset in ``text``,
    as SWI-Prolog refuses it too.
    """
    body = text[1:-1]
    out = []
    i = 0
    n = len(body)
    while i < n:
        c = body[i]
        if c == "\\" and i + 1 < n:
            nxt = body[i + 1]
            simple = _ESCAPES.get(nxt)
            if simple is not None:
                out.append(simple)
                i += 2
                continue
            m = _NUMERIC_ESCAPE.match(body, i + 1)
            if m is None:
                raise BadEscape(f"unknown escape \\{nxt} in a quoted atom", i)
            digits = m[1] or m[2] or m[3] or m[4]
            code = int(digits, 8 if m[2] else 16)
            if code > 0x10FFFF or 0xD800 <= code <= 0xDFFF:
                raise BadEscape(f"\\{m.group()} is not a character code", i)
            out.append(chr(code))
            i = m.end()
        elif c == "'" and i + 1 < n and body[i + 1] == "'":
            out.append("'")
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


OPWORDS = frozenset({"is", "mod", "rem"})
