"""Step 1 of learning (docs/refinement.md#the-steps-of-learning): the effects of one occurrence.

``Eff`` is the set of features whose value differs between the pre- and the
post-state (the tolerance of docs/refinement.md#tolerance decides "differs"): features present in both
states with different values are *changed*; features absent before and present
after *appeared*; present before and absent after *disappeared*.  The features
present in both with equal values form the no-effect set.

>>> from evolt_cli.syntax.terms import Atom, Num
>>> from evolt_cli.knowledge.types import Value
>>> from evolt_cli.sld.tolerance import Tolerance
>>> x, y = Atom("x"), Atom("y")
>>> e = effects({x: Value(Num(1), "num"), y: Value(Num(2), "num")},
...             {x: Value(Num(1.0), "num"), y: Value(Num(3), "num")}, Tolerance())
>>> e.changed, e.unchanged
(frozenset({Atom(name='y')}), frozenset({Atom(name='x')}))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from ..syntax.terms import Term
from ..sld.tolerance import Tolerance
from ..knowledge.types import Value


@dataclass(frozen=True, slots=True)
class Effects:
    changed: frozenset[Term]
    appeared: frozenset[Term]
    disappeared: frozenset[Term]
    unchanged: frozenset[Term]


def same_value(a: Value, b: Value, tol: Tolerance) -> bool:
    """Equal types and terms, numbers within the tolerance.

    ``terms_eq`` alone decides: it holds whenever ``==`` does, for logged
    values cannot be NaN (the only number unequal to itself).
    """
    return a.type == b.type and tol.terms_eq(a.term, b.term)


_NONE: frozenset = frozenset()


def effects(pre: Mapping[Term, Value], post: Mapping[Term, Value], tol: Tolerance) -> Effects:
    if len(pre) == len(post):  # usually the very same feature ids in the same order: no lookups needed
        changed = []
        for (feature, before), (other, after) in zip(pre.items(), post.items()):
            if feature is not other:
                break
            if before is not after and not same_value(before, after, tol):  # the reader shares equal values
                changed.append(feature)
        else:
            found = frozenset(changed) if changed else _NONE
            return Effects(found, _NONE, _NONE, frozenset(pre).difference(found))
    changed, disappeared = [], []
    for feature, before in pre.items():
        after = post.get(feature)
        if after is None:
            disappeared.append(feature)
        elif before is not after and not same_value(before, after, tol):
            changed.append(feature)
    appeared = [f for f in post if f not in pre] if len(post) != len(pre) - len(disappeared) else []
    gone = frozenset(disappeared)
    found = frozenset(changed)
    return Effects(found, frozenset(appeared), gone, frozenset(pre).difference(found, gone))
