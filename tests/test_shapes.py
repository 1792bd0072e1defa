"""Shortcuts of reading and of --jobs against the plain paths (issue 15).

* ``Snapshot.shape``: feature maps, ``check_entries`` and ``decide_keys``
  worked out once per shape must give what they give snapshot by snapshot
  (the shapes stripped), errors included, in the same order.
* ``plan_shares`` / ``read_share``: the shares of a log, read one by one,
  hold exactly the snapshots and actions (with their positions) of reading
  the whole log, whatever markers, comments and quotes the text has.
"""

from __future__ import annotations

from collections import Counter

import dataclasses

from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.run.pool import plan_shares, read_share
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs import fastread
from evolt_cli.logs.keys import check_entries, decide_keys
from evolt_cli.logs.records import FeatureCache, Reader, entry_pos, features_of

TYPES = load_bk([], True).types

ENTRY = st.sampled_from([
    "[x, 1:num]", "[x, 2:num]", "[x, 1:num, 2:num]", "[p, [1,2]:pos]", "[o, a:obj, 1:num]",
    "[o, b:obj, 1:num]", "[o, a:obj, 2:num]", "[o, a:obj]", "[q, none:obj]",
])
BODY = st.lists(ENTRY, max_size=4).map(lambda es: "[" + ", ".join(es) + "]")


def _text(bodies: list[str], markers: list[int]) -> str:
    lines = []
    for t, body in enumerate(bodies):
        if t in markers:
            lines.append(f"episode(e{t}).")
        lines.append(f"state_spec({t}, {body}).")
        if t % 3 == 1:
            lines.append(f"action(go, {t}, [{t}:num]).")
    return "\n".join(lines) + "\n"


def _read(text: str) -> Reader:
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    return reader


def _errors(snapshots, keys):
    out = []
    check_entries(snapshots, keys, {}, lambda *args: out.append(args))
    return out


def _plain(s):
    """The snapshot as the Lark path builds it: no shape, its own entries with their positions."""
    entries = tuple(dataclasses.replace(e, pos=entry_pos(s, i)) for i, e in enumerate(s.entries))
    return dataclasses.replace(s, entries=entries, shape=None, at=None)


@settings(deadline=None, max_examples=60)
@given(st.lists(st.lists(BODY, min_size=1, max_size=3), min_size=1, max_size=6).map(lambda runs: [b for r in runs for b in r * 2]))
def test_shapes_give_what_snapshots_give(bodies):
    snaps = _read(_text(bodies, [])).snapshots
    assert any(s.shape is not None for s in snaps)
    plain = [_plain(s) for s in snaps]
    for declared in ({}, {"o": 1}):
        keys, inferred = decide_keys(snaps, declared)
        assert (keys, inferred) == decide_keys(plain, declared)
        assert _errors(snaps, keys) == _errors(plain, keys)
        cache = FeatureCache(keys, shapes=2)  # tiny: shapes are forgotten and met again
        for s in snaps:
            assert cache(s) == features_of(s, keys)


SCRAP = st.sampled_from([
    "", "% episode(x).\n", "/* episode(y).\n*/\n", ":- x('\\\nepisode(z).').\n", "% it's\n", "\n",
])


@settings(deadline=None, max_examples=40)
@given(st.lists(BODY, min_size=2, max_size=12), st.sets(st.integers(0, 11)), st.lists(SCRAP, max_size=4), st.integers(2, 4))
def test_shares_read_what_the_whole_log_holds(tmp_path_factory, bodies, markers, scraps, jobs):
    text = _text(bodies, sorted(markers))
    lines = text.splitlines(keepends=True)
    for i, scrap in enumerate(scraps):  # comments and quotes between facts
        lines.insert(min(len(lines), 2 * i + 1), scrap)
    text = "".join(lines)
    path = tmp_path_factory.mktemp("shares") / "log.pl"
    path.write_text(text)
    whole = Reader(TYPES)
    fastread.read_text(whole, text, str(path))
    shares = plan_shares([str(path)], jobs)
    assert shares is not None and len(shares) <= jobs
    parts = [read_share(s, TYPES) for s in shares]
    key = lambda f: (f.episode, f.time, f.pos)  # noqa: E731
    # an episode cut into time windows: the snapshot at the cut is in both windows, and only it
    cuts = {(p[4], p[5].hi) for sh in shares for p in sh.pieces if p[5] is not None and p[5].hi is not None}
    twice = Counter(key(s) for r in parts for s in r.snapshots)
    assert all(n == 1 or (n == 2 and k[:2] in cuts) for k, n in twice.items()), twice
    got_snaps = sorted({key(s): s for r in parts for s in r.snapshots}.values(), key=key)
    assert [(s, s.pos) for s in got_snaps] == [(s, s.pos) for s in sorted(whole.snapshots, key=key)]
    got_acts = sorted((a for r in parts for a in r.actions), key=key)
    assert [(a, a.pos) for a in got_acts] == [(a, a.pos) for a in sorted(whole.actions, key=key)]
    assert not whole.errors and not any(r.errors for r in parts)  # an error in a share: the whole log is read
