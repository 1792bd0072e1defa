"""Pairing each action with its pre- and post-state (SPEC 2.5).

For an action at time ``t`` in episode ``e`` the pre-state is the latest
snapshot of ``e`` with time ``<= t`` and the post-state the earliest with
time ``> t``.  Both are found by binary search over the episode's sorted time
stamps.  An occurrence is *skipped* when either state is missing, or when
another action of the same episode falls between the same two snapshots:
their effects cannot be told apart, so neither is evidence.
"""

from __future__ import annotations

from collections import Counter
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
    """Every action of the log, in (episode, time) order, paired or skipped."""
    spans: dict[tuple[str, int | None, int | None], int] = Counter()
    placed = []
    for act in log.actions:
        before, after = log.around(act.episode, act.time)
        spans[(act.episode, before, after)] += 1
        placed.append((act, before, after))
    for act, before, after in placed:
        if before is None:
            yield Skipped(act, "no pre-state")
        elif after is None:
            yield Skipped(act, "no post-state")
        elif spans[(act.episode, before, after)] > 1:
            yield Skipped(act, "shares its states with another action")
        else:
            states = log.snapshots[act.episode]
            yield Occurrence(act, states[before], states[after])


def pair_stream(
    facts: Iterable[Snapshot | ActionFact],
    check: Callable[[Snapshot | None, Snapshot], None] | None = None,
) -> Iterator[Occurrence | Skipped]:
    """SPEC 2.5 on a sorted stream: pre-state latest <= t, post-state earliest > t.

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
