"""Shortcuts for planning logs (issue 26) against the plain paths.

A log written by ``evolt import pddl`` has a new entries text in every
snapshot, one entry a line, most entries the very objects of the snapshot
before.  Three shortcuts read it; each must give what the plain path gives:

* ``Recogniser.one_a_line`` splits such a body at once, and
  ``Recogniser.one_line`` a body written on one line (the converted route's)
  (``fastlex.ONE_A_LINE``): the same entries and the same layout (so the
  same entry positions) as reading the body entry by entry, and what Lark
  reads;
* ``KnownEntries`` lets ``check_entries`` pass a snapshot of known entries
  without checking it entry by entry: the same complaints, in the same
  order, as checking every snapshot (also one snapshot at a time, as the
  stream does);
* ``decide_keys`` skips a snapshot in which only keyed names repeat: the
  same keys as the plain loop;
* ``FeatureCache`` makes a new shape's map from the pairs its entries gave
  before: the map ``features_of`` makes, in the same order.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fastread import TYPES, _entry, _key, assert_same

from evolt_cli.logs import fastlex, fastread
from evolt_cli.logs.fastlex import Recogniser
from evolt_cli.logs.features import FeatureCache, features_of
from evolt_cli.logs.keys import KnownEntries, check_entries, decide_keys
from evolt_cli.logs.records import Reader

_consistent = st.sampled_from(
    [
        "[at, d1:obj, p0:obj, 1:bool]", "[at, d1:obj, p1:obj, 0:bool]", "[at, d2:obj, p0:obj, 0:bool]",
        "['drive-time', s0:obj, s1:obj, 25:num]", "[driven, 0:num]", "[empty, t1:obj, 1:bool]", "[x, 1:num]",
        "[o, a:obj, 1:num]", "[o, b:obj, 2:num]",
    ]
)
# entries that disagree with the others (components, key) or repeat a key of them
_odd = st.sampled_from([
    "[driven, 7:num, 1:num]", "[at, d1:obj]", "[x, 1:num, 2:num]", "[o, a:obj]", "[empty, 1:num]",
    "[at, d1:obj, p0:obj, 0:bool]", "[driven, 7:num]", "[x, 2:num]", "[o, a:obj, 2:num]",
])
_good = st.one_of(*[_consistent] * 12, _odd)
_indent = st.sampled_from(["    ", "    ", "  ", "", "\t", " \t"])


@st.composite
def _body(draw):
    """A body mostly one entry a line; sometimes a near miss (another indent, a blank, an odd entry)."""
    indent = draw(_indent)
    entries = draw(st.lists(st.one_of(*[_good] * 8, _entry()), min_size=1, max_size=8))
    sep = ",\n" + indent
    if draw(st.integers(0, 6)) == 0:
        sep = draw(st.sampled_from([", ", ",\n" + indent + " ", " ,\n" + indent, ",\r\n" + indent]))
    tail = draw(st.sampled_from(["\n"] * 8 + ["  \n", "", "\n  "]))
    return "\n" + indent + sep.join(entries) + tail


@st.composite
def _line_body(draw):
    """A body on one line, ``E1, E2, ...``; sometimes a near miss (another separator, a blank at an end)."""
    entries = draw(st.lists(st.one_of(*[_good] * 8, _entry()), min_size=1, max_size=8))
    sep = ", " if draw(st.integers(0, 5)) else draw(st.sampled_from([",", " , ", ",  ", ",\t", "], [", ", \n"]))
    ends = draw(st.sampled_from([("", "")] * 6 + [(" ", ""), ("", " "), ("", ","), ("x", "")]))
    return ends[0] + sep.join(entries) + ends[1]


_bodies = st.one_of(_body(), _line_body())


def _with(flag: bool, fn, *args):
    was, fastlex.ONE_A_LINE = fastlex.ONE_A_LINE, flag
    try:
        return fn(*args)
    finally:
        fastlex.ONE_A_LINE = was


def _layout(found):
    if found is None:
        return None
    entries, layout = found
    return entries, [layout[i] for i in range(len(layout))]


@settings(max_examples=400, deadline=None)
@given(_bodies)
def test_a_body_one_entry_a_line_splits_as_it_reads_entry_by_entry(body):
    fast = _with(True, lambda: _layout(Recogniser(Reader(TYPES)).body(body)))
    plain = _with(False, lambda: _layout(Recogniser(Reader(TYPES)).body(body)))
    assert fast == plain


def _text(bodies: list[str]) -> str:
    return "".join(f"state_spec({t}, [{body}]).\naction(go, {t}, []).\n" for t, body in enumerate(bodies))


def _read(text: str, one_a_line: bool = True) -> Reader:
    def read():
        reader = Reader(TYPES)
        fastread.read_text(reader, text, "log.pl")
        return reader

    return _with(one_a_line, read)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_bodies, min_size=1, max_size=5))
def test_a_planning_log_reads_as_entry_by_entry_and_as_lark_reads_it(bodies):
    text = _text(bodies * 2)
    fast, plain = _read(text), _read(text, False)
    assert _key(fast) == _key(plain)
    assert [s.at for s in fast.snapshots] == [s.at for s in plain.snapshots]
    assert_same(text)


class _Never(KnownEntries):
    """The plain path: no snapshot passes without its entry-by-entry check."""

    def passes(self, snap, keys) -> bool:
        return False


def _complaints(snapshots, keys, known) -> list:
    out: list = []
    check_entries(snapshots, keys, {}, lambda *args: out.append(args), None, known)
    return out


def _one_by_one(snapshots, keys, known) -> list:
    """What the stream's check sees: one snapshot a call, the same ``clean`` and ``known``."""
    clean: dict = {}
    out = []
    for snap in snapshots:
        got: list = []
        check_entries([snap], keys, {}, lambda *args: got.append(args), clean, known)
        out.append(got)
    return out


def _plain_decide(snapshots, declared):
    keys, inferred = dict(declared), set()
    for snap in snapshots:
        seen: set = set()
        for entry in snap.entries:
            if entry.name in seen and entry.name not in keys and len(entry.components) > 1:
                inferred.add(entry.name)
            seen.add(entry.name)
    keys.update({name: 1 for name in inferred})
    return keys, tuple(sorted(inferred))


_planning_keys = {"at": 2, "o": 1, "empty": 1, "drive-time": 2}
_keys = st.sampled_from([_planning_keys] * 4 + [{}, {"at": 2}, {"at": 3, "driven": 1}, {"x": 1}])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.lists(_good, min_size=1, max_size=7, unique=True), min_size=1, max_size=8), _keys, st.randoms())
def test_known_entries_give_the_complaints_of_the_plain_check(snapshots, declared, rnd):
    # the same entry texts again and again, shuffled: the fast reader shares their entries
    bodies = ["\n    " + ",\n    ".join(rnd.sample(es, len(es))) + "\n" for es in snapshots for _ in range(2)]
    snaps = _read(_text(bodies)).snapshots
    assert decide_keys(snaps, declared) == _plain_decide(snaps, declared)
    keys, _ = decide_keys(snaps, declared)
    assert _complaints(snaps, keys, KnownEntries()) == _complaints(snaps, keys, _Never())
    assert _one_by_one(snaps, keys, KnownEntries()) == _one_by_one(snaps, keys, _Never())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(_good, min_size=1, max_size=7, unique=True), min_size=1, max_size=8), _keys, st.randoms(),
    st.sampled_from([(1, 1), (2, 3), (4096, 100_000)]),
)
def test_feature_maps_made_of_known_entries_are_those_of_features_of(snapshots, declared, rnd, limits):
    bodies = ["\n    " + ",\n    ".join(rnd.sample(es, len(es))) + "\n" for es in snapshots for _ in range(2)]
    snaps = _read(_text(bodies)).snapshots
    keys, _ = decide_keys(snaps, declared)
    shapes, entries = limits  # tiny: shapes and entries are forgotten and met again
    cache = FeatureCache(keys, shapes=shapes, entries=entries)
    for snap in snaps + snaps[::-1]:
        assert list(cache(snap).items()) == list(features_of(snap, keys).items())


_GROUNDINGS = ["at, d1:obj, p0:obj", "at, d1:obj, p1:obj", "at, d2:obj, p0:obj", "empty, t1:obj", "o, a:obj"]


@st.composite
def _walk(draw):
    """States of a walk: every grounding each time (a closed world), a few values changing from one to the next;
    now and then an entry of another feature (another grounding, one more value) or a repeated grounding."""
    values = [draw(st.integers(0, 1)) for _ in _GROUNDINGS]
    states = []
    for _ in range(draw(st.integers(1, 8))):
        for i in draw(st.lists(st.integers(0, len(values) - 1), max_size=2)):
            values[i] = 1 - values[i]
        entries = [f"[{g}, {v}:num]" for g, v in zip(_GROUNDINGS, values)]
        odd = draw(st.integers(0, 8))
        if odd == 0:
            entries[draw(st.integers(0, len(entries) - 1))] = draw(st.sampled_from(_GROUNDINGS)).join("[]").replace("]", ", 1:num, 2:num]")
        elif odd == 1:
            entries[draw(st.integers(0, len(entries) - 1))] = "[" + draw(st.sampled_from(_GROUNDINGS)) + ", 5:num]"
        entries.append("[driven, " + str(draw(st.integers(0, 3))) + ":num]")
        states.append("\n    " + ",\n    ".join(entries) + "\n")
    return states


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_walk(), _keys)
def test_feature_maps_patched_from_the_last_are_those_of_features_of(bodies, declared):
    snaps = _read(_text(bodies)).snapshots
    keys, _ = decide_keys(snaps, declared)
    cache = FeatureCache(keys)
    for snap in snaps + snaps[::-1]:
        assert list(cache(snap).items()) == list(features_of(snap, keys).items())


def _plain_watch_passes(snapshots) -> bool:
    counts: dict = {}
    return all(counts.setdefault(e.name, len(e.components)) == len(e.components) for s in snapshots for e in s.entries)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_walk(), min_size=1, max_size=3), _keys)
def test_walks_are_checked_counted_and_keyed_as_the_plain_loops_do(walks, declared):
    """decide_keys, the stream's Watch and check, and the census skip what the last snapshot settled: same answers."""
    from evolt_cli.logs.census import census_of
    from evolt_cli.logs.records import entry_pos
    from evolt_cli.logs.stream import NotStreamable, Watch

    readers = [_read(_text(bodies)) for bodies in walks]
    snaps = [s for r in readers for s in r.snapshots]
    assert decide_keys(snaps, declared) == _plain_decide(snaps, declared)
    keys, _ = decide_keys(snaps, declared)
    watch = Watch(dict(keys))
    try:
        for reader in readers:
            watch.chunk(reader)
        passed = True
    except NotStreamable:
        passed = False
    assert passed == _plain_watch_passes(snaps)
    assert _one_by_one(snaps, keys, KnownEntries()) == _one_by_one(snaps, keys, _Never())
    census = census_of(snaps)
    first: dict = {}
    for s in snaps:
        for i, e in enumerate(s.entries):
            first.setdefault(e.name, entry_pos(s, i))
    assert dict(census.counts) == {n: sum(any(e.name == n for e in s.entries) for s in snaps) for n in first}
    assert census.first == first and census.total == len(snaps)
