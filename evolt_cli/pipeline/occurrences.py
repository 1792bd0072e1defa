"""Pairing each action with its pre- and post-state (docs/logs.md#how-an-action-is-paired-with-its-states).

For an action at time ``t`` in episode ``e`` the pre-state is the latest
snapshot of ``e`` with time ``<= t`` and the post-state the earliest with
time ``> t``.  An occurrence is *skipped* when either state is missing, or
when another action of the same episode falls between the same two
snapshots: their effects cannot be told apart, so neither is evidence.

One automaton does it, :func:`pair_stream`, over facts sorted by (episode,
time); :func:`pair_actions` feeds it a log held in memory.
"""

from __future__ import annotations

from itertools import groupby
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

from ..logs.read import ActionFact, Log, Snapshot


@dataclass(frozen=True, slots=True)
class Occurrence:
    action: ActionFact
    pre: Snapshot
    post: Snapshot


@dataclass(frozen=True, slots=True)
class Skipped:
    action: ActionFact
    reason: str  # "no pre-state" | "no post-state" | "shares its states with another action"


def pair_actions(log: Log) -> Iterator[Occurrence | Skipped]:
    """Every action of a log held in memory, paired or skipped, by :func:`pair_stream`.

    The log's facts are laid out as the stream would bring them -- episode by
    episode in the log's order, each episode's snapshots and actions merged by
    time -- so memory and streaming pair by the one automaton.
    """

    def facts() -> Iterator[Snapshot | ActionFact]:
        for episode, actions in groupby(log.actions, key=lambda a: a.episode):
            snaps = log.snapshots.get(episode, ())
            i, n = 0, len(snaps)
            for act in actions:  # merged by time, a state before an action of the same time
                while i < n and snaps[i].time <= act.time:
                    yield snaps[i]
                    i += 1
                yield act
            yield from snaps[i:]

    return pair_stream(facts())


def pair_stream(
    facts: Iterable[Snapshot | ActionFact],
    check: Callable[[Snapshot | None, Snapshot], None] | None = None,
) -> Iterator[Occurrence | Skipped]:
    """docs/logs.md#how-an-action-is-paired-with-its-states on a sorted stream: pre-state latest <= t, post-state earliest > t.

    Actions wait in ``pending`` until a state later than them arrives; the
    ones that share a span between two states are skipped together, exactly
    as the in-memory pairing does.  ``check(prev, snapshot)`` sees every
    snapshot before it is used (streaming validates there).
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
        if check is not None:
            check(prev, fact)
        if len(pending) == 1 and pending[0].time < fact.time:  # the usual case, without the two lists
            ready, pending = pending, []
        elif pending:
            ready = [a for a in pending if a.time < fact.time]
            pending = [a for a in pending if a.time >= fact.time]
        else:
            ready = pending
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
