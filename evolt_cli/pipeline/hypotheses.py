"""Step 3 of SPEC 6: which background relations explain a transition.

Every triplet is tried against every arity-3 candidate relation, every pair
against every arity-2 one.  Type matching comes first because it is cheap and
prunes most of the space: a relation over positions is never proved on an
angle.  Only then is the relation's body proved by the engine.  Every clause and
every solution counts, so one relation may contribute several hypotheses that
differ in their solved theory constants.

A hypothesis is the tuple ``(feature, relation, parameter position,
constants)``.  When an action's theory is already known (after its first
occurrence under ``--refine intersect``), only the surviving hypotheses are
re-proved, each with its constants bound beforehand (SPEC 5.3): this is both
the paper's semantics and the reason learning stays cheap on long logs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping

from ..bk import Relation
from ..engine import Context, Engine
from ..terms import Term
from ..tolerance import Tolerance
from ..types import TypeSystem, Value
from .transitions import Transition

Constants = tuple[tuple[str, "int | float"], ...]


@dataclass(frozen=True, slots=True)
class Hypothesis:
    feature: Term
    relation: tuple[str, int]
    param: int  # 0: the parameter-free pair; i: action parameter i
    constants: Constants = ()


def constants_match(a: Constants, b: Constants, tol: Tolerance) -> bool:
    return len(a) == len(b) and all(
        na == nb and tol.eq(float(va), float(vb)) for (na, va), (nb, vb) in zip(a, b)
    )


def same_hypothesis(a: Hypothesis, b: Hypothesis, tol: Tolerance) -> bool:
    """Equal but for constant values within the tolerance."""
    return (
        a.feature == b.feature
        and a.relation == b.relation
        and a.param == b.param
        and constants_match(a.constants, b.constants, tol)
    )


@dataclass
class Prover:
    """The engine plus what it needs to try relations on transitions quickly."""

    engine: Engine
    types: TypeSystem
    relations: Mapping[tuple[str, int], Relation]
    tol: Tolerance
    _fits: dict[tuple[tuple[str, int], tuple[str, ...]], bool] = field(default_factory=dict)

    def fits(self, key: tuple[str, int], args: tuple[Value, ...]) -> bool:
        """Does some clause of the relation accept values of these types?"""
        types = tuple(v.type for v in args)
        memo = (key, types)
        found = self._fits.get(memo)
        if found is None:
            heads = self.relations[key].head_types
            found = any(
                all(self.types.matches(t, d) for t, d in zip(types, head)) for head in heads
            )
            self._fits[memo] = found
        return found

    def solutions(self, key, trans: Transition, ctx: Context, constants=None) -> tuple[Constants, ...]:
        outcome = self.engine.prove(self.relations[key], trans.args, ctx, constants)
        if outcome.step_limited or outcome.error is not None:
            return ()
        return tuple(s.constants for s in outcome.solutions)


def hypotheses(
    trans: tuple[Transition, ...],
    ctx: Context,
    prover: Prover,
    survivors: Iterable[Hypothesis] | None = None,
) -> frozenset[Hypothesis]:
    """The occurrence's theory; with ``survivors``, only those are re-checked."""
    if survivors is not None:
        return _recheck(trans, ctx, prover, survivors)
    found = set()
    for t in trans:
        arity = 2 if t.value is None else 3
        for key in prover.relations:
            if key[1] != arity or not prover.fits(key, t.args):
                continue
            for consts in prover.solutions(key, t, ctx):
                found.add(Hypothesis(t.feature, key, t.param, consts))
    return frozenset(found)


def _recheck(trans, ctx, prover: Prover, survivors: Iterable[Hypothesis]) -> frozenset[Hypothesis]:
    by_slot = {(t.feature, t.param): t for t in trans}
    kept = set()
    for h in survivors:
        t = by_slot.get((h.feature, h.param))
        if t is None or not prover.fits(h.relation, t.args):
            continue
        sols = prover.solutions(h.relation, t, ctx, dict(h.constants) if h.constants else None)
        if any(constants_match(c, h.constants, prover.tol) for c in sols):
            kept.add(h)
    return frozenset(kept)
