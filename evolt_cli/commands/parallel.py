"""``--jobs N``: shares of the work in parallel processes, and the shares of a log.

This module knows nothing of learning.  :func:`run_parallel` forks one
worker per share, calls ``work(share)`` in each and returns the results in
the order of the shares; :func:`run_rounds` keeps the workers alive for a
second round: each keeps what it made in the first, the parent turns their
reports into one request per worker, and each answers its request from what
it kept (the ``--jobs`` learner's merge asks a share to fold again over some
hypotheses).  An exception in a worker is raised again in the parent.  Workers are forked: they inherit the background knowledge instead of
pickling copies; only results travel, through pipes.

:func:`plan_shares` cuts log files into runs of whole episodes -- one cheap
pass over the text for ``episode(Id).`` markers alone on their lines,
outside quotes and comments -- and :func:`read_share` reads one share's
stretches of the files, so that every worker reads only its own part of the
log.  The stretches keep the files' line numbers (each is read after as many
newlines as precede it), so positions and messages are those of reading the
whole file.
"""

from __future__ import annotations

import multiprocessing
import os
import re
from dataclasses import dataclass
from typing import Any, Callable, Sequence, TypeVar

from ..errors import EvoltError
from ..knowledge.types import TypeSystem
from ..logs.fastread import read_text
from ..logs.records import DEFAULT_EPISODE, Reader, episode_key
from ..syntax.parser import read_source
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom

T = TypeVar("T")


def split_evenly(items: Sequence[T], jobs: int) -> list[tuple[T, ...]]:
    """At most ``jobs`` consecutive chunks of about equal size, keeping the order."""
    if not items:
        return []
    n = min(len(items), max(1, jobs))
    size = -(-len(items) // n)
    return [tuple(items[i : i + size]) for i in range(0, len(items), size)]


def _worker(work: Callable[[Any], Any], share: Any, conn) -> None:
    try:
        conn.send(work(share))
    except BaseException as exc:  # reported by the parent
        conn.send(exc)
    conn.close()
    os._exit(0)  # without freeing the worker's objects one by one (see _round_worker)


def run_parallel(work: Callable[[Any], T], shares: Sequence[Any]) -> list[T]:
    """``[work(s) for s in shares]``, each call in its own forked process."""
    ctx = multiprocessing.get_context("fork")
    workers = []
    for share in shares:
        receive, send = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_worker, args=(work, share, send), daemon=True)
        proc.start()
        send.close()
        workers.append((proc, receive))
    results = []
    for proc, receive in workers:
        result = receive.recv()
        proc.join()
        if isinstance(result, BaseException):
            raise result
        results.append(result)
    return results


def run_rounds(
    start: Callable[[Any], Any],
    report: Callable[[Any], Any],
    finish: Callable[[Any, Any], Any],
    shares: Sequence[Any],
    plan: Callable[[list], Sequence[Any] | None],
) -> tuple[list, list | None]:
    """Two rounds of work on persistent forked workers, one per share.

    Round one: every worker computes ``kept = start(share)``, keeps it, and
    sends ``report(kept)``.  The parent turns the reports into one request per
    share, ``plan(reports)`` (None: stop here).  Round two: every worker sends
    ``finish(kept, request)``.  Returns the reports and the answers (None
    when ``plan`` stopped).  Only reports, requests and answers cross the
    pipes; an exception in a worker is raised again in the parent, the first
    share's first.
    """
    ctx = multiprocessing.get_context("fork")
    workers = []
    for share in shares:
        parent_end, child_end = ctx.Pipe(duplex=True)
        proc = ctx.Process(target=_round_worker, args=(start, report, finish, share, child_end), daemon=True)
        proc.start()
        child_end.close()
        workers.append((proc, parent_end))
    try:
        reports = [_received(conn) for _, conn in workers]
        requests = plan(reports)
        for k, (_, conn) in enumerate(workers):
            conn.send((requests is not None, None if requests is None else requests[k]))
        answers = None if requests is None else [_received(conn) for _, conn in workers]
        return reports, answers
    finally:
        for proc, conn in workers:
            conn.close()
            proc.join(timeout=1)
            if proc.is_alive():  # only after an error: its share is no longer wanted
                proc.terminate()
                proc.join()


def _received(conn) -> Any:
    got = conn.recv()
    if isinstance(got, BaseException):
        raise got
    return got


def _round_worker(start, report, finish, share, conn) -> None:
    try:
        try:
            kept = start(share)
            conn.send(report(kept))
        except BaseException as exc:  # raised again by the parent, in order
            conn.send(exc)
            conn.close()
            os._exit(0)
        go, request = conn.recv()
        if go:
            conn.send(finish(kept, request))
    except EOFError:  # the parent stopped after another share's error
        pass
    except BaseException as exc:
        try:
            conn.send(exc)
        except Exception:  # the parent is gone
            pass
    conn.close()
    os._exit(0)  # at once: freeing what the worker holds, object by object, would keep the parent waiting


# -- partitions of the log files by episode ------------------------------------

# An episode marker alone on its line: the one kind of fact that is cut at.
_MARKER_TEXT = r"^[ \t]*episode\([ \t]*([a-z][A-Za-z0-9_]*)[ \t]*\)[ \t]*\.(?=[ \t]*(?:%[^\n]*)?\r?$)"
_MARKER = re.compile(_MARKER_TEXT, re.M)

# Where quotes or block comments occur, markers are searched for among them:
# a marker inside a quoted atom or a comment is no marker.
_TOKENS = re.compile(
    r"%[^\n]*|/\*.*?\*/|'(?:[^'\\]|\\.|'')*'|\"(?:[^\"\\]|\\.|\"\")*\"|`(?:[^`\\]|\\.)*`|(?P<m>" + _MARKER_TEXT + ")",
    re.M | re.S,
)


def _markers(text: str) -> list[tuple[int, str]] | None:
    """``(offset, episode)`` of every marker; None when the text cannot be cut safely."""
    quotes = "'" in text  # (one character is found faster than two)
    if quotes and "0'" in text:
        return None  # a character code: quotes no longer pair up
    if quotes or '"' in text or "`" in text or ("*" in text and "/*" in text):
        found = [(m.start(), m.group(2)) for m in _TOKENS.finditer(text) if m.group("m")]
    else:
        found = []
        i = text.find("episode(")
        while i >= 0:
            start = text.rfind("\n", 0, i) + 1
            m = _MARKER.match(text, start)
            if m is not None:
                found.append((start, m.group(1)))
            i = text.find("episode(", i + 8)
    return [(at, term_to_text(Atom(name))) for at, name in found]


@dataclass(frozen=True)
class Share:
    """Which stretches of which files a worker reads: a run of whole episodes.

    ``pieces`` holds ``(path, start, stop, line, episode)``: the characters
    ``start:stop`` of the file, which begin on line ``line`` in episode
    ``episode``.  Only names and offsets: a worker reads the text itself.
    """

    episodes: tuple[str, ...]
    pieces: tuple[tuple[str, int, int, int, str], ...]
    files: tuple[str, ...]
    ascii: frozenset[str] = frozenset()  # files of ASCII text alone: an offset is a byte offset


def plan_shares(files: Sequence[str], jobs: int) -> list[Share] | None:
    """The episodes of ``files`` in at most ``jobs`` shares, by episode markers.

    One cheap pass over the text (a regular expression for markers alone on
    their lines, outside quotes and comments; no parsing).  None when the
    files cannot be cut safely: a character code ``0'c`` (quotes no longer pair), an
    unreadable or repeated file; the caller then reads the whole log.  A cut
    that is wrong after all (a marker inside an unfinished clause) makes a
    share fail to read, which also sends the caller to the whole log.
    """
    pieces: dict[str, list[tuple[str, int, int, int, str]]] = {}
    if len({os.path.realpath(f) for f in files}) != len(files):
        return None
    ascii = set()
    for path in files:
        try:
            text = read_source(path)
            if text.isascii() and os.path.getsize(path) == len(text):
                ascii.add(path)
        except (EvoltError, OSError):
            return None
        markers = _markers(text)
        if markers is None:
            return None
        start, line, episode = 0, 1, DEFAULT_EPISODE
        for at, name in markers:
            if at > start:
                pieces.setdefault(episode, []).append((path, start, at, line, episode))
            line += text.count("\n", start, at)
            start, episode = at, name
        if len(text) > start:
            pieces.setdefault(episode, []).append((path, start, len(text), line, episode))
    order = sorted(pieces, key=episode_key)
    return [
        Share(share, tuple(p for e in share for p in pieces[e]), tuple(files), frozenset(ascii))
        for share in split_evenly(order, jobs)
    ]


def read_share(share: Share, types: TypeSystem) -> Reader:
    """Read the stretches of one share (fast reader, Lark where it must); positions are the whole file's."""
    reader = Reader(types)
    texts: dict[str, str] = {}
    for path, start, stop, line, episode in share.pieces:
        if path in share.ascii:  # only the stretch itself
            piece = _stretch(path, start, stop)
        else:
            text = texts.get(path)
            if text is None:
                text = texts[path] = read_source(path)
            piece = text[start:stop]
        read_text(reader, "\n" * (line - 1) + piece, path, episode)
    return reader


def _stretch(path: str, start: int, stop: int) -> str:
    try:
        with open(path, "rb") as f:
            f.seek(start)
            return f.read(stop - start).decode("utf-8")
    except (OSError, UnicodeDecodeError):  # changed since the plan: read as a whole, which says what is wrong
        return read_source(path)[start:stop]
