"""Pass 2 of reading a log (docs/logs.md): which names are keyed, and the checks that need the keys.

:func:`decide_keys` takes ``key(Name, N)`` from the background knowledge and
infers a key of one component for any other name that repeats within one
snapshot (an entry of a single component cannot be keyed: its repeat is a
plain duplicate).  :func:`check_entries` then checks every snapshot against
the keys: each name keeps one number of components, every entry has its key
and at least one value, and no two entries of one snapshot have the same key
(so the same feature).  Both are shared by the in-memory and the streaming
paths; both skip a snapshot whose entries text (its *shape*, shared by the
fast reader) was looked at before, since the same entries give the same
answer.
"""

from __future__ import annotations

from itertools import compress, count
from operator import attrgetter, is_not
from typing import Mapping

from ..errors import Related
from ..syntax.printer import term_to_text
from ..syntax.terms import Pos
from .records import Entry, Snapshot, entry_pos, feature_base


_NAME = attrgetter("name")


def decide_keys(snapshots: list[Snapshot], declared: Mapping[str, int]) -> tuple[dict[str, int], tuple[str, ...]]:
    keys = dict(declared)
    inferred = set()
    shapes: dict[int, object] = {}
    last: tuple = ()  # the entries of the last snapshot looked at
    for snap in snapshots:
        shape = snap.shape
        if shape is not None:
            if shapes.get(id(shape)) is shape:
                continue  # the same entries: the same answer
            shapes[id(shape)] = shape
        entries, before, last = snap.entries, last, snap.entries
        if len(entries) == len(before) and all(
            a.name == b.name and (len(a.components) > 1) == (len(b.components) > 1)
            for a, b in zip(compress(entries, map(is_not, entries, before)), compress(before, map(is_not, entries, before)))
        ):
            continue  # the last snapshot's names where the entries differ (a planning state): the same answer
        names = list(map(_NAME, entries))
        distinct = set(names)
        if len(distinct) == len(names):
            continue  # no name repeats: nothing to infer
        unkeyed = distinct.difference(keys)
        if len(unkeyed) <= 8 and sum(map(names.count, unkeyed)) == len(unkeyed):
            continue  # only keyed names repeat (the few others counted in C): nothing to infer
        seen: set[str] = set()
        for entry in snap.entries:
            # a single-component entry cannot be keyed: its repeat is a plain duplicate
            if entry.name in seen and entry.name not in keys and len(entry.components) > 1:
                inferred.add(entry.name)
            seen.add(entry.name)
    for name in inferred:
        keys[name] = 1
    return keys, tuple(sorted(inferred))


KNOWN_LIMIT = 200_000
"""Entries a :class:`KnownEntries` remembers (then it forgets them all at once)."""


class KnownEntries:
    """Entries that passed :func:`check_entries` in a snapshot without complaints, by identity, each with its key's number.

    A snapshot of a new entries text (a planning log's: hundreds of entries,
    most of them the very objects of the snapshot before, as the fast reader
    shares them) passes the checks without a word when each of its entries
    is known here and their keys' numbers differ: every entry has its key
    and a value and the components its name had in a snapshot checked
    without complaints (so all entries of a name in the snapshot agree, and
    agree with the first entry of that name), and no key repeats.  That
    takes two look-ups in C per known entry; a new entry whose name is known
    with its number of components is learned on the way; any other snapshot
    is checked entry by entry as before, so the complaints and their order
    are unchanged.  A name's components (``arity``) are learned only from a
    snapshot checked without complaints.
    """

    def __init__(self) -> None:
        self._forget({})
        self.keys_len = -1  # len(keys) when the numbers were given: keys only grow (stream.Watch)

    def _forget(self, keys: Mapping[str, int]) -> None:
        self.numbers: dict[int, int] = {}  # id(entry) -> its key's number
        self.alive: list[Entry] = []  # the entries known, so that no id is reused while known
        self.arity: dict[str, int] = {}
        self.keys_number: dict[object, int] = {}
        self.keys_len = len(keys)
        self.last: tuple | None = None  # (entries, their numbers) of the last snapshot that passed

    def passes(self, snap: Snapshot, keys: Mapping[str, int]) -> bool:
        """Does ``snap`` pass the checks without a complaint, by what is known (False: don't know)?

        A snapshot whose entries are those of the last one that passed but
        for a few, each known with the key of the one it replaces (a
        planning state: a few values changed), passes with no more work.
        """
        if len(keys) != self.keys_len:
            self._forget(keys)
            return False
        entries = snap.entries
        last = self.last
        if last is not None and len(last[0]) == len(entries):
            before, got_before = last
            for i in compress(count(), map(is_not, entries, before)):  # where the entries differ, in C
                if self._number(entries[i], keys) != got_before[i]:
                    break
            else:
                self.last = (entries, got_before)
                return True
        numbers = self.numbers
        got = list(map(numbers.get, map(id, entries)))
        if None in got:  # entries not seen before: known if their name's components are
            for i in [k for k, g in enumerate(got) if g is None]:
                number = self._number(entries[i], keys)
                if number is None:
                    return False
                got[i] = number
        if len(set(got)) != len(got):
            return False
        self.last = (entries, got)
        return True

    def _number(self, entry: Entry, keys: Mapping[str, int]) -> int | None:
        """The number of ``entry``'s key if it is known, or learnable (its name known with its components)."""
        number = self.numbers.get(id(entry))
        if number is not None:
            return number
        n = keys.get(entry.name, 0)
        count = len(entry.components)
        if count <= n or self.arity.get(entry.name) != count:
            return None
        return self._numbered(entry, n)

    def _numbered(self, entry: Entry, n: int) -> int:
        """Remember ``entry`` (``n``: its name's key components) with the number of its key."""
        key = (entry.name,) + tuple(v.term for v in entry.components[:n]) if n else entry.name
        number = self.numbers[id(entry)] = self.keys_number.setdefault(key, len(self.keys_number))
        self.alive.append(entry)
        return number

    def learn(self, snap: Snapshot, keys: Mapping[str, int]) -> None:
        """Remember the entries of ``snap``, checked without a complaint (with ``keys``)."""
        if len(keys) != self.keys_len or len(self.numbers) > KNOWN_LIMIT:
            self._forget(keys)
        numbers, arity = self.numbers, self.arity
        for entry in snap.entries:
            if id(entry) in numbers:
                continue
            n = keys.get(entry.name, 0)
            count = len(entry.components)
            if count <= n or arity.setdefault(entry.name, count) != count:
                continue
            self._numbered(entry, n)


def check_entries(
    snapshots: list[Snapshot], keys: Mapping[str, int], declared: Mapping[str, int], fail,
    clean: dict[int, object] | None = None, known: KnownEntries | None = None,
) -> None:
    """Check the entries of ``snapshots`` against the keys; ``fail`` receives each complaint.

    ``clean`` remembers the shapes checked without a complaint (the same
    entries pass again), ``known`` the entries of such snapshots (a new
    text of known entries passes, :class:`KnownEntries`); a caller that
    checks snapshot by snapshot passes the same ones every time.
    """
    arity: dict[str, tuple[int, Pos | None]] = {}
    short: set[str] = set()
    clean = {} if clean is None else clean  # shapes checked without a complaint: the same entries pass again
    known = KnownEntries() if known is None else known
    complaints = [0]

    def complain(*args) -> None:
        complaints[0] += 1
        fail(*args)

    for snap in snapshots:
        shape = snap.shape
        if shape is not None and clean.get(id(shape)) is shape:
            continue
        if known.passes(snap, keys):
            if shape is not None:
                clean[id(shape)] = shape
            continue
        before = complaints[0]
        _check_snapshot(snap, keys, declared, complain, arity, short)
        if complaints[0] == before:
            known.learn(snap, keys)
            if shape is not None:
                clean[id(shape)] = shape


def _check_snapshot(snap: Snapshot, keys, declared, fail, arity, short) -> None:
    ids: dict[tuple | str, tuple[Entry, int]] = {}
    for i, entry in enumerate(snap.entries):
        n = keys.get(entry.name, 0)
        count = len(entry.components)
        if count <= n:
            if entry.name in short:
                continue  # reported once per name: a big log would repeat it thousands of times
            short.add(entry.name)
            fail(
                f"{entry.name} is keyed by {n} component(s) but this entry has only {count}",
                entry_pos(snap, i),
                f"an entry needs its key and at least one value; check key({entry.name}, {n})",
            )
            continue
        first = arity.get(entry.name)
        if first is None:
            first = arity[entry.name] = (count, entry_pos(snap, i))
        elif first[0] != count:
            fail(
                f"{entry.name} has {count} components here but {first[0]} elsewhere",
                entry_pos(snap, i),
                "every entry of a name needs the same components",
                [Related(first[1], "first seen here")] if first[1] else [],
            )
        # the feature id is made of the key's terms, not its types (features_of)
        key = (entry.name,) + tuple(v.term for v in entry.components[:n]) if n else entry.name
        if key in ids:
            other, j = ids[key]
            other_pos = entry_pos(snap, j)
            related = [Related(other_pos, "the first one is here")] if other_pos else []
            types = tuple(v.type for v in entry.components[:n])
            other_types = tuple(v.type for v in other.components[:n])
            if types != other_types:
                shown = ", ".join(term_to_text(v.term) for v in entry.components[:n])
                fail(
                    f"two {entry.name} entries in one snapshot have the key {shown}, typed "
                    f"{', '.join(other_types)} in the first and {', '.join(types)} here: "
                    f"both would be the feature {term_to_text(feature_base(entry.name, entry.components[:n]))}",
                    entry_pos(snap, i),
                    "give the key the same type in every entry, or make the keys differ",
                    related,
                )
                continue
            hint = None
            if entry.name not in declared:
                hint = f"if more components identify one {entry.name} entry, declare key({entry.name}, N). in the background knowledge"
            fail(f"a second {entry.name} entry with the same key in one snapshot", entry_pos(snap, i), hint, related)
        else:
            ids[key] = (entry, i)
