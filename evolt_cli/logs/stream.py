"""Learning from logs too large to hold in memory (bounded memory).

A log of a million snapshots is hundreds of megabytes of text and several
gigabytes as Python objects, yet the method only ever looks at two adjacent
snapshots of an episode at a time.  For logs sorted by time within each
episode, EVOLT therefore streams:

1. The files are read in chunks of a few megabytes and their facts merged by
   ``(episode, time)``, ties in the order of the files; each file must
   already be in that order (episodes in their natural order, times never
   decreasing).  A small pairing automaton
   (:func:`~evolt_cli.pipeline.occurrences.pair_stream`) gives each action
   its pre- and post-state exactly as docs/logs.md#how-an-action-is-paired-with-its-states does in memory, and the
   ordinary learner folds the occurrences.  Snapshots are dropped once they
   are past.

   Streaming must cost no more than reading the log whole, so nothing here
   takes a Python step per fact that it can leave to C: a chunk's facts
   become merge items a run of one episode at a time (:func:`file_items`),
   and the chunks of all files are merged a batch at a time by ``list.sort``
   (:func:`merged_batches`), exactly as :func:`heapq.merge` would merge the
   facts one by one.  And the chunks of a file share what the reader
   recognised in earlier chunks (a bounded *lexicon*, see
   :func:`~evolt_cli.logs.fastread.read_text`): equal values and entry
   layouts are then the very same objects in every chunk, as in a file read
   whole, and the learner's memos, which go by identity, find them again.
2. Which names are keyed is decided by the *whole* input (a name repeating
   within some snapshot).  The first chunk of every file settles it almost
   always, so the pass itself decides from them, before it gives out its
   first fact (:func:`peek`: no reading of its own).  If a name first repeats later,
   :class:`KeysChanged` stops the learner, :func:`survey` reads everything
   once just for the keys, and learning starts again: two passes, still in
   bounded memory.

Anything unusual -- an error of any kind, a file whose episodes or times are
out of order, a repeated time stamp or key -- raises :class:`NotStreamable`,
and the caller learns in memory instead, which reports errors with their full
context.  Positions inside chunks are chunk-relative, which is harmless
precisely because no message is ever printed from this path.
"""

from __future__ import annotations

from bisect import bisect_right
from itertools import chain, compress, count, groupby, islice, repeat
from operator import attrgetter, is_not, itemgetter, le
from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator, Mapping

from .keys import KnownEntries, check_entries, decide_keys
from .records import DEFAULT_EPISODE, ActionFact, Reader, Snapshot, episode_key
from .fastread import read_text
from ..knowledge.types import TypeSystem

CHUNK_BYTES = 4 << 20
"""Text read per step of a pass; memory use grows with it, not with the log."""

SHAPES_LIMIT = 16_384
"""Entry layouts :class:`Watch` remembers as checked (then forgotten at once)."""

LEXICON_LIMIT = 32_768
"""Recognised texts a file's reading carries from chunk to chunk (then forgotten at once)."""

STREAM_ABOVE_BYTES = 64 << 20
"""``learn`` streams automatically when the logs together are larger."""


class NotStreamable(Exception):
    """This input must be learned in memory (the reason is the message)."""


def _cut(text: str) -> int:
    """Where a chunk may end: after the last line that ends a clause."""
    i = len(text)
    while True:
        i = text.rfind(".\n", 0, i)
        if i < 0:
            return -1
        if i == 0 or text[i - 1] in ")]'0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_":
            return i + 2


def read_chunks(
    path: str, types: TypeSystem, chunk_bytes: int | None = None, progress: Callable[[int], None] | None = None
) -> Iterator[Reader]:
    """The facts of ``path``, a few megabytes at a time, each chunk in a reader.

    Each chunk starts in the episode the previous one ended in, as the reader
    says (:func:`~evolt_cli.logs.fastread.read_text` returns it), so a marker
    may stand anywhere: indented, or on a line with other facts.  A chunk
    that reads with errors is retried once, joined to the next one (the cut
    may have fallen inside a comment); errors that remain raise
    :class:`NotStreamable` (retrying up to the end of the file would read it
    again and again: quadratic).  ``progress`` (if given) is told the
    characters of each block as it is read.
    """
    chunk_bytes = chunk_bytes or CHUNK_BYTES
    episode = DEFAULT_EPISODE
    lexicon: dict = {}  # the scan's caches, carried from chunk to chunk
    carry = ""
    try:
        fh = open(path, "r", encoding="utf-8-sig", newline="")  # -sig: skip a byte-order mark
    except OSError as exc:
        raise NotStreamable(str(exc)) from None
    with fh:
        at_eof = retried = False
        while not at_eof:
            block = fh.read(chunk_bytes)
            at_eof = block == ""
            if progress is not None and block:
                progress(len(block))
            text = carry + block
            cut = len(text) if at_eof else _cut(text)
            if cut < 0:
                carry = text
                continue
            piece, carry = text[:cut], text[cut:]
            reader = Reader(types)
            if sum(len(cache) for cache in lexicon.values()) > LEXICON_LIMIT:
                lexicon.clear()
            ends_in = read_text(reader, piece, path, episode, lexicon)
            if reader.errors:
                if at_eof or retried:  # once is enough for a cut inside a comment: no re-reading to the end
                    raise NotStreamable("the logs have errors")
                carry = piece + carry  # retry with more text
                retried = True
                continue
            retried = False
            episode = ends_in
            yield reader
    if carry.strip():
        raise NotStreamable("the logs end in the middle of a clause")


class KeysChanged(NotStreamable):
    """A name turned out to be keyed after some of its snapshots were learned."""


@dataclass
class Watch:
    """What the whole input decides, gathered chunk by chunk.

    ``keys`` are the keys in force.  With ``strict``, a name found repeating
    in a snapshot that is not keyed yet raises :class:`KeysChanged`: the
    features of earlier snapshots were computed without that key, so the
    learner must start again with the full survey.  While ``settling``, the
    first chunks of a pass, read before it gives out a fact, may still add
    keys (:func:`merged_facts` ends it); ``keys`` is changed in place, so
    whoever holds it sees them.
    """

    keys: dict[str, int]
    strict: bool = False
    inferred: set[str] = field(default_factory=set)
    counts: dict[str, int] = field(default_factory=dict)
    params: dict[str, tuple[str, ...]] = field(default_factory=dict)
    shapes: dict[int, object] = field(default_factory=dict)  # shapes whose component counts passed
    entries: dict[int, object] = field(default_factory=dict)  # entries whose component counts passed, by id
    last: tuple = ()  # the entries of the last snapshot that passed
    settling: bool = False

    def chunk(self, reader: Reader) -> None:
        _, names = decide_keys(reader.snapshots, self.keys)
        if names:
            if self.strict and not self.settling:
                raise KeysChanged("a name is keyed only later in the log")
            self.inferred.update(names)
            self.keys.update({name: 1 for name in names})
        counts, shapes, entries = self.counts, self.shapes, self.entries
        if len(shapes) > SHAPES_LIMIT:
            shapes.clear()
        if len(entries) > SHAPES_LIMIT * 8:
            entries.clear()
        for snap in reader.snapshots:
            shape = snap.shape
            if shape is not None and shapes.get(id(shape)) is shape:
                continue  # the same entries as a snapshot that passed (the shape is kept alive here)
            es, before = snap.entries, self.last
            if len(es) == len(before):  # (a planning state) only the entries that differ from the last ones, in C
                new = compress(es, map(is_not, es, before))
            else:
                new = es
            if not all(map(entries.__contains__, map(id, new))):  # all passed before: a new text of them passes
                for entry in es:
                    if counts.setdefault(entry.name, len(entry.components)) != len(entry.components):
                        raise NotStreamable("inconsistent entries")
                    entries[id(entry)] = entry  # kept alive, so that its id is not reused
            self.last = es
            if shape is not None:
                shapes[id(shape)] = shape
        params = self.params
        for act in reader.actions:
            types_of = tuple(p.type for p in act.params)
            if params.setdefault(act.name, types_of) != types_of:
                raise NotStreamable("inconsistent parameters")


_POS = attrgetter("pos")


def _facts_in_order(reader: Reader) -> list:
    """A chunk's facts in file order (the reader keeps each kind in file order: only a mix is sorted)."""
    facts = reader.snapshots + reader.actions
    if (not reader.actions or not reader.snapshots) and all(map(_POS, facts)):  # a Pos is true
        return facts
    facts.sort(key=lambda f: (f.pos.line, f.pos.column) if f.pos else (0, 0))
    return facts


def file_items(
    path: str, types: TypeSystem, index: int, watch: Watch, chunk_bytes=None, progress=None
) -> Iterator[list[tuple]]:
    """One file's facts as merge items, a list per chunk, checking that they are sorted.

    An item is ``(episode key, time, index, n, fact)``, ``n`` counting the
    file's facts: items of all files are ordered by these alone.  A fact out
    of order ends its chunk's list, and the *next* step raises
    :class:`NotStreamable`: the error comes when the merge wants that fact,
    as it would fact by fact.  The items of a run of one episode are built
    at once (``zip``), its order checked by ``map``: no Python step per fact.
    """
    episode = ek = last = None  # the episode of the last fact, its key and time
    seq = 0
    for reader in read_chunks(path, types, chunk_bytes, progress):
        watch.chunk(reader)
        items: list[tuple] = []
        wrong = False
        for name, run in groupby(_facts_in_order(reader), _EPISODE):
            if name != episode:
                key = episode_key(name)
                if ek is not None and key < ek:
                    wrong = True
                    break
                episode, ek, last = name, key, None
            facts = list(run)
            times = [f.time for f in facts]
            n = _in_order(times, last)
            if n < len(facts):
                wrong = True
                times, facts = times[:n], facts[:n]
            items += zip(repeat(ek), times, repeat(index), count(seq + 1), facts)
            seq += n
            if wrong:
                break
            last = times[-1]
        yield items
        if wrong:
            raise NotStreamable("time stamps decrease within an episode, or episodes are out of order")


_EPISODE = attrgetter("episode")


def _in_order(times: list, last) -> int:
    """How many of ``times`` come in order (never decreasing), after ``last`` (None: nothing before)."""
    if (last is None or last <= times[0]) and all(map(le, times, islice(times, 1, None))):
        return len(times)
    for n, time in enumerate(times):
        if last is not None and time < last:
            return n
        last = time
    return len(times)


def peek(files: Iterable[str], types: TypeSystem, declared: Mapping[str, int]) -> Watch:
    """A watch whose keys the first chunk of every file decides (usually all of them), read by the pass itself."""
    return Watch(dict(declared), settling=True)


def survey(files: Iterable[str], types: TypeSystem, declared: Mapping[str, int]) -> Watch:
    """A whole pass that only gathers keys and checks consistency and order."""
    watch = Watch(dict(declared))
    for i, path in enumerate(files):
        for _ in file_items(path, types, i, watch):
            pass
    return watch


def merged_facts(
    files: Iterable[str], types: TypeSystem, watch: Watch, progress: Callable[[int], None] | None = None
) -> Iterator[Snapshot | ActionFact]:
    """Every fact of every file, in (episode, time) order, read lazily (``progress`` told the characters read)."""
    streams = [file_items(p, types, i, watch, None, progress) for i, p in enumerate(files)]
    return chain.from_iterable(map(itemgetter(4), batch) for batch in _settled(merged_batches(streams), watch))


def _settled(batches: Iterator[list[tuple]], watch: Watch) -> Iterator[list[tuple]]:
    """``batches``, the watch settled once the first is made (every stream has given its first items)."""
    for batch in batches:
        watch.settling = False
        yield batch
    watch.settling = False


def merged_batches(streams: list[Iterator[list[tuple]]]) -> Iterator[list[tuple]]:
    """The items of sorted streams of item lists, merged: what :func:`heapq.merge` of their items gives.

    Every later item of a stream comes after the last item it has given so
    far, so the smallest of these last items, the *horizon*, is a safe
    bound: everything held up to it goes out at once, sorted (in C: the
    held runs are merged by ``list.sort``), and the stream that gave the
    horizon, now empty, is asked for its next list.  Each stream is asked
    just when fact-by-fact merging would ask it (when its last item has gone
    out), so its reading, checks and errors come at the same points.
    Memory: a list per stream, as a chunk's reader holds.
    """
    held: list[list[tuple]] = []
    live: list[Iterator[list[tuple]]] = []
    for stream in streams:  # the first items of every stream, in order
        for items in stream:
            if items:
                held.append(items)
                live.append(stream)
                break
    while live:
        j = min(range(len(held)), key=lambda i: held[i][-1])  # never equal: files differ
        horizon = held[j][-1]
        if len(held) == 1:
            batch, held[0] = held[0], []
        else:
            bound = horizon[:4]  # another stream's item is below it just when below the horizon (never equal)
            batch = []
            for i, items in enumerate(held):
                n = len(items) if i == j else bisect_right(items, bound)
                if n == len(items):
                    batch += items
                    held[i] = []
                elif n:
                    batch += items[:n]
                    del items[:n]
            batch.sort()
        yield batch
        for i in range(len(held)):  # only the horizon's stream is empty
            if held[i]:
                continue
            for items in live[i]:
                if items:
                    held[i] = items
                    break
        gone = [i for i, items in enumerate(held) if not items]
        for i in reversed(gone):
            del held[i], live[i]


def snapshot_check(keys: Mapping[str, int]) -> Callable[[Snapshot | None, Snapshot], None]:
    """What the in-memory reader would have refused, checked snapshot by snapshot.

    Given to :func:`~evolt_cli.pipeline.occurrences.pair_stream`: a repeated
    time stamp or key raises :class:`NotStreamable`, so the caller learns in
    memory and reports the error with its full context.
    """

    clean: dict[int, object] = {}  # shapes that passed: a snapshot of the same entries passes again
    known = KnownEntries()  # entries that passed: a new text of them passes too

    def check(prev: Snapshot | None, fact: Snapshot) -> None:
        if prev is not None and fact.time == prev.time:
            raise NotStreamable("a repeated time stamp")
        shape = fact.shape
        if shape is not None and clean.get(id(shape)) is shape:
            return  # what check_entries would skip, without a call
        problems: list = []
        if len(clean) > SHAPES_LIMIT:  # bounded, as the reader's own shapes are
            clean.clear()
        check_entries([fact], keys, {}, lambda *args: problems.append(args), clean, known)
        if problems:
            raise NotStreamable("a repeated key")

    return check
