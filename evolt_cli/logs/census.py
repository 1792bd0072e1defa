"""How many snapshots each entry name occurs in, and where it was first seen.

``evolt check`` and ``evolt learn`` both warn about an entry name seen in
very few snapshots and close to a frequent one (a typo, see
:func:`~evolt_cli.tasks.loglint.lint_feature_names`).  ``learn`` reads its
logs in three ways (in memory, streaming, in shares read by workers), so the
counts are gathered by one small object that any of them feeds, one snapshot
at a time, and that shares merge:

* ``add(snapshot)`` counts the snapshot and the distinct names of its
  entries (a set and a :class:`~collections.Counter` update, both in C: a
  few tens of nanoseconds per entry).  The fast reader gives every snapshot
  of the same entries text the very same tuple, so a snapshot that repeats
  the one before it (an idle robot) costs one identity test.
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
from operator import attrgetter

from ..syntax.terms import Pos
from .records import Snapshot, entry_pos

_NAME = attrgetter("name")


def _key(pos: Pos | None) -> tuple:
    return (pos.file, pos.line, pos.column) if pos is not None else ("\uffff", 0, 0)


class NameCensus:
    """Snapshots per entry name, their total, and each name's first position (module docs)."""

    def __init__(self) -> None:
        self.total = 0
        self.counts: Counter[str] = Counter()
        self.first: dict[str, Pos | None] = {}
        self._last: tuple = ()
        self._last_names: set[str] = set()

    def add(self, snapshot: Snapshot) -> None:
        """Count one snapshot."""
        self.total += 1
        entries = snapshot.entries
        if entries is not self._last:
            self._last = entries
            self._last_names = set(map(_NAME, entries))
            if not self._last_names.issubset(self.first):
                for k, entry in enumerate(entries):
                    if entry.name not in self.first:
                        self.first[entry.name] = entry_pos(snapshot, k)
        self.counts.update(self._last_names)

    def merge(self, other: "NameCensus") -> None:
        """Add the counts of ``other``; the earlier first position of a name both saw wins."""
        self.total += other.total
        self.counts.update(other.counts)
        for name, pos in other.first.items():
            if name not in self.first or _key(pos) < _key(self.first[name]):
                self.first[name] = pos

    def __getstate__(self) -> dict:
        return {"total": self.total, "counts": self.counts, "first": self.first, "_last": (), "_last_names": set()}


def census_of(snapshots) -> NameCensus:
    """The census of an iterable of snapshots."""
    census = NameCensus()
    for snapshot in snapshots:
        census.add(snapshot)
    return census
