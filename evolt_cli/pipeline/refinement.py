"""Step 4 of SPEC 6: refining an action's theory occurrence by occurrence.

The theory of an action is a fold over its occurrences.  Each occurrence
contributes its effects and the hypotheses proved on its transitions; the
:class:`Evolving` state keeps what is needed to decide the final theory:

* ``--refine intersect`` (the paper's equation ``T = T_1 ∩ ... ∩ T_n``): the
  surviving hypotheses are those proved in *every* occurrence.  A feature that
  did not change in some occurrence has no transition there, so it loses all
  its candidates.
* ``--refine changed``: per feature, hypotheses are counted over the
  occurrences in which that feature changed; with ``--min-support P`` a
  hypothesis survives when it explains at least the fraction ``P`` of them.

Counts of changes, appearances and disappearances, and the set of features
present in every pre-state, are kept alongside, for ``action_changes``,
``action_preserves``, ``action_adds``, ``action_deletes`` and
``effect_support``.

>>> from evolt_cli.syntax.terms import Atom
>>> h = Hypothesis(Atom("x"), ("add_to", 3), 1)
>>> e = Effects(frozenset({Atom("x")}), frozenset(), frozenset(), frozenset())
>>> s = refine(Evolving(), e, frozenset({h}), frozenset({Atom("x")}), "intersect")
>>> s = refine(s, e, frozenset(), frozenset({Atom("x")}), "intersect")
>>> s.used, s.survivors
(2, frozenset())
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace

from ..syntax.terms import Term
from ..knowledge.tolerance import Tolerance
from .effects import Effects
from .hypotheses import Hypothesis, constants_match


@dataclass
class Evolving:
    """The accumulator of the fold: what the final theory is decided from."""

    used: int = 0
    survivors: frozenset[Hypothesis] | None = None  # intersect
    support: tuple[tuple[Hypothesis, int], ...] = ()  # changed: representative, count
    changed: Counter = field(default_factory=Counter)
    appeared: Counter = field(default_factory=Counter)
    disappeared: Counter = field(default_factory=Counter)
    in_every_pre: frozenset[Term] | None = None

    def support_of(self) -> dict[Hypothesis, int]:
        return dict(self.support)


def merge_support(
    support: tuple[tuple[Hypothesis, int], ...], found: frozenset[Hypothesis], tol: Tolerance
) -> tuple[tuple[Hypothesis, int], ...]:
    """Add one to every pooled hypothesis matched (within tolerance) by ``found``."""
    pool = list(support)
    index: dict[tuple, list[int]] = {}
    for i, (h, _) in enumerate(pool):
        index.setdefault(_slot(h), []).append(i)
    for h in sorted(found, key=repr):
        match = next(
            (i for i in index.get(_slot(h), []) if constants_match(pool[i][0].constants, h.constants, tol)),
            None,
        )
        if match is None:
            index.setdefault(_slot(h), []).append(len(pool))
            pool.append((h, 1))
        else:
            rep, n = pool[match]
            pool[match] = (rep, n + 1)
    return tuple(pool)


def _slot(h: Hypothesis) -> tuple:
    return (h.feature, h.relation, h.param, tuple(name for name, _ in h.constants))


def refine(
    state: Evolving,
    eff: Effects,
    found: frozenset[Hypothesis],
    pre_features: frozenset[Term],
    mode: str,
    tol: Tolerance = Tolerance(),
) -> Evolving:
    """Fold one used occurrence (its effects and hypotheses) into the theory.

    The accumulator is updated in place (and returned): a log has millions of
    occurrences, and copying the counters for each would dominate the cost.
    """
    if state.in_every_pre is None:
        state.in_every_pre = pre_features
    elif not state.in_every_pre <= pre_features:
        state.in_every_pre = state.in_every_pre & pre_features
    state.used += 1
    state.changed.update(eff.changed)
    if eff.appeared:
        state.appeared.update(eff.appeared)
    if eff.disappeared:
        state.disappeared.update(eff.disappeared)
    if mode == "intersect":
        state.survivors = found if state.survivors is None else _intersect(state.survivors, found, tol)
    else:
        state.support = merge_support(state.support, found, tol)
    return state


def _intersect(old: frozenset[Hypothesis], found: frozenset[Hypothesis], tol: Tolerance) -> frozenset[Hypothesis]:
    if old <= found:
        return old
    by_slot: dict[tuple, list[Hypothesis]] = {}
    for h in found:
        by_slot.setdefault(_slot(h), []).append(h)
    return frozenset(
        h for h in old if any(constants_match(h.constants, g.constants, tol) for g in by_slot.get(_slot(h), ()))
    )


def final_hypotheses(state: Evolving, mode: str, min_support: float) -> frozenset[Hypothesis]:
    """The hypotheses that survive refinement."""
    if mode == "intersect":
        return state.survivors or frozenset()
    return frozenset(
        h
        for h, n in state.support
        if state.changed[h.feature] and n >= min_support * state.changed[h.feature] - 1e-12
    )


def merge(first: Evolving, second: Evolving, mode: str, tol: Tolerance = Tolerance()) -> Evolving:
    """Combine the states of two runs over consecutive parts of the log.

    Intersection of survivors and sums of counts are associative, so episodes
    can be learned apart and merged in episode order; the earlier part's
    constant values are kept, as a sequential run would keep them.
    """
    if first.used == 0:
        return second
    if second.used == 0:
        return first
    if first.in_every_pre is None or second.in_every_pre is None:
        every_pre = first.in_every_pre if second.in_every_pre is None else second.in_every_pre
    else:
        every_pre = first.in_every_pre & second.in_every_pre
    merged = replace(
        first,
        used=first.used + second.used,
        changed=first.changed + second.changed,
        appeared=first.appeared + second.appeared,
        disappeared=first.disappeared + second.disappeared,
        in_every_pre=every_pre,
    )
    if mode == "intersect":
        return replace(merged, survivors=_intersect(first.survivors or frozenset(), second.survivors or frozenset(), tol))
    pool = list(first.support)
    for h, n in second.support:
        for i, (g, m) in enumerate(pool):
            if _slot(g) == _slot(h) and constants_match(g.constants, h.constants, tol):
                pool[i] = (g, m + n)
                break
        else:
            pool.append((h, n))
    return replace(merged, support=tuple(pool))
