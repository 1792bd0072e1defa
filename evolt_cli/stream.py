"""Learning from logs too large to hold in memory (bounded memory).

A log of a million snapshots is hundreds of megabytes of text and several
gigabytes as Python objects, yet the method only ever looks at two adjacent
snapshots of an episode at a time.  For logs sorted by time within each
episode, EVOLT therefore streams:

1. **Pass 1** reads every file in chunks of a few megabytes and keeps only
   what the whole input decides: which names are keyed (a name that repeats
   within one snapshot), each name's number of components, each action's
   parameter types, and, per file, the order of its episodes and whether time
   stamps never decrease.  Snapshots are dropped as soon as they are read.
2. **Pass 2** reads the files again and merges their facts by
   ``(episode, time)`` with :func:`heapq.merge`.  A small pairing automaton
   (:func:`pair_stream`) gives each action its pre- and post-state exactly as
   SPEC 2.5 does in memory, and the ordinary learner folds the occurrences.

Anything unusual -- an error of any kind, a file whose episodes or times are
out of order, a repeated time stamp or key -- raises :class:`NotStreamable`,
and the caller learns in memory instead, which reports errors with their full
context.  Positions inside chunks are chunk-relative, which is harmless
precisely because no message is ever printed from this path.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping

from .data import DEFAULT_EPISODE, ActionFact, Snapshot, _check_entries, _decide_keys, _Reader, episode_key
from .fastread import read_text
from .pipeline.occurrences import Occurrence, Skipped
from .printer import term_to_text
from .types import TypeSystem

CHUNK_BYTES = 4 << 20
"""Text read per step of a pass; memory use grows with it, not with the log."""

STREAM_ABOVE_BYTES = 64 << 20
"""``learn`` streams automatically when the logs together are larger."""


class NotStreamable(Exception):
    """This input must be learned in memory (the reason is the message)."""


def _episode_line(episode: str) -> str:
    return "" if episode == DEFAULT_EPISODE else f"episode({episode}).\n"


def _cut(text: str) -> int:
    """Where a chunk may end: after the last line that ends a clause."""
    i = len(text)
    while True:
        i = text.rfind(".\n", 0, i)
        if i < 0:
            return -1
        if i == 0 or text[i - 1] in ")]'0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_":
            return i + 2


def read_chunks(path: str, types: TypeSystem, chunk_bytes: int | None = None) -> Iterator[_Reader]:
    """The facts of ``path``, a few megabytes at a time, each chunk in a reader.

    Each chunk starts with the episode the previous one ended in.  A chunk
    that reads with errors is retried joined to the next one (the cut may have
    fallen inside a comment); errors that remain raise :class:`NotStreamable`.
    """
    chunk_bytes = chunk_bytes or CHUNK_BYTES
    episode = DEFAULT_EPISODE
    carry = ""
    try:
        fh = open(path, "r", encoding="utf-8", newline="")
    except OSError as exc:
        raise NotStreamable(str(exc)) from None
    with fh:
        at_eof = False
        while not at_eof:
            block = fh.read(chunk_bytes)
            at_eof = block == ""
            text = carry + block
            cut = len(text) if at_eof else _cut(text)
            if cut < 0:
                carry = text
                continue
            piece, carry = text[:cut], text[cut:]
            reader = _Reader(types)
            read_text(reader, _episode_line(episode) + piece, path)
            if reader.errors:
                if at_eof:
                    raise NotStreamable("the logs have errors")
                carry = piece + carry  # retry with more text
                continue
            facts = reader.snapshots[-1:] + reader.actions[-1:]
            last = max(facts, key=lambda f: f.pos.line if f.pos else 0) if facts else None
            episode = _final_episode(_episode_line(episode) + piece, episode, last)
            yield reader
    if carry.strip():
        raise NotStreamable("the logs end in the middle of a clause")


def _final_episode(piece: str, episode: str, last_fact) -> str:
    """The episode in force after ``piece``: its last marker, if any.

    Markers are found as lines starting with ``episode(``; the last fact read
    from the piece must agree with the result, else the input is unusual
    enough to be learned in memory.
    """
    at = piece.rfind("\nepisode(")
    if piece.startswith("episode(") and at < 0:
        at = -1
        start = 0
    elif at < 0:
        return episode if last_fact is None else last_fact.episode
    else:
        start = at + 1
    end = piece.find("\n", start)
    from .parser import parse_text

    try:
        clause = parse_text(piece[start : end if end >= 0 else len(piece)] + "\n", "<episode>")[0]
        found = term_to_text(clause.args[0])  # type: ignore[union-attr]
    except Exception:
        raise NotStreamable("an unusual episode marker") from None
    if last_fact is not None and last_fact.pos and last_fact.pos.line > piece.count("\n", 0, start) + 1:
        if last_fact.episode != found:
            raise NotStreamable("an unusual episode marker")
    return found


@dataclass
class Survey:
    """What pass 1 learns about the whole input."""

    keys: dict[str, int]
    inferred: tuple[str, ...]
    episodes: list[str]
    counts: dict[str, int] = field(default_factory=dict)
    params: dict[str, tuple[str, ...]] = field(default_factory=dict)


def _facts_in_order(reader: _Reader) -> list:
    facts = reader.snapshots + reader.actions
    facts.sort(key=lambda f: (f.pos.line, f.pos.column) if f.pos else (0, 0))
    return facts


def survey(files: Iterable[str], types: TypeSystem, declared: Mapping[str, int]) -> Survey:
    """Pass 1: keys, consistency and order, without keeping snapshots."""
    inferred: set[str] = set()
    counts: dict[str, int] = {}
    params: dict[str, tuple[str, ...]] = {}
    order: dict[str, list[str]] = {}
    for path in files:
        episodes: list[str] = order.setdefault(path, [])
        last: tuple[str, float] | None = None
        for reader in read_chunks(path, types):
            _, names = _decide_keys(reader.snapshots, declared)
            inferred.update(names)
            for snap in reader.snapshots:
                for entry in snap.entries:
                    if counts.setdefault(entry.name, len(entry.components)) != len(entry.components):
                        raise NotStreamable("inconsistent entries")
            for act in reader.actions:
                types_of = tuple(p.type for p in act.params)
                if params.setdefault(act.name, types_of) != types_of:
                    raise NotStreamable("inconsistent parameters")
            for fact in _facts_in_order(reader):
                if not episodes or episodes[-1] != fact.episode:
                    if fact.episode in episodes:
                        raise NotStreamable("an episode comes back later in a file")
                    episodes.append(fact.episode)
                    last = None
                if last is not None and fact.time < last[1]:
                    raise NotStreamable("time stamps decrease within an episode")
                last = (fact.episode, fact.time)
    all_episodes = sorted({e for eps in order.values() for e in eps}, key=episode_key)
    rank = {e: i for i, e in enumerate(all_episodes)}
    for eps in order.values():
        if [rank[e] for e in eps] != sorted(rank[e] for e in eps):
            raise NotStreamable("episodes are not in order")
    keys = dict(declared)
    keys.update({name: 1 for name in inferred if name not in keys})
    return Survey(keys, tuple(sorted(inferred)), all_episodes, counts, params)


def _stream_file(path: str, types: TypeSystem, rank: Mapping[str, int], index: int) -> Iterator[tuple]:
    seq = 0
    for reader in read_chunks(path, types):
        for fact in _facts_in_order(reader):
            seq += 1
            yield (rank[fact.episode], fact.time, index, seq, fact)


def merged_facts(files: Iterable[str], types: TypeSystem, episodes: list[str]) -> Iterator[Snapshot | ActionFact]:
    """Pass 2: every fact of every file, in (episode, time) order."""
    rank = {e: i for i, e in enumerate(episodes)}
    streams = [_stream_file(p, types, rank, i) for i, p in enumerate(files)]
    for *_, fact in heapq.merge(*streams, key=lambda item: item[:4]):
        yield fact


def pair_stream(facts: Iterable[Snapshot | ActionFact], keys: Mapping[str, int]) -> Iterator[Occurrence | Skipped]:
    """SPEC 2.5 on a sorted stream: pre-state latest <= t, post-state earliest > t.

    Actions wait in ``pending`` until a state later than them arrives; the
    ones that share a span between two states are skipped together, exactly
    as the in-memory pairing does.
    """
    episode: str | None = None
    prev: Snapshot | None = None
    pending: list[ActionFact] = []
    for fact in facts:
        if fact.episode != episode:
            yield from _unpaired(pending, prev)
            episode, prev, pending = fact.episode, None, []
        if isinstance(fact, ActionFact):
            pending.append(fact)
            continue
        if prev is not None and fact.time == prev.time:
            raise NotStreamable("a repeated time stamp")
        problems: list = []
        _check_entries([fact], keys, {}, lambda *args: problems.append(args))
        if problems:
            raise NotStreamable("a repeated key")
        ready = [a for a in pending if a.time < fact.time]
        pending = [a for a in pending if a.time >= fact.time]
        if prev is None:
            for a in ready:
                yield Skipped(a, "no pre-state")
        elif len(ready) == 1:
            yield Occurrence(ready[0], prev, fact)
        else:
            for a in ready:
                yield Skipped(a, "shares its states with another action")
        prev = fact
    yield from _unpaired(pending, prev)


def _unpaired(pending: list[ActionFact], prev: Snapshot | None) -> Iterator[Skipped]:
    for a in pending:
        yield Skipped(a, "no pre-state" if prev is None else "no post-state")
