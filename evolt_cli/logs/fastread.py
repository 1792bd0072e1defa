"""A fast reader for log files (issue 6): regular facts without Lark.

Lark reads a log at well under 1 MB/s; robot logs are tens of megabytes of
one very regular shape.  This module finds that shape with regular
expressions (the pieces are recognised by :mod:`~evolt_cli.logs.fastlex`)
and builds :class:`~evolt_cli.logs.records.Snapshot`,
:class:`~evolt_cli.logs.records.ActionFact` and episode markers directly,
without a parse tree and without a :class:`~evolt_cli.syntax.terms.Term` per
token.

The Lark grammar stays the single source of truth.  The fast path accepts a
fact only when it is sure the fact reads (and validates) without any problem;
everything else -- comments inside a fact, quoted atoms with more than
letters, digits, ``_`` and ``-`` in them, operators,
variables, a type error, an unknown type, odd layout, ANY doubt -- is left in
place as *gap* text, and all gap text of a file is parsed by Lark in one go,
with every fast fact blanked out (newlines kept, so every line and column
number is the one Lark would report for the whole file).  Lark's clauses are
then read by the ordinary :meth:`~evolt_cli.logs.records.Reader.read_fact` and merged with the fast
facts in file order, so episodes, order and error messages are exactly those
of the pure Lark path.

Why the merge is exact:

* a fast fact starts a line (only blanks before it) and ends in ``.``
  followed by layout, a comment or the end of the file -- the ``END`` token;
* the gap text before an accepted fact must be *closed*: a light scanner
  (the grammar's own regular expressions for layout, comments, quoted atoms
  and ``END``) sees nothing after the gap's last ``END`` but layout and
  comments, and no comment or quoted atom runs into the fact.  So Lark is at
  the start of a clause when it reaches the fact, in the whole file exactly as
  in the blanked text;
* if Lark reports a syntax error in the blanked text, the gaps are parsed
  again with a sentinel clause in place of each fact that follows a gap
  (:func:`~evolt_cli.logs.gaperrors.whole_text_errors`): when every sentinel
  reads as a clause of its own, Lark's error recovery went exactly as it
  goes in the whole file, and its errors and clauses are kept; at any doubt
  (or at the error limit) the whole file is read by Lark, so error recovery
  and the error limit behave exactly as they always did.

Most logs are written one fact a line by a program (``bench/gen.py``,
robots' loggers): ``state_spec(T, [...]).`` or ``action(N, T, [...]).`` with
one blank after each comma.  After a fact is accepted, the scan reads such
lines with one regular-expression match each (``_LINE``), as long as they
follow one another, with no search for candidates, no gap check and no line
counting; a line is taken only where the general path would take it and
build the same fact (its entries or parameters are recognised by the same
cached functions; no ``END`` inside the entries), else it is left to the
general path (``tests/test_fastlines.py`` compares the two).

A snapshot read by the fast path also carries its *shape*: the recognised
layout of its entries list, shared by every snapshot with the same text (see
:class:`~evolt_cli.logs.records.Snapshot`).

What the fast path builds differs from Lark's result in one invisible way:
the terms inside a :class:`~evolt_cli.knowledge.types.Value` carry no source position
(``pos`` is ``None``) and equal values are shared.  Positions are excluded
from term equality and nothing reads the position of a data value; the
positions that are reported -- of snapshots, actions and entries -- are
identical.

Shapes handled (layout ``[ \\t\\r\\n]`` allowed between tokens)::

    state_spec(T, [[name, C, ...], ...]).
    state(T, [name-V, name-V:type, ...]).
    action(name, T, [C, ...]).
    episode(name).

where ``T`` is a number and a component ``C`` (or a key-value ``V``) is a
number, a plain atom or a flat list of numbers and plain atoms, optionally
followed by ``:type`` with a plain atom type.  A name, or an atom among the
components, may also be a quoted atom of letters, digits, ``_`` and ``-``
(``'pkg-at'``, ``'truck-1'``: PDDL names), which stands for the name between
its quotes.
"""

from __future__ import annotations

import gc
import re
from typing import Callable

from ..syntax.lexis import BLOCK_COMMENT, QUOTED, SYMBOL_CHARS
from ..syntax.parser import parse_text_collect, read_source
from .gaperrors import whole_text_errors
from .gaps import gap_text, merge_facts
from .fastlex import ATOM, END, NAME, NUM, OPWORDS, SCALAR, WS, Recogniser, builder, make_pos, name_of, number, remember
from .records import DEFAULT_EPISODE, ActionFact, Entry, Reader, Snapshot

__all__ = ["read_text", "read_text_lark", "read_file"]


# A fact candidate: at the start of a line, only blanks before it.
_HEAD = re.compile(r"^[ \t]*(state_spec|action|episode|state)\(", re.M)

# state_spec( / state(  -> time, then the entries list.
_TIME_LIST = re.compile(rf"{WS}({NUM}){WS},{WS}\[")
_EMPTY_TAIL = re.compile(rf"{WS}\]{WS}\){END}")
_TAIL = re.compile(rf"{WS}\){END}")

# action( name, T, [ params ] ).
_ACTION = re.compile(
    rf"{WS}({NAME}){WS},{WS}({NUM}){WS},{WS}\[([^\[\]]*(?:\[[^\[\]]*\][^\[\]]*)*)\]{WS}\){END}"
)

# A key-value item of state/2: name - V [:type], then ',' or ']'.
_KV_ITEM = re.compile(
    rf"{WS}({NAME}){WS}-(?![{re.escape(SYMBOL_CHARS)}]){WS}(?:({NUM})|({NAME})|\[{WS}({SCALAR}(?:{WS},{WS}{SCALAR})*){WS}\])"
    rf"(?:{WS}:{WS}({ATOM}))?{WS}([,\]])"
)

# episode( name ).
_END_AT = re.compile(END)

_EPISODE = re.compile(rf"{WS}({NAME}){WS}\){END}")

# A whole fact on the next line, in the layout writers use (issue 26): ``\n`` right after the last fast
# fact's END, no blanks before the name, a natural-number time of at most 18 digits, at most one blank
# after each comma and nothing else between the tokens; a state_spec's entries and an action's
# parameters on that line.  One match (in C) reads such a line; :meth:`_Scan.scan` checks that it is
# what the general path would accept and build, and else leaves the line to the general path.
_LINE = re.compile(
    rf"\n(?:state_spec\(([0-9]{{1,18}}), ?\[([^\n]*)\]\)"
    rf"|action\(({NAME}), ?([0-9]{{1,18}}), ?\[([^\[\]\n]*(?:\[[^\[\]\n]*\][^\[\]\n]*)*)\]\)){END}"
)

LINES = True
"""Read facts in writers' layout a line at a time (``_LINE``); False: only the general path (tests)."""

# Gap text: layout only (the common case, no scanning needed).
_LAYOUT = re.compile(r"[ \t\f\r\n]*")

# The light scanner for gap text: the grammar's comment, quoted-atom and END
# terminals; everything else is "other".
_SYMBOLS_NO_SLASH = re.escape(SYMBOL_CHARS.replace("/", ""))
_GAP_TOKEN = re.compile(
    r"(?P<ws>[ \t\f\r\n]+)"
    r"|(?P<com>%[^\n]*)"
    rf"|(?P<bc>{BLOCK_COMMENT})"
    rf"|(?P<q>{QUOTED})"
    rf"|(?P<end>{END})"
    # a run of symbol characters is one token (`=..` before a line break is an atom, not an end);
    # a `/` starts no run where it opens a block comment
    rf"|(?:[{_SYMBOLS_NO_SLASH}]|/(?!\*))+"
    rf"|[^ \t\f\r\n%'{_SYMBOLS_NO_SLASH}/]+|.",
    re.S,
)


def _time_value(text: str) -> int | float:
    """A time stamp's number; ValueError when it is none the reader takes."""
    if text.isdigit() and len(text) <= 18:  # the common case: a plain natural number (within MAX_DIGITS)
        return int(text)
    return number(text).value


class _Scan(Recogniser):
    """One file's scan: fact candidates, accepted facts and the gaps between them."""

    def __init__(self, reader: Reader, text: str, path: str) -> None:
        super().__init__(reader)
        self.text = text
        self.path = path

    def shared_body(self, body: str) -> tuple | None:
        """``(layout, entries)`` of a state_spec body (:meth:`body`): one tuple of entries for every snapshot of it.

        The entries carry no position (a snapshot's ``at`` and the layout
        give it, :func:`~evolt_cli.logs.records.entry_pos`), and an entry is
        the one object for its text: most snapshots of a log repeat an
        earlier one's text, and then cost no entries at all, and a snapshot
        of a new text (a planning log's) shares every entry it repeats.
        """
        found = self.body(body)
        if found is None:
            return None
        entries, layout = found
        return layout, entries

    def remember_body(self, body: str) -> tuple | None:
        """:meth:`shared_body`, remembered for the snapshots to come; at most :data:`BODY_CHARS` characters of bodies are.

        A planning log's every snapshot is a new body of kilobytes: kept
        all, they would double the memory the text takes.
        """
        found = self.shared_body(body)
        spent = self.body_chars
        spent["spent"] = spent.get("spent", 0) + len(body)
        if spent["spent"] > BODY_CHARS:
            self.bodies.clear()
            spent["spent"] = len(body)
        return remember(self.bodies, body, found)

    def scan(self, episode: str = DEFAULT_EPISODE, progress: Callable[[int], None] | None = None):
        """Return ``(facts, gaps)`` or None when the whole file must go to Lark.

        ``facts``: Snapshot, ActionFact and episode ids (str), in file order.
        ``progress`` (if given) is told how many more characters were read,
        every :data:`PROGRESS_EVERY` of them.

        ``gaps``: ``(index_in_facts, start, stop, (stop_line, stop_col),
        fact_end)`` for every stretch of text Lark must read, ``fact_end``
        being where the fact after it ends (None after the last fact).
        """
        make_entry = builder(Entry)
        make_snapshot = builder(Snapshot)
        make_action = builder(ActionFact)
        text, path = self.text, self.path
        facts: list = []
        gaps: list = []
        gap_start = 0  # where the current gap began (end of the last fast fact)
        scan_pos = 0  # how far the gap scanner got
        closed = True  # the scanned gap text ends at a clause boundary
        significant = False  # the current gap holds more than layout/comments
        line = 1  # line number at offset `counted`
        counted = 0
        bodies = self.bodies
        params_cache = self.params_cache
        told = 0  # characters reported to `progress`
        tick = PROGRESS_EVERY if progress is not None else len(text) + 1
        line_match = _LINE.match if LINES else None
        append = facts.append
        head_search = _HEAD.search
        at_pos = 0  # where to look for the next candidate
        while True:
            head = head_search(text, at_pos)
            if head is None:
                break
            at_pos = head.end()
            s = head.start(1)
            if s >= tick:  # one comparison per fact when nobody watches
                progress(s - told)  # type: ignore[misc]
                told, tick = s, s + PROGRESS_EVERY
            if s < scan_pos:
                continue  # inside a comment or a rejected stretch already scanned
            # Is the gap before this candidate closed?
            if not (gap_start == s or _LAYOUT.fullmatch(text, gap_start, s)):
                p = max(scan_pos, gap_start)
                while p < s:
                    m = _GAP_TOKEN.match(text, p)
                    kind = m.lastgroup  # type: ignore[union-attr]
                    if kind == "end":
                        closed = True
                        significant = True
                    elif kind != "ws" and kind != "com" and kind != "bc":
                        closed = False
                        significant = True
                    p = m.end()  # type: ignore[union-attr]
                scan_pos = p
                if p > s or not closed:
                    continue
            # The candidate fact.
            kind = head.group(1)
            line += text.count("\n", counted, s)
            counted = s
            line_start = head.start()
            fact = None
            e = -1
            if kind == "state_spec" or kind == "state":
                m = _TIME_LIST.match(text, head.end())
                if m is None:
                    continue
                try:
                    time = _time_value(m.group(1))
                except ValueError:
                    continue
                p = m.end()
                entries: list | tuple = []
                shape = at = None
                if kind == "state_spec":
                    # The fact's END is the first one after p: searching for
                    # "])." instead could run into later facts (quadratic).
                    end = _END_AT.search(text, p)
                    if end is None:
                        continue
                    q = end.start() - 2
                    if q < p or text[q : q + 2] != "])":
                        continue
                    body = text[p:q]
                    try:
                        shared = bodies[body]
                    except KeyError:
                        shared = self.remember_body(body)
                    if shared is None:
                        continue
                    e = q + 3
                    hl = text.count("\n", s, p)  # layout before the '[' may span lines
                    if hl:
                        at = (path, line + hl, p - text.rfind("\n", s, p))
                    else:
                        at = (path, line, p - line_start + 1)
                    shape, entries = shared  # the entries of every snapshot of this text, without positions
                elif _EMPTY_TAIL.match(text, p) is not None:
                    e = _EMPTY_TAIL.match(text, p).end()  # type: ignore[union-attr]
                else:  # state/2, key-value entries
                    cur_line, cur_start, cur_off = line, line_start, s
                    ok = True
                    values = self.kv_values
                    while True:
                        km = _KV_ITEM.match(text, p)
                        if km is None or km.group(1) in OPWORDS:
                            ok = False
                            break
                        key = km.group()[km.end(1) - km.start() :]
                        try:
                            value = values[key]
                        except KeyError:
                            value = remember(values, key, self.value(km.group(2), km.group(3), km.group(4), km.group(5)))
                        if value is None:
                            ok = False
                            break
                        off = km.start(1)
                        nl = text.count("\n", cur_off, off)
                        if nl:
                            cur_line += nl
                            cur_start = text.rfind("\n", cur_off, off) + 1
                        cur_off = off
                        entries.append(make_entry(name_of(km.group(1)), (value,), make_pos(path, cur_line, off - cur_start + 1)))
                        p = km.end()
                        if km.group(6) == "]":
                            break
                    if not ok:
                        continue
                    tm = _TAIL.match(text, p)
                    if tm is None:
                        continue
                    e = tm.end()
                fact = make_snapshot(episode, time, tuple(entries), make_pos(path, line, s - line_start + 1), shape, at)
            elif kind == "action":
                m = _ACTION.match(text, head.end())
                if m is None or m.group(1) in OPWORDS:
                    continue
                ptext = m.group(3)
                try:
                    params = params_cache[ptext]
                except KeyError:
                    params = remember(params_cache, ptext, self.params(ptext))
                if params is None:
                    continue
                try:
                    time = _time_value(m.group(2))
                except ValueError:
                    continue
                e = m.end()
                fact = make_action(name_of(m.group(1)), episode, time, params, make_pos(path, line, s - line_start + 1))
            else:  # episode
                m = _EPISODE.match(text, head.end())
                if m is None or m.group(1) in OPWORDS:
                    continue
                e = m.end()
                fact = episode = self.episode_id(name_of(m.group(1)))
            # Accepted: close the gap before it.
            if significant:
                gaps.append((len(facts), gap_start, s, (line, s - line_start + 1), e))
            facts.append(fact)
            gap_start = scan_pos = at_pos = e
            closed = True
            significant = False
            if line_match is None:
                continue
            # The lines that follow in writers' layout: the gap before each is its "\n", closed; each
            # such fact is one line (no newline in it), so `line` counts one per fact.
            line += text.count("\n", counted, e)
            while True:
                m = line_match(text, e)
                if m is None:
                    break
                s = e + 1
                t, body, name, a_time, ptext = m.groups()
                if t is not None:  # state_spec
                    try:
                        shared = bodies[body]
                    except KeyError:
                        # the general path takes text up to the first END as the fact: none in the body
                        if _END_AT.search(text, m.start(2)).start() != m.end() - 1:  # type: ignore[union-attr]
                            break
                        shared = self.remember_body(body)
                    if shared is None:
                        break
                    line += 1
                    shape, entries = shared
                    fact = make_snapshot(
                        episode, int(t), entries, make_pos(path, line, 1), shape, (path, line, m.start(2) - e)
                    )
                else:  # action
                    if name in OPWORDS:
                        break
                    try:
                        params = params_cache[ptext]
                    except KeyError:
                        params = remember(params_cache, ptext, self.params(ptext))
                    if params is None:
                        break
                    line += 1
                    fact = make_action(name_of(name), episode, int(a_time), params, make_pos(path, line, 1))
                if s >= tick:
                    progress(s - told)  # type: ignore[misc]
                    told, tick = s, s + PROGRESS_EVERY
                append(fact)
                e = m.end()
            counted = e  # on the line of the last fact read
            gap_start = scan_pos = at_pos = e
        # The text after the last fast fact.
        n = len(text)
        if gap_start < n and not _LAYOUT.fullmatch(text, gap_start, n):
            p = max(scan_pos, gap_start)
            while p < n:
                m = _GAP_TOKEN.match(text, p)
                if m.lastgroup not in ("ws", "com", "bc"):  # type: ignore[union-attr]
                    significant = True
                    break
                p = m.end()  # type: ignore[union-attr]
            if significant:
                last = line + text.count("\n", counted, n)
                gaps.append((len(facts), gap_start, n, (last, n - (text.rfind("\n", 0, n) + 1) + 1), None))
        return facts, gaps


def read_text_lark(reader: Reader, text: str, path: str, episode: str = DEFAULT_EPISODE) -> str:
    """The pure Lark path: parse the whole text, read every clause; return the episode in force at its end."""
    clauses, errors = parse_text_collect(text, path)
    reader.errors.extend(errors)
    return reader.read_clauses(clauses, episode)


LEXICON_CACHES = ("types_cache", "values", "kv_values", "entries", "bodies", "body_chars", "params_cache", "episodes")
"""The recognition caches of a scan (:class:`~evolt_cli.logs.fastlex.Recogniser`) a ``lexicon`` carries."""


BODY_CHARS = 8 << 20
"""Characters of state_spec bodies a scan remembers (then it forgets them all at once)."""

PROGRESS_EVERY = 1 << 20
"""Characters between two reports to a reader's ``progress`` (a bar's percentage from the first second)."""


def read_text(
    reader: Reader,
    text: str,
    path: str,
    episode: str = DEFAULT_EPISODE,
    lexicon: dict | None = None,
    progress: Callable[[int], None] | None = None,
) -> str:
    """Read one file's text into ``reader``: fast where sure, Lark elsewhere.

    The text starts in ``episode`` (a chunk of a streamed file starts in the
    episode the previous chunk ended in); returns the episode in force at the
    end of the text, wherever its last marker stands.

    ``lexicon`` (a dict the caller keeps, empty at first) carries the scan's
    recognition caches from one text to the next, for the same types: the
    chunks of a streamed file then share equal values and entry layouts as
    one whole file does.  The caller bounds it (each cache is bounded too).
    ``progress`` is told the characters read as the scan goes (not all of
    them: the caller knows the size).
    """
    fast = _Scan(reader, text, path)
    if lexicon is not None:
        for name in LEXICON_CACHES:
            setattr(fast, name, lexicon.setdefault(name, getattr(fast, name)))
    was = gc.isenabled()
    gc.disable()  # millions of small acyclic records: collections would walk them again and again
    try:
        facts, gaps = fast.scan(episode, progress)
    finally:
        if was:
            gc.enable()
    clauses: tuple = ()
    if gaps:
        clauses, errors = parse_text_collect(gap_text(text, gaps), path)
        if errors:
            found = whole_text_errors(text, path, gaps, gap_text(text, gaps, sentinels=True))
            if found is None:
                return read_text_lark(reader, text, path, episode)
            clauses, errors = found
            reader.errors.extend(errors)
        if any(c.pos is None for c in clauses):
            return read_text_lark(reader, text, path, episode)
    return merge_facts(reader, facts, gaps, clauses, episode)


def read_file(path: str, types=None) -> list:
    """Read one log file (with ``types``, default the standard ones) and return its facts, in file order.

    The entry point ``make bench`` times: the same work ``evolt learn`` does
    to read a log, without the learning.
    """
    if types is None:
        from ..knowledge.bk import load_bk

        types = load_bk([]).types
    reader = Reader(types)
    read_text(reader, read_source(path), path)
    if reader.errors:
        raise reader.errors[0]
    return reader.snapshots + reader.actions
