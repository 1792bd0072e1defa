"""Step 4 of learning (docs/refinement.md#the-steps-of-learning): refining an action's theory occurrence by occurrence.

The theory of an action is a fold over its occurrences.  The accumulator,
:class:`Evolving`, holds a *pool*: every hypothesis still in the running, with
the number of occurrences it explained (its *hits*).  For a feature ``X`` the
occurrences that count are

* under ``--refine intersect`` (the paper's ``T = T_1 ∩ ... ∩ T_n``): every
  used occurrence -- one in which ``X`` did not change is a miss for all of
  ``X``'s hypotheses;
* under ``--refine changed``: the occurrences in which ``X`` changed.

A hypothesis enters the pool when it is proved freely at an occurrence and no
pooled hypothesis of the same clause and position has the same constants
(within the tolerance).  At every later occurrence that counts for its
feature it is proved again, its own clause with its constants bound (docs/background-knowledge.md#theory-constants), and a success is a hit.  At the end a hypothesis survives when its hits
are at least ``P`` times the occurrences that count for its feature (``P`` is
``--min-support`` under ``changed``, 1 under ``intersect``).  That is the whole
rule; :func:`dead` only saves work: a hypothesis is dropped, and a new one is
not admitted, as soon as even a hit at every remaining occurrence could not
bring it to ``P`` -- exact when the final counts are known (``totals``), and
with ``P = 1`` always exact (one miss is fatal whatever the final count).
Likewise, once its hits reach ``P`` times the final count it survives
whatever comes, and is not proved again.

The cost: every pooled hypothesis is proved at every occurrence that counts
until it is dead or settled.  With ``P = 1`` one miss kills it, so the work is
linear in the occurrences.  With ``P < 1`` and constants that differ at every
occurrence (noise beyond the tolerance), each of the first ``(1-P)*N``
occurrences admits a hypothesis that lives for up to ``(1-P)*N`` more
occurrences: about ``((1-P)*N)**2 / 2`` proofs.  No exact method can do
better without looking inside the relations: certifying that a hypothesis
misses ``P`` needs that many observed misses, and a miss is only known by
proving it.

Counts of changes, appearances and disappearances, and the set of features
present in every pre-state, are kept alongside, for ``action_changes``,
``action_preserves``, ``action_adds``, ``action_deletes`` and
``effect_support``.

>>> from evolt_cli.syntax.terms import Atom
>>> h = Hypothesis(Atom("x"), ("add_to", 3), 1)
>>> s = Evolving(); s.used = 2; s.pool = {Atom("x"): {slot(h): {h: 1}}}
>>> final_hypotheses(s, "intersect", 1.0)
frozenset()
>>> dead(1, 2, None, 1.0), dead(1, 2, None, 0.5), dead(1, 6, 10, 0.5), dead(1, 7, 10, 0.5)
(True, False, False, True)
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from ..syntax.terms import Term
from .effects import Effects
from .hypotheses import Hypothesis

SLACK = 1e-12
"""Float slack of the support test ``hits >= P * n``."""

Pool = dict[Term, dict[tuple, dict[Hypothesis, int]]]  # feature -> slot -> hypothesis -> hits


@dataclass
class Evolving:
    """The accumulator of the fold: what the final theory is decided from."""

    used: int = 0
    pool: Pool = field(default_factory=dict)
    changed: Counter = field(default_factory=Counter)
    appeared: Counter = field(default_factory=Counter)
    disappeared: Counter = field(default_factory=Counter)
    in_every_pre: frozenset[Term] | None = None

    def entries(self):
        """Every pooled ``(hypothesis, hits)``, in admission order per slot."""
        for slots in self.pool.values():
            for entries in slots.values():
                yield from entries.items()


def slot(h: Hypothesis) -> tuple:
    """What two hypotheses must share to be compared by their constants."""
    return (h.relation, h.param, tuple(name for name, _ in h.constants))


def count_effects(state: Evolving, eff: Effects, pre_features: frozenset[Term]) -> None:
    """One more used occurrence: its effects and its pre-state's features."""
    if state.in_every_pre is None:
        state.in_every_pre = pre_features
    elif not state.in_every_pre <= pre_features:
        state.in_every_pre = state.in_every_pre & pre_features
    state.used += 1
    for counter, features in ((state.changed, eff.changed), (state.appeared, eff.appeared),
                              (state.disappeared, eff.disappeared)):
        for feature in features:  # usually one or none: cheaper than Counter.update
            counter[feature] += 1


def counted(state: Evolving, feature: Term, mode: str) -> int:
    """How many occurrences so far count for ``feature``'s hypotheses."""
    return state.used if mode == "intersect" else state.changed[feature]


def required(mode: str, min_support: float) -> float:
    """The fraction of counted occurrences a hypothesis must explain."""
    return 1.0 if mode == "intersect" else min_support


def supported(hits: int, n: int, p: float) -> bool:
    """The survival test: at least the fraction ``p`` of ``n`` occurrences."""
    return n > 0 and hits >= p * n - SLACK


def dead(hits: int, n: int, total: int | None, p: float) -> bool:
    """Can a hypothesis with ``hits`` of ``n`` no longer survive?

    Even with a hit at each of the ``total - n`` occurrences still to come.
    With ``p = 1`` a single miss is fatal whatever ``total``; otherwise an
    unknown ``total`` (``None``) could grow without bound, so nothing is dead.
    """
    if p >= 1:
        return hits < n
    if total is None:
        return False
    return not supported(hits + (total - n), total, p)


def final_hypotheses(state: Evolving, mode: str, min_support: float) -> frozenset[Hypothesis]:
    """The hypotheses that survive refinement."""
    p = required(mode, min_support)
    return frozenset(h for h, hits in state.entries() if supported(hits, counted(state, h.feature, mode), p))
