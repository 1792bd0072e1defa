"""``evolt explain --feature F``: the story of one action told for some of its features only.

:func:`only_features` keeps, of an :class:`~evolt_cli.tasks.explain.Explanation`
told in full (every occurrence), what is about the features asked for: per
occurrence the changes, appearances and disappearances of those features,
their transitions, the candidates proved for them and those eliminated;
the surviving candidates and the conditions of those features.  The counts
of occurrences stay those of the action; the count of eliminations is
recounted over what is kept.  Then the first ``limit`` occurrences are kept,
as ``explain`` keeps them.

A feature is named as the theory prints it (``r_pos``, ``obj_pos(param(1))``);
one the story never mentions is bad usage, with the features it does mention.
"""

from __future__ import annotations

import dataclasses
from typing import Sequence

from ..errors import UsageError
from .explain import Explanation, OccurrenceStory


def _about(text: str, features: frozenset[str]) -> bool:
    """Is a story line (``feature: candidate`` or ``feature (kind): <values>``) about one of ``features``?"""
    return any(text == f or text.startswith(f + ": ") or text.startswith(f + " (") for f in features)


def mentioned(story: Explanation) -> list[str]:
    """Every feature the story mentions, sorted."""
    out = {f for o in story.occurrences for f, _, _ in o.changes}
    out |= {f for o in story.occurrences for f in (*o.appeared, *o.disappeared)}
    out |= {t.split(" (", 1)[0] for o in story.occurrences for t in o.transitions}
    out |= {c.feature for c in story.conditions}
    out |= {s.split(": ", 1)[0] for s in story.surviving}
    return sorted(out)


def only_features(story: Explanation, features: Sequence[str], limit: int | None = None) -> Explanation:
    """The story about ``features`` only (module docs); ``story`` holds every occurrence."""
    known = mentioned(story)
    for f in features:
        if f not in known:
            raise UsageError(f"--feature {f}: the story of {story.action} never mentions it",
                             hint="its features: " + (", ".join(known) or "none"))
    wanted = frozenset(features)

    def keep(o: OccurrenceStory) -> OccurrenceStory:
        return dataclasses.replace(
            o,
            changes=tuple(c for c in o.changes if c[0] in wanted),
            appeared=tuple(f for f in o.appeared if f in wanted),
            disappeared=tuple(f for f in o.disappeared if f in wanted),
            transitions=tuple(t for t in o.transitions if _about(t, wanted)),
            proved=tuple(p for p in o.proved if _about(p, wanted)),
            eliminated=tuple(e for e in o.eliminated if _about(e.candidate, wanted)),
        )

    occurrences = [keep(o) for o in story.occurrences]
    shown = occurrences if limit is None else occurrences[:limit]
    return dataclasses.replace(
        story,
        occurrences=shown,
        shown=len(shown),
        surviving=tuple(s for s in story.surviving if _about(s, wanted)),
        eliminated_total=sum(len(o.eliminated) for o in occurrences),
        conditions=tuple(c for c in story.conditions if c.feature in wanted),
    )
