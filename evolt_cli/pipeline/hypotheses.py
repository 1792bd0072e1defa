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

from ..knowledge.bk import Relation
from ..knowledge.engine import Context, Engine
from ..syntax.terms import Atom, Struct, Term
from ..knowledge.tolerance import Tolerance
from ..knowledge.types import TypeSystem, Value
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


MEMO_LIMIT = 100_000
"""Proofs remembered per run (then forgotten at once, so memory stays bounded)."""

_CONTEXT = {("pre", 2), ("post", 2), ("param", 2)}


def _goals(body: Term):
    stack = [body]
    while stack:
        t = stack.pop()
        if isinstance(t, Struct):
            yield (t.name, len(t.args))
            stack.extend(a for a in t.args if isinstance(a, (Struct, Atom)))
        elif isinstance(t, Atom):
            yield (t.name, 0)


def _reads_context(key: tuple[str, int], predicates: Mapping[tuple[str, int], tuple]) -> bool:
    """Could proving ``key`` call pre/2, post/2 or param/2 (or an unknown goal)?

    A proof of a context-free relation depends only on its arguments, so its
    result can be remembered.  A body that uses ``call/N`` could build any goal
    at run time, so it counts as reading the context.
    """
    seen = {key}
    todo = [key]
    while todo:
        for clause in predicates.get(todo.pop(), ()):
            for goal in _goals(clause.body):
                if goal in _CONTEXT or (goal[0] == "call" and goal[1] >= 1):
                    return True  # call/N may build any goal at run time
                if goal in predicates and goal not in seen:
                    seen.add(goal)
                    todo.append(goal)
    return False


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
    predicates: Mapping[tuple[str, int], tuple] = field(default_factory=dict)
    _fits: dict[tuple[tuple[str, int], tuple[str, ...]], bool] = field(default_factory=dict)
    _memo: dict[tuple, tuple[Constants, ...]] = field(default_factory=dict)
    context_free: frozenset[tuple[str, int]] = frozenset()

    def __post_init__(self) -> None:
        self.context_free = frozenset(k for k in self.relations if not _reads_context(k, self.predicates))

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
        """Constants of every proof; memoised for relations that never read the context."""
        memo_key = None
        if key in self.context_free:
            memo_key = (key, trans.args, tuple(sorted(constants.items())) if constants else ())
            found = self._memo.get(memo_key)
            if found is not None:
                return found
        outcome = self.engine.prove(self.relations[key], trans.args, ctx, constants)
        if outcome.step_limited or outcome.error is not None:
            result: tuple[Constants, ...] = ()
        else:
            result = tuple(s.constants for s in outcome.solutions)
        if memo_key is not None:
            if len(self._memo) >= MEMO_LIMIT:
                self._memo.clear()
            self._memo[memo_key] = result
        return result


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
