"""Step 2 of learning (docs/refinement.md#the-steps-of-learning): transitions, the evidence a relation must explain.

For each feature ``X`` that changed (present in both states), the occurrence
offers one *triplet* ``<pre(X), a_i, post(X)>`` per action parameter ``a_i``
and one parameter-free *pair* ``<pre(X), post(X)>``.  Triplets are tried
against arity-3 candidate relations, pairs against arity-2 ones.  Features that
appeared or disappeared have no before/after value and get no transitions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..syntax.terms import Term
from ..knowledge.types import Value
from .effects import Effects


@dataclass(frozen=True, slots=True)
class Transition:
    feature: Term
    before: Value
    after: Value
    param: int  # 0 for the pair, i (from 1) for the triplet with parameter i
    value: Value | None  # the parameter's value, None for the pair

    @property
    def args(self) -> tuple[Value, ...]:
        if self.value is None:
            return (self.before, self.after)
        return (self.before, self.value, self.after)


def transitions(
    eff: Effects,
    pre: Mapping[Term, Value],
    post: Mapping[Term, Value],
    params: tuple[Value, ...],
) -> tuple[Transition, ...]:
    out = []
    for feature in eff.changed:
        before, after = pre[feature], post[feature]
        out.append(Transition(feature, before, after, 0, None))
        for i, value in enumerate(params, start=1):
            out.append(Transition(feature, before, after, i, value))
    return tuple(out)
