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
from typing import Iterator

from ..data import ActionFact, Log, Snapshot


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
