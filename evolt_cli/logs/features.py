"""Features of a snapshot: the feature map that learning reads (docs/logs.md#features-and-their-ids).

Keys turn entries into *features*: an entry ``[obj_pos, [o1]:obj, [0, 3]:pos]``
of a name keyed by one component is the feature ``obj_pos([o1])`` with the
value ``[0, 3]:pos``; an entry of several values gives one feature per
value, ``name/1``, ``name/2`` ...  :func:`features_of` builds the map of one
snapshot; :class:`FeatureCache` remembers maps and the pieces they are made
of, so that a log whose snapshots repeat (a robot's) or share most of their
entries (a planning log's) costs far less than a map built per snapshot.
"""

from __future__ import annotations

from itertools import chain, compress, count
from operator import is_, is_not, itemgetter
from typing import Mapping

from ..knowledge.types import Value
from ..syntax.terms import Atom, Num, Struct, Term

# ``Snapshot`` and ``Entry`` (logs/records.py, which imports this module) are named in annotations only.

__all__ = ["FeatureCache", "entry_features", "feature_base", "features_of"]


def feature_base(name: str, key: tuple[Value, ...]) -> Term:
    if not key:
        return Atom(name)
    return Struct(name, tuple(v.term for v in key))


def features_of(
    snapshot: Snapshot, keys: Mapping[str, int], ids: dict[tuple, Term] | None = None
) -> dict[Term, Value]:
    """Feature id -> value for one snapshot (docs/logs.md#features-and-their-ids).

    ``ids`` interns feature ids across snapshots: the same few ids recur in
    every snapshot, and building them once makes every later map cheaper.
    """
    ids = {} if ids is None else ids
    out: dict[Term, Value] = {}
    for entry in snapshot.entries:
        for fid, value in entry_features(entry, keys, ids):
            out[fid] = value
    return out


def entry_features(entry, keys: Mapping[str, int], ids: dict[tuple, Term]) -> tuple[tuple[Term, Value], ...]:
    """The ``(feature id, value)`` pairs one entry gives, in order: the one place of the id rule
    (docs/logs.md#features-and-their-ids), for :func:`features_of` and :class:`FeatureCache`."""
    n = keys.get(entry.name, 0)
    comps = entry.components
    key = (entry.name,) + tuple(v.term for v in comps[:n]) if n else (entry.name,)
    rest = comps[n:]
    if len(rest) == 1:
        fid = ids.get(key)
        if fid is None:
            fid = ids[key] = feature_base(entry.name, comps[:n])
        return ((fid, rest[0]),)
    out = []
    for i, value in enumerate(rest, start=1):
        sub = key + (i,)
        fid = ids.get(sub)
        if fid is None:
            fid = ids[sub] = Struct("/", (feature_base(entry.name, comps[:n]), Num(i)))
        out.append((fid, value))
    return tuple(out)


class FeatureCache:
    """Feature maps of the latest few snapshots, and interned feature ids.

    Occurrences come in time order, so the post-state of one is usually the
    pre-state of the next: remembering the last maps saves half the work
    without holding the whole log's features in memory.  A snapshot with a
    ``shape`` shares the map of every snapshot of that shape (a bounded
    number of shapes is remembered), so a robot that idles or repeats a
    state costs one map, not one per snapshot.  And such a snapshot's
    entries are the fast reader's shared objects, so a new shape whose
    entries were met before (a planning log's next state) is made of the
    pairs those entries gave (:func:`entry_features`, a bounded number
    remembered), put together in C; or, when they are the last map's
    entries but for a few with the same ids, the last map copied with the
    new values (:meth:`_patched`).  The cache keeps a reference to each
    snapshot, shape and entry it holds, so an ``id`` is never reused while
    it is cached.
    """

    def __init__(self, keys: Mapping[str, int], size: int = 8, shapes: int = 4096, entries: int = 100_000) -> None:
        self.keys = keys
        self.size = size
        self.shapes = shapes
        self.entries = entries
        self._maps: dict[int, tuple[Snapshot, dict[Term, Value]]] = {}
        self._shaped: dict[int, tuple[object, dict[Term, Value]]] = {}
        self._ids: dict[tuple, Term] = {}
        self._pairs: dict[int, tuple] = {}  # id(entry) -> entry_features(entry)
        self._alive: list = []  # the entries of _pairs
        self._keys_len = len(keys)  # keys only grow (stream.Watch): the pairs were made with these
        self._last: tuple | None = None  # (entries, their pairs, their map, no id twice) of the last map made

    def __call__(self, snapshot: Snapshot) -> dict[Term, Value]:
        shape = snapshot.shape
        if shape is not None:  # the same entries as an earlier snapshot: the same map
            seen = self._shaped.get(id(shape))
            if seen is not None and seen[0] is shape:
                return seen[1]
        else:  # (only snapshots without a shape are kept in _maps)
            hit = self._maps.get(id(snapshot))
            if hit is not None and hit[0] is snapshot:
                return hit[1]
        if len(self._maps) >= self.size:
            self._maps.clear()
        if len(self._ids) > 100_000:  # a log with unbounded object ids
            self._ids.clear()
            self._pairs.clear()
            self._alive.clear()
            self._last = None
        if shape is None:
            found = features_of(snapshot, self.keys, self._ids)
            self._maps[id(snapshot)] = (snapshot, found)
            return found
        found = self._of_entries(snapshot.entries)
        if len(self._shaped) >= self.shapes:
            self._shaped.clear()
        self._shaped[id(shape)] = (shape, found)
        return found

    def _of_entries(self, entries: tuple) -> dict[Term, Value]:
        """:func:`features_of` of shared entries, from the pairs each gave when first met."""
        pairs = self._pairs
        if len(self.keys) != self._keys_len or len(pairs) > self.entries:
            pairs.clear()
            self._alive.clear()
            self._keys_len = len(self.keys)
            self._last = None
        last = self._last
        if last is not None and len(last[0]) == len(entries):
            found = self._patched(entries, last)
            if found is not None:
                return found
        got = list(map(pairs.get, map(id, entries)))
        if None in got:
            for i in [k for k, g in enumerate(got) if g is None]:  # the entries not met before
                got[i] = self._pairs_of(entries[i])
        found = dict(chain.from_iterable(got))
        self._last = (entries, got, found, len(found) == sum(map(len, got)))
        return found

    def _pairs_of(self, entry) -> tuple:
        """:func:`entry_features` of a shared entry, remembered by identity (the entry kept alive)."""
        found = self._pairs.get(id(entry))
        if found is None:
            found = self._pairs[id(entry)] = entry_features(entry, self.keys, self._ids)
            self._alive.append(entry)
        return found

    def _patched(self, entries: tuple, last: tuple) -> dict[Term, Value] | None:
        """The map of ``entries`` as a copy of the last one made, when they differ from its entries in a few places.

        A planning log's next state changes a few values: where its entries
        are not the last ones, the new entries must give the same feature
        ids (so the map has the same keys, in the same order, as
        :func:`features_of` makes them; the last map had no id twice), and
        only their values are set in the copy (which keeps the hashes the
        last map holds).  None: build the map afresh.
        """
        before, got_before, map_before, unique = last
        if not unique:
            return None
        changed = list(compress(count(), map(is_not, entries, before)))
        if len(changed) > len(entries) // 4 + 1:
            return None
        got, found = got_before.copy(), map_before.copy()
        for i in changed:
            new = self._pairs_of(entries[i])
            old = got_before[i]
            if len(new) != len(old) or not all(map(is_, map(itemgetter(0), new), map(itemgetter(0), old))):
                return None
            got[i] = new
            for fid, value in new:
                found[fid] = value
        self._last = (entries, got, found, True)
        return found
