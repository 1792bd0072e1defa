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

from typing import Mapping

from ..errors import Related
from ..syntax.printer import term_to_text
from ..syntax.terms import Pos
from .records import Entry, Snapshot, entry_pos, feature_base


def decide_keys(snapshots: list[Snapshot], declared: Mapping[str, int]) -> tuple[dict[str, int], tuple[str, ...]]:
    keys = dict(declared)
    inferred = set()
    shapes: dict[int, object] = {}
    for snap in snapshots:
        shape = snap.shape
        if shape is not None:
            if shapes.get(id(shape)) is shape:
                continue  # the same entries: the same answer
            shapes[id(shape)] = shape
        seen: set[str] = set()
        for entry in snap.entries:
            # a single-component entry cannot be keyed: its repeat is a plain duplicate
            if entry.name in seen and entry.name not in keys and len(entry.components) > 1:
                inferred.add(entry.name)
            seen.add(entry.name)
    for name in inferred:
        keys[name] = 1
    return keys, tuple(sorted(inferred))


def check_entries(
    snapshots: list[Snapshot], keys: Mapping[str, int], declared: Mapping[str, int], fail,
    clean: dict[int, object] | None = None,
) -> None:
    """Check the entries of ``snapshots`` against the keys; ``fail`` receives each complaint.

    ``clean`` remembers the shapes checked without a complaint (the same
    entries pass again); a caller that checks snapshot by snapshot passes
    the same dict every time.
    """
    arity: dict[str, tuple[int, Pos | None]] = {}
    short: set[str] = set()
    clean = {} if clean is None else clean  # shapes checked without a complaint: the same entries pass again
    complaints = [0]

    def complain(*args) -> None:
        complaints[0] += 1
        fail(*args)

    for snap in snapshots:
        shape = snap.shape
        if shape is not None and clean.get(id(shape)) is shape:
            continue
        before = complaints[0]
        _check_snapshot(snap, keys, declared, complain, arity, short)
        if shape is not None and complaints[0] == before:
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
