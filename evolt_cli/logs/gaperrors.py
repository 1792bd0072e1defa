"""Syntax errors in a log found from the fast reader's gaps, as Lark reading the whole text reports them.

:mod:`~evolt_cli.logs.fastread` reads the regular facts of a log itself and
leaves the rest (the *gaps*) to Lark.  When Lark finds a syntax error in the
gaps, the whole text used to be read by Lark again, to report exactly what
Lark reading the whole file reports: minutes and gigabytes for a large log
with one bad line.  :func:`whole_text_errors` gets the same errors and
clauses from the gaps alone, or says it cannot be sure (then the whole text
goes to Lark, as before).  Why it is exact is explained there.
"""

from __future__ import annotations

from bisect import bisect_right

from ..syntax.parser import MAX_ERRORS, parse_text_collect
from ..syntax.terms import Num, Struct

__all__ = ["whole_text_errors"]


def whole_text_errors(text: str, path: str, gaps: list, sentinel_text: str) -> tuple[tuple, list] | None:
    """``(clauses, errors)`` that Lark reading the whole text gives, from the gaps alone; None when unsure.

    A text with a syntax error used to be read by Lark whole (minutes for a
    large log with one bad line).  The gaps suffice, provided Lark reading
    the whole text is at the start of a clause at every fast fact: then it
    reads the fact as one clause and is at the start of a clause after it, as
    it is after blanks; its error recovery (which blanks a failed clause up
    to the next end or line that starts a clause, see
    :mod:`~evolt_cli.syntax.diagnose`) then blanks the same gap text in both
    texts, since a fast fact holds no quote, comment, ``.`` followed by
    layout or new clause start but its own end.  Between two fast facts with
    only layout or comments between them Lark stays at the start of a clause,
    so only the fact right after a gap is in doubt: it is replaced by the
    clause ``x(0).`` of the same extent (``sentinel_text``, made by
    :func:`~evolt_cli.logs.gaps.gap_text`).  If every
    such sentinel reads as its own clause, at its place, and no error points
    into one, the errors and clauses are those of the whole text (with the
    sentinels dropped and each error's source line taken from the real
    text); otherwise (also when Lark stops at its error limit, having
    dropped every clause) the caller reads the whole text with Lark, as before.
    """
    clauses, errors = parse_text_collect(sentinel_text, path)
    if len(errors) >= MAX_ERRORS:
        return None  # Lark gave up and dropped every clause: nothing shows where the sentinels went
    spans = {}
    for _index, _start, stop, at, fact_end in gaps:
        if fact_end is not None:  # the fact after the gap starts where the gap stops
            spans[at] = (at[0] + text.count("\n", stop, fact_end), fact_end)
    kept = []
    seen = 0
    for clause in clauses:
        pos = clause.pos
        if pos is not None and (pos.line, pos.column) in spans:
            if clause != _SENTINEL:
                return None
            seen += 1
        else:
            kept.append(clause)
    if seen != len(spans):  # a sentinel was blanked or swallowed (or the error limit dropped the clauses)
        return None
    starts = sorted(spans)
    for err in errors:
        if err.pos is None:
            return None
        here = (err.pos.line, err.pos.column)
        i = bisect_right(starts, here) - 1
        if i >= 0:
            last_line, fact_end = spans[starts[i]]
            end_col = fact_end - text.rfind("\n", 0, fact_end)
            if here < (last_line, end_col):
                return None  # the error points into a sentinel
    _source_lines(text, gaps, errors)
    return tuple(kept), errors


_SENTINEL = Struct("x", (Num(0),))


def _source_lines(text: str, gaps: list, errors: list) -> None:
    """Give each error the source line Lark reading the whole text would show.

    Lark shows the line of the text it was parsing, in which the clauses it
    recovered from are blanked; they all lie in gaps.  So the line is the
    real text's, with the gap text taken from the line Lark showed here
    (same offsets: the parsed text keeps every line and column).
    """
    wanted = sorted({e.pos.line for e in errors if getattr(e, "source_line", None) is not None})
    spans = {}
    line, offset = 1, 0
    for target in wanted:
        while line < target:
            nl = text.find("\n", offset)
            if nl < 0:
                break
            offset, line = nl + 1, line + 1
        stop = text.find("\n", offset)
        spans[target] = (offset, len(text) if stop < 0 else stop)
    starts = [g[1] for g in gaps]
    for err in errors:
        shown = getattr(err, "source_line", None)
        if shown is None or err.pos.line not in spans:
            continue
        a, b = spans[err.pos.line]
        real = list(text[a:b])
        for gi in range(max(0, bisect_right(starts, a) - 1), len(gaps)):
            _index, start, stop = gaps[gi][:3]
            if start >= b:
                break
            for k in range(max(a, start), min(b, stop)):
                real[k - a] = shown[k - a] if k - a < len(shown) else real[k - a]
        err.source_line = "".join(real)
