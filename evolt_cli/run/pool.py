"""``--jobs N``: shares of the work in parallel processes, and the shares of a log.

This module knows nothing of learning.  :func:`run_parallel` forks one
worker per share, calls ``work(share)`` in each and returns the results in
the order of the shares; :func:`run_rounds` keeps the workers alive for a
second round: each takes the next share whenever it is free (so a worker on
a slower core takes fewer) and keeps what it made of it, the parent turns
the reports into one request per share, and the worker that holds a share
answers its request from what it kept (the ``--jobs`` learner's merge asks a
share to fold again over some hypotheses).  An exception in a worker is raised again in the parent.  Workers are forked: they inherit the background knowledge instead of
pickling copies; only results travel, through pipes.  Workers die with the
parent, and a worker that dies is named in the error that ends the run
(:mod:`~evolt_cli.run.lifeline`).

:func:`plan_shares` cuts log files into runs of whole episodes, balanced by
their bytes -- one cheap pass over the bytes for ``episode(Id).`` markers alone on their lines,
outside quotes and comments -- and :func:`read_share` reads one share's
stretches of the files, so that every worker reads only its own part of the
log.  The stretches keep the files' line numbers (each is read after as many
newlines as precede it), so positions and messages are those of reading the
whole file.
"""

from __future__ import annotations

import bisect
import itertools
import multiprocessing
import operator
import os
import pickle
import re
from dataclasses import dataclass
from multiprocessing.connection import wait
from typing import Any, Callable, Sequence, TypeVar

from ..knowledge.types import TypeSystem
from ..logs.fastread import read_text
from ..logs.records import DEFAULT_EPISODE, Reader, episode_key
from ..syntax.lexis import BLOCK_COMMENT
from ..syntax.parser import read_source
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom
from .cuts import Window, first_at, snapshot_time_near
from .lifeline import Lifeline, lost

T = TypeVar("T")


def split_evenly(items: Sequence[T], jobs: int) -> list[tuple[T, ...]]:
    """At most ``jobs`` consecutive chunks of about equal size, keeping the order."""
    if not items:
        return []
    n = min(len(items), max(1, jobs))
    size = -(-len(items) // n)
    return [tuple(items[i : i + size]) for i in range(0, len(items), size)]


def _worker(work: Callable[[Any], Any], share: Any, conn, lifeline: Lifeline) -> None:
    lifeline.join()
    try:
        conn.send(work(share))
    except BaseException as exc:  # reported by the parent
        conn.send(exc)
    conn.close()
    os._exit(0)  # without freeing the worker's objects one by one (see _round_worker)


def run_parallel(work: Callable[[Any], T], shares: Sequence[Any]) -> list[T]:
    """``[work(s) for s in shares]``, each call in its own forked process."""
    ctx = multiprocessing.get_context("fork")
    lifeline = Lifeline()
    workers = []
    try:
        for share in shares:
            receive, send = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_worker, args=(work, share, send, lifeline), daemon=True)
            proc.start()
            send.close()
            workers.append((proc, receive))
        results = []
        for k, (proc, receive) in enumerate(workers):
            result = _receive(receive, proc, k, len(shares))
            proc.join()
            if isinstance(result, BaseException):
                raise result
            results.append(result)
        return results
    finally:
        for proc, receive in workers:
            receive.close()
            _stop(proc)
        lifeline.close()


def _receive(conn, proc, k: int, count: int) -> Any:
    """What worker ``k`` sent next; :class:`WorkerLost` when it died first."""
    try:
        return conn.recv()
    except (EOFError, OSError):
        raise lost(proc, k + 1, count) from None


def _stop(proc) -> None:
    proc.join(timeout=1)
    if proc.is_alive():  # only after an error: its shares are no longer wanted
        proc.terminate()
        proc.join()


def run_rounds(
    start: Callable[[Any], Any],
    report: Callable[[Any], Any],
    finish: Callable[[Any, Any], Any],
    shares: Sequence[Any],
    plan: Callable[[list], Sequence[Any] | None],
    workers: int | None = None,
) -> tuple[list, list | None]:
    """Two rounds of work on ``workers`` persistent forked processes (default: one per share).

    Round one: the workers take the shares in order, each the next one not
    yet taken when it is free (so a worker on a slower core simply takes
    fewer), compute ``kept = start(share)``, keep it, and send
    ``report(kept)``.  The parent turns the reports, in the order of the
    shares, into one request per share, ``plan(reports)`` (None: stop here).
    Round two: the worker that holds a share sends ``finish(kept, request)``.
    Returns the reports and the answers (None when ``plan`` stopped).  Only
    reports, requests and answers cross the pipes; an exception is raised
    again in the parent, that of the first share in order.
    """
    ctx = multiprocessing.get_context("fork")
    count = max(1, min(len(shares), workers or len(shares)))
    taken = ctx.Value("i", 0)  # the next share to take
    lifeline = Lifeline()
    procs = []
    try:
        for _ in range(count):
            parent_end, child_end = ctx.Pipe(duplex=True)
            proc = ctx.Process(target=_round_worker, args=(start, report, finish, shares, taken, child_end, lifeline),
                               daemon=True)
            proc.start()
            child_end.close()
            procs.append((proc, parent_end))
        reports: dict[int, Any] = {}
        held: list[list[int]] = [[] for _ in procs]
        waiting = {conn: k for k, (_, conn) in enumerate(procs)}
        while waiting:  # whichever worker has sent something: (index, report) per share, then its indices
            for conn in wait(list(waiting)):
                k = waiting[conn]
                got = _receive(conn, procs[k][0], k, count)
                if isinstance(got, tuple):
                    reports[got[0]] = got[1]
                else:
                    held[waiting.pop(conn)] = got
        ordered = [reports[i] for i in range(len(shares))]
        _raise_first(ordered)
        requests = plan(ordered)
        for k, (_, conn) in enumerate(procs):
            conn.send(None if requests is None else {i: requests[i] for i in held[k]})
        if requests is None:
            return ordered, None
        answers: dict[int, Any] = {}
        for k, (proc, conn) in enumerate(procs):
            answers.update(_receive(conn, proc, k, count))
        done = [answers[i] for i in range(len(shares))]
        _raise_first(done)
        return ordered, done
    finally:
        for proc, conn in procs:
            conn.close()
            _stop(proc)
        lifeline.close()


def _raise_first(results: list) -> None:
    for got in results:
        if isinstance(got, BaseException):
            raise got


def _round_worker(start, report, finish, shares, taken, conn, lifeline: Lifeline) -> None:
    lifeline.join()
    kept: dict[int, Any] = {}
    try:
        while True:
            with taken.get_lock():
                index = taken.value
                taken.value += 1
            if index >= len(shares):
                break
            try:
                kept[index] = start(shares[index])
                conn.send((index, report(kept[index])))
            except BaseException as exc:  # raised again by the parent, in order; the other shares go on
                kept.pop(index, None)
                conn.send((index, _portable(exc)))
        conn.send(sorted(kept))
        requests = conn.recv()
        if requests is not None:
            answers = {}
            for index, request in requests.items():
                try:
                    answers[index] = finish(kept[index], request)
                except BaseException as exc:
                    answers[index] = _portable(exc)
            conn.send(answers)
    except (EOFError, BrokenPipeError):  # the parent stopped after another share's error
        pass
    conn.close()
    os._exit(0)  # at once: freeing what the worker holds, object by object, would keep the parent waiting


def _portable(exc: BaseException) -> BaseException:
    """``exc``, or its name and message where it cannot be pickled (to cross a pipe)."""
    try:
        pickle.dumps(exc)
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")
    return exc


# -- partitions of the log files by episode ------------------------------------

# An episode marker alone on its line: the one kind of fact that is cut at.
_MARKER_TEXT = r"^[ \t]*episode\([ \t]*([a-z][A-Za-z0-9_]*)[ \t]*\)[ \t]*\.(?=[ \t]*(?:%[^\n]*)?\r?$)"
_MARKER = re.compile(_MARKER_TEXT.encode(), re.M)

# Where quotes or block comments occur, markers are searched for among them:
# a marker inside a quoted atom or a comment is no marker.
_TOKENS = re.compile(
    (
        r"%[^\n]*|" + BLOCK_COMMENT + r"|'(?:[^'\\]|\\.|'')*'|\"(?:[^\"\\]|\\.|\"\")*\"|`(?:[^`\\]|\\.)*`|(?P<m>"
        + _MARKER_TEXT
        + ")"
    ).encode(),
    re.M | re.S,
)


def _markers(data: bytes) -> list[tuple[int, str]] | None:
    """``(offset, episode)`` of every marker in UTF-8 ``data``; None when it cannot be cut safely.

    Offsets are byte offsets.  The text is searched as bytes, without decoding
    it: every character the patterns name is ASCII, and no byte of a longer
    UTF-8 character can be taken for one.
    """
    quotes = b"'" in data  # (one byte is found faster than two)
    if quotes and b"0'" in data:
        return None  # a character code: quotes no longer pair up
    if quotes or b'"' in data or b"`" in data or (b"*" in data and b"/*" in data):
        found = [(m.start(), m.group(2)) for m in _TOKENS.finditer(data) if m.group("m")]
    else:
        found = []
        i = data.find(b"episode(")
        while i >= 0:
            start = data.rfind(b"\n", 0, i) + 1
            m = _MARKER.match(data, start)
            if m is not None:
                found.append((start, m.group(1)))
            i = data.find(b"episode(", i + 8)
    return [(at, term_to_text(Atom(name.decode("ascii")))) for at, name in found]


@dataclass(frozen=True)
class Share:
    """Which stretches of which files a worker reads: a run of whole episodes, or of time windows of one.

    ``pieces`` holds ``(path, start, stop, line, episode, window)``: the
    bytes ``start:stop`` of the file, which begin on line ``line`` in episode
    ``episode``; ``window`` is None for a whole episode's stretch, else the
    :class:`~evolt_cli.run.cuts.Window` its facts must lie in.  Only
    names and offsets: a worker reads the text itself.
    """

    episodes: tuple[str, ...]
    pieces: tuple[tuple[str, int, int, int, str, Window | None], ...]
    files: tuple[str, ...]


def _file_bytes(path: str) -> bytes | None:
    """The file's bytes; None (read the whole log) when it cannot be read or starts with a byte-order mark.

    Not decoded here: a worker decodes its own stretches, and a file that is
    not UTF-8 fails there with the message reading the whole file gives.
    """
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError:
        return None
    return None if data.startswith(b"\xef\xbb\xbf") else data


def plan_shares(files: Sequence[str], jobs: int, per_job: int = 1) -> list[Share] | None:
    """The episodes of ``files`` in at most ``jobs * per_job`` shares of about equal size.

    One cheap pass over the bytes (a regular expression for markers alone on
    their lines, outside quotes and comments; no parsing, no decoding).  None
    when the files cannot be cut safely: a character code ``0'c`` (quotes no
    longer pair), an unreadable or repeated file; the caller then
    reads the whole log.  A cut that is wrong after all (a marker inside an
    unfinished clause) makes a share fail to read, which also sends the
    caller to the whole log.  The shares are runs of consecutive episodes,
    balanced by their bytes (:func:`split_weighted`).  An episode is cut into
    time windows (:mod:`~evolt_cli.run.cuts`) only where one of the
    ``jobs`` equal parts of the log ends inside it: each window folds from
    scratch, which costs more than more shares of whole episodes do.
    """
    pieces: dict[str, list[tuple[str, int, int, int, str]]] = {}
    if len({os.path.realpath(f) for f in files}) != len(files):
        return None
    data: dict[str, bytes] = {}
    for path in files:
        got = data[path] = _file_bytes(path)  # type: ignore[assignment]
        if got is None:
            return None
        markers = _markers(got)
        if markers is None:
            return None
        start, line, episode = 0, 1, DEFAULT_EPISODE
        for at, name in markers:
            if at > start:
                pieces.setdefault(episode, []).append((path, start, at, line, episode))
            line += got.count(b"\n", start, at)
            start, episode = at, name
        if len(got) > start:
            pieces.setdefault(episode, []).append((path, start, len(got), line, episode))
    order = sorted(pieces, key=episode_key)
    ends: dict[tuple[str, int, int | float], tuple[int, int]] = {}
    units = _units(order, pieces, data, jobs, ends)
    groups = split_weighted(units, [u[3] for u in units], jobs * per_job)
    return [_share(group, pieces, data, ends, tuple(files)) for group in groups]


# A unit of work: (episode, lo, hi, bytes), the episode's window lo <= t < hi (None, None: all of it).
_Unit = tuple[str, "int | float | None", "int | float | None", int]


def _units(order: list[str], pieces: dict, data: dict[str, bytes], jobs: int, ends: dict) -> list[_Unit]:
    """The episodes in order, each whole, or cut into windows where a share's boundary falls inside it.

    ``ends`` receives, for every piece and cut time, where the window before
    the cut ends and the one after it starts.
    """
    weights = [sum(p[2] - p[1] for p in pieces[e]) for e in order]
    units: list[_Unit] = [(e, None, None, w) for e, w in zip(order, weights)]
    share = sum(weights) / max(jobs, 1)
    running = list(itertools.accumulate(weights, initial=0))
    inside: dict[int, list[float]] = {}  # episode index -> where, in its own weight, a boundary falls
    for b in (k * share for k in range(1, jobs)):
        i = bisect.bisect_right(running, b) - 1  # the episode whose bytes hold the boundary
        if i < len(order) and min(b - running[i], running[i + 1] - b) > 0.02 * share:
            inside.setdefault(i, []).append(b - running[i])
    for i in sorted(inside, reverse=True):
        units[i : i + 1] = _windows(order[i], weights[i], pieces[order[i]], data, inside[i], ends)
    return units


def _windows(episode: str, weight: int, pieces: list, data: dict[str, bytes], at: list[float], ends: dict) -> list[_Unit]:
    """The episode cut near the byte positions ``at`` (measured in its own weight), at snapshot times."""
    big = max(pieces, key=lambda p: p[2] - p[1])
    path, start, stop = big[0], big[1], big[2]
    taus: list[int | float] = []
    for offset in at:
        tau = snapshot_time_near(data[path], start + int(offset / weight * (stop - start)), stop)
        if tau is not None and (not taus or tau > taus[-1]):
            taus.append(tau)
    kept: list[int | float] = []
    last = {(p[0], p[1]): p[1] for p in pieces}  # where the windows so far end, in each piece
    for tau in taus:
        got = [(first_at(data[p[0]], p[1], p[2], tau, False), first_at(data[p[0]], p[1], p[2], tau, True)) for p in pieces]
        # the bodies of the windows must partition each piece: then every fact is read, and checked, where it belongs
        if all(b is not None and a is not None and last[p[0], p[1]] <= b <= a <= p[2] for p, (b, a) in zip(pieces, got)):
            kept.append(tau)
            for p, (b, a) in zip(pieces, got):
                ends[p[0], p[1], tau] = (b, a)
                last[p[0], p[1]] = a
    if not kept:
        return [(episode, None, None, weight)]
    bounds = [None, *kept, None]
    out = []
    for lo, hi in zip(bounds, bounds[1:]):
        size = sum((p[2] if hi is None else ends[p[0], p[1], hi][0]) - (p[1] if lo is None else ends[p[0], p[1], lo][0])
                   for p in pieces)
        out.append((episode, lo, hi, size))
    return out


def _share(group: tuple[_Unit, ...], pieces: dict, data: dict[str, bytes], ends: dict, files: tuple[str, ...]) -> Share:
    """A share's stretches: consecutive windows of one episode become one window."""
    merged: list[list] = []
    for episode, lo, hi, _ in group:
        if merged and merged[-1][0] == episode:
            merged[-1][2] = hi
        else:
            merged.append([episode, lo, hi])
    out = []
    for episode, lo, hi in merged:
        for path, start, stop, line, _ in pieces[episode]:
            if lo is None and hi is None:
                out.append((path, start, stop, line, episode, None))
                continue
            begin = start if lo is None else ends[path, start, lo][0]
            body_end, tail_end = (stop, stop) if hi is None else ends[path, start, hi]
            parts = [(begin, body_end, Window(lo, hi)), (body_end, tail_end, Window(None, hi, tail=True))]
            for a, b, window in parts:
                if b > a:
                    out.append((path, a, b, line + data[path].count(b"\n", start, a), episode, window))
    return Share(tuple(dict.fromkeys(e for e, _, _ in merged)), tuple(out), files)


def split_weighted(items: Sequence[T], weights: Sequence[int], jobs: int) -> list[tuple[T, ...]]:
    """At most ``jobs`` consecutive non-empty chunks of about equal weight, keeping the order.

    The ``k``-th cut falls where the running weight comes nearest to ``k``
    ``jobs``-ths of the whole, so a heavy item gets a chunk of its own and
    light ones (an episode of a few lines) join their neighbours.
    """
    if not items:
        return []
    n = len(items)
    total = sum(weights) or 1
    running, cuts = [0], []
    for w in weights:
        running.append(running[-1] + w)
    for k in range(1, min(jobs, n)):
        goal = k * total / jobs
        right = bisect.bisect_left(running, goal, 1, n)  # the first cut at or past the goal (n: none)
        left = bisect.bisect_left(running, running[right - 1], 1, n) if right > 1 else None  # the first of those below it
        nearest = [i for i in (left, right) if i is not None and i < n]
        i = min(nearest, key=lambda i: (abs(running[i] - goal), i))
        if not cuts or i > cuts[-1]:
            cuts.append(i)
    bounds = [0, *cuts, len(items)]
    return [tuple(items[a:b]) for a, b in zip(bounds, bounds[1:])]


def read_share(share: Share, types: TypeSystem) -> Reader:
    """Read the stretches of one share (fast reader, Lark where it must); positions are the whole file's.

    A stretch of a window keeps only its facts (a tail drops its actions);
    a fact outside its window -- a log not in time order where it was cut --
    is an error that sends the caller to the whole log.
    """
    reader = Reader(types)
    for path, start, stop, line, episode, window in share.pieces:
        snaps, acts = len(reader.snapshots), len(reader.actions)
        read_text(reader, "\n" * (line - 1) + _stretch(path, start, stop), path, episode)
        if window is None:
            continue
        if not window.admits_all([*map(_time, reader.snapshots[snaps:]), *map(_time, reader.actions[acts:])]):
            reader.fail(f"episode {episode} is not in time order where it was cut: read whole", None)
        elif window.tail:
            del reader.actions[acts:]  # the next window's
    return reader


_time = operator.attrgetter("time")


def _stretch(path: str, start: int, stop: int) -> str:
    try:
        with open(path, "rb") as f:
            f.seek(start)
            return f.read(stop - start).decode("utf-8")
    except (OSError, UnicodeDecodeError):  # gone, or not UTF-8: reading the whole file says what is wrong
        return read_source(path).encode("utf-8")[start:stop].decode("utf-8", "replace")  # (or it changed since the plan)
