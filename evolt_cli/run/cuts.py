"""Cutting one episode into time windows, so that ``--jobs`` helps a log of few (or one) episodes.

Episode markers cut a log into shares only as finely as its episodes go: a
robot's single long session would be one share, learned by one worker.  So
a heavy episode is cut at time stamps, into windows.  The window up to a
snapshot at time ``t`` holds the snapshots at times ``<= t`` and the
actions at times ``< t``; the next window holds the snapshots and actions
at times ``>= t``.  The snapshot at ``t`` is in both: it is the post-state
of the last action before the cut and the pre-state of the first after it.
Every action then has, in its window, the very pre- and post-state it has
in the whole episode, and a pair of actions between the same two snapshots
stays together, so the occurrences of the windows, one after another, are
exactly those of the episode (docs/logs.md#how-an-action-is-paired-with-its-states).

Where in the text a window starts and ends is found without parsing: a
binary search over byte offsets, probing the time stamp of the first fact
line at or after an offset with a regular expression (``state_spec(T,`` /
``state(T,`` / ``action(Name, T,``).  The search assumes the episode's lines
are in time order, which a worker then *checks*: every fact it reads must
lie in its window (:class:`Window`).  A log out of order, a fact split over
lines or two facts on one line at a cut, make a worker's check fail, and the
caller reads the whole log instead -- slower, never wrong.  Cuts are only
placed where the probe finds one fact on its line, after a line that ends a
clause, so a regular log is never sent down that path.

A window's stretch of a file is read as a *body* (facts with ``lo <= t <
hi``) and a *tail* (facts at exactly ``hi``: its snapshot is kept, its
actions, which belong to the next window, are dropped).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

from ..logs.fastlex import ATOM, NUM, number
from ..syntax.lexis import QUOTED

_FACT = re.compile(
    rf"[ \t]*(?:(?:state_spec|state)\([ \t]*(?P<s>{NUM})[ \t]*,"
    rf"|action\([ \t]*(?:{ATOM}|{QUOTED})[ \t]*,[ \t]*(?P<a>{NUM})[ \t]*,)".encode()
)
_SKIP_LINES = 64  # lines without a fact (comments, blank lines) a probe passes over


@dataclass(frozen=True)
class Window:
    """Which facts of a stretch a share keeps: ``lo <= t < hi``, or (a tail) exactly ``hi``.

    ``lo`` / ``hi`` None: unbounded on that side.  In a tail, a snapshot is
    kept and an action dropped; anything else in the stretch means the cut
    was wrong (the log is not in time order there).
    """

    lo: int | float | None = None
    hi: int | float | None = None
    tail: bool = False

    def admits(self, t: int | float) -> bool:
        if self.tail:
            return t == self.hi
        return (self.lo is None or t >= self.lo) and (self.hi is None or t < self.hi)

    def admits_all(self, times: Sequence[int | float]) -> bool:
        """Does the window admit every one of ``times``?  (It is an interval, or one point: the extremes tell.)"""
        return not times or (self.admits(min(times)) and self.admits(max(times)))


@dataclass(frozen=True)
class Probe:
    start: int  # the fact's line starts here
    end: int  # and ends here
    time: int | float
    snapshot: bool


def probe(data: bytes, offset: int, stop: int) -> Probe | None:
    """The first fact line starting at or after ``offset`` (and before ``stop``); None if none is found near."""
    at = offset if offset == 0 or data[offset - 1 : offset] == b"\n" else data.find(b"\n", offset) + 1
    for _ in range(_SKIP_LINES):
        if at <= 0 and offset > 0 or at >= stop:
            return None
        m = _FACT.match(data, at)
        end = data.find(b"\n", at)
        end = stop if end < 0 or end > stop else end
        if m is not None:
            try:
                time = number((m.group("s") or m.group("a")).decode("ascii")).value
            except ValueError:
                return None
            return Probe(at, end, time, m.group("s") is not None)
        at = end + 1
    return None


def clean(data: bytes, p: Probe) -> bool:
    """May a cut go before ``p``: is its fact alone on its line, after a line that ends a clause?"""
    line = data[p.start : p.end].rstrip()
    if line.count(b").") != 1 or not line.endswith(b")."):
        return False
    before = data[data.rfind(b"\n", 0, max(p.start - 1, 0)) + 1 : max(p.start - 1, 0)].rstrip()
    return p.start == 0 or not before or before.endswith(b".") or before.lstrip().startswith(b"%")


def first_at(data: bytes, start: int, stop: int, tau: int | float, after: bool) -> int | None:
    """The line start of the first fact in ``start:stop`` with time ``>= tau`` (``> tau`` when ``after``).

    ``stop`` when there is none; None when the place found is no clean cut.
    Assumes time order (a worker checks it).
    """
    def past(p: Probe | None) -> bool:
        return p is None or (p.time > tau if after else p.time >= tau)

    found = probe(data, start, stop)
    if not past(found):
        lo, hi = start, stop  # past(probe(x)) is False at lo, True at hi
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if past(probe(data, mid, stop)):
                hi = mid
            else:
                lo = mid
        found = probe(data, hi, stop)
    if found is None:
        return stop  # no such fact (were there one after all, a worker's check would fail)
    return found.start if clean(data, found) else None


def snapshot_time_near(data: bytes, offset: int, stop: int) -> int | float | None:
    """The time of the first snapshot line at or after ``offset`` that is a clean cut; None if none is near."""
    at = offset
    for _ in range(_SKIP_LINES):
        p = probe(data, at, stop)
        if p is None:
            return None
        if p.snapshot and clean(data, p):
            return p.time
        at = p.start + 1
    return None
