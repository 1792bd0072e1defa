"""One exception family for everything a user can get wrong.

Every error EVOLT reports to a user is an :class:`EvoltError` carrying where it
happened (file, line, column), a message, and optionally a hint and related
locations ("first defined here").  Only ``cli.py`` turns these into output and
exit codes; the library raises, it never prints.

:func:`format_error` renders the GCC-style report the CLI shows::

    data/robot/states.pl:3:12: error: unknown type 'dst'
        [r_pos, 3:dst],
                  ^
    hint: did you mean 'dist'?
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class Pos:
    """Where a term starts: file name, 1-based line and column."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        if self.line <= 0:  # the whole file (it cannot be read, say)
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


@dataclass
class Related:
    """A second place an error refers to ("first written here")."""

    pos: Pos
    message: str


class EvoltError(Exception):
    """Root of every user-facing error."""

    kind = "error"

    def __init__(
        self,
        message: str,
        pos: Pos | None = None,
        hint: str | None = None,
        related: tuple[Related, ...] = (),
        source_line: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.pos = pos
        self.hint = hint
        self.related = tuple(related)
        self.source_line = source_line

    @property
    def file(self) -> str | None:
        return self.pos.file if self.pos else None

    @property
    def line(self) -> int | None:
        return self.pos.line if self.pos else None

    @property
    def column(self) -> int | None:
        return self.pos.column if self.pos else None

    def __str__(self) -> str:
        where = f"{self.pos}: " if self.pos else ""
        return f"{where}{self.message}"


class ParseError(EvoltError):
    """The text is not valid EVOLT/Prolog syntax."""


class BKError(EvoltError):
    """Background knowledge is malformed or fails while being evaluated."""


class DataError(EvoltError):
    """Logged states or actions are inconsistent (types, keys, time stamps)."""


class UsageError(EvoltError):
    """The command line asks for something that cannot be done."""


class ErrorList(EvoltError):
    """Several independent errors, reported together (``evolt check``)."""

    def __init__(self, errors: list[EvoltError]) -> None:
        first = errors[0]
        super().__init__(first.message, first.pos, first.hint, first.related)
        self.errors = list(errors)

    def __str__(self) -> str:
        return "\n".join(str(e) for e in self.errors)


def flatten(error: EvoltError) -> list[EvoltError]:
    if isinstance(error, ErrorList):
        out: list[EvoltError] = []
        for e in error.errors:
            out.extend(flatten(e))
        return out
    return [error]


@dataclass
class SourceCache:
    """Reads source lines lazily to show the offending line under an error."""

    _lines: dict[str, list[str]] = field(default_factory=dict)

    def line(self, file: str, lineno: int) -> str | None:
        if file not in self._lines:
            try:
                with open(file, "rb") as fh:
                    text = fh.read().decode("utf-8", errors="replace")
                self._lines[file] = text.splitlines()
            except OSError:
                self._lines[file] = []
        lines = self._lines[file]
        if 1 <= lineno <= len(lines):
            return lines[lineno - 1]
        return None


def format_error(error: EvoltError, sources: SourceCache | None = None) -> str:
    """Render one error as ``file:line:col: error: message``, line, caret, hint."""
    sources = sources or SourceCache()
    out = []
    where = f"{error.pos}: " if error.pos else "evolt: "
    out.append(f"{where}{error.kind}: {error.message}")
    if error.pos:
        text = error.source_line
        if text is None:
            text = sources.line(error.pos.file, error.pos.line)
        if text is not None:
            text = text.replace("\t", " ")
            if len(text) > 200:  # keep huge one-line files readable
                start = max(0, error.pos.column - 100)
                shown = text[start : start + 200]
                caret_col = error.pos.column - start
            else:
                shown = text
                caret_col = error.pos.column
            out.append(f"    {shown}")
            out.append("    " + " " * max(0, caret_col - 1) + "^")
    for rel in error.related:
        out.append(f"{rel.pos}: note: {rel.message}")
    if error.hint:
        out.append(f"hint: {error.hint}")
    return "\n".join(out)
