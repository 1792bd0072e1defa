"""How many snapshots each entry name occurs in, and where it was first seen.

``evolt check`` and ``evolt learn`` both warn about an entry name seen in
very few snapshots and close to a frequent one (a typo, see
:func:`~evolt_cli.tasks.loglint.lint_feature_names`).  ``learn`` reads its
logs in three ways (in memory, streaming, in shares read by workers), so the
counts are gathered by one small object that any of them feeds, one snapshot
at a time, and that shares merge:

* ``add(snapshot)`` counts the snapshot under the tuple of its entries'
  names (built in C; one dictionary increment per snapshot, since a log
  has few distinct such tuples); the tuples are folded into counts per
  name when they are asked for, or when :data:`HELD` distinct ones have
  gathered, so memory stays bounded while streaming.
* a name's position is where it was first seen: it is worked out (with
  :func:`~evolt_cli.logs.records.entry_pos`) only when the name is new, so
  the cost does not grow with the log.
* ``merge(other)`` adds the counts of a later share; where both saw a name,
  the earlier position (by file, line and column) is kept.

A census is plain data (counts and positions) and pickles: a worker sends
its share's census with its report.
"""

from __future__ import annotations

from collections import Counter
from itertools import compress
from operator import attrgetter, eq, is_not

from ..syntax.terms import Pos
from .records import Snapshot, entry_pos

_NAME = attrgetter("name")

HELD = 4096
"""Distinct tuples of entry names counted apart before they are folded into the counts per name."""


def _key(pos: Pos | None) -> tuple:
    return (pos.file, pos.line, pos.column) if pos is not None else ("\uffff", 0, 0)


class NameCensus:
    """Snapshots per entry name, their total, and each name's first position (module docs)."""

    def __init__(self) -> None:
        self.total = 0
        self._counts: Counter[str] = Counter()
        self.first: dict[str, Pos | None] = {}
        self._by_names: dict[tuple[str, ...], int] = {}  # snapshots per tuple of entry names, folded in later
        self._last: tuple = ((), ())  # the entries of the last snapshot counted, and their names

    def add(self, snapshot: Snapshot) -> None:
        """Count one snapshot."""
        self.total += 1
        entries, (before, names) = snapshot.entries, self._last
        if len(entries) != len(before) or not all(
            map(eq, map(_NAME, compress(entries, map(is_not, entries, before))),
                map(_NAME, compress(before, map(is_not, entries, before))))
        ):  # else the last snapshot's names (a planning state changes values): no tuple to build
            names = tuple(map(_NAME, entries))
        self._last = (entries, names)
        n = self._by_names.get(names)
        if n is not None:
            self._by_names[names] = n + 1
            return
        if len(self._by_names) >= HELD:
            self._fold()
        self._by_names[names] = 1
        for k, name in enumerate(names):
            if name not in self.first:
                self.first[name] = entry_pos(snapshot, k)

    def _fold(self) -> None:
        for names, n in self._by_names.items():
            for name in set(names):
                self._counts[name] += n
        self._by_names.clear()

    @property
    def counts(self) -> Counter[str]:
        """Snapshots in which each name occurs."""
        self._fold()
        return self._counts

    def merge(self, other: "NameCensus") -> None:
        """Add the counts of ``other``; the earlier first position of a name both saw wins."""
        self.total += other.total
        self.counts.update(other.counts)
        for name, pos in other.first.items():
            if name not in self.first or _key(pos) < _key(self.first[name]):
                self.first[name] = pos

    def __getstate__(self) -> dict:
        self._fold()
        return {"total": self.total, "_counts": self._counts, "first": self.first, "_by_names": {}, "_last": ((), ())}


def census_of(snapshots) -> NameCensus:
    """The census of an iterable of snapshots."""
    census = NameCensus()
    for snapshot in snapshots:
        census.add(snapshot)
    return census
