"""Step 1 (``pipeline.effects``) against its definition, on generated state pairs.

``effects`` has a fast path for the common case -- the same feature ids in
the same order in both maps -- and a general one; both must give exactly the
set semantics of docs/refinement.md#the-steps-of-learning: changed (in both, different within the
tolerance), appeared, disappeared, unchanged.  The maps are generated with
ids in shuffled orders, equal ids that are different objects, shared and
unshared equal values, and values within and beyond the tolerance.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.knowledge.types import Value
from evolt_cli.pipeline.effects import effects
from evolt_cli.syntax.terms import Atom, Num, Struct

NAMES = ["a", "b", "c", "d"]
SHARED = {n: Value(Num(1), "num") for n in NAMES}
NUMBERS = [0, 1, 1.0, 1 + 1e-12, 1.5, 2]


def feature(name: str, fresh: bool):
    base = Struct("at", (Atom(name),)) if name in "cd" else Atom(name)
    if fresh:  # an equal id, another object
        return Struct("at", (Atom(name),)) if name in "cd" else Atom(name)
    return base


@st.composite
def state(draw, ids):
    names = draw(st.lists(st.sampled_from(NAMES), unique=True))
    out = {}
    for name in names:
        if draw(st.booleans()):
            value = SHARED[name]
        else:
            value = Value(Num(draw(st.sampled_from(NUMBERS))), draw(st.sampled_from(["num", "num", "dist"])))
        out[ids[name] if not draw(st.integers(0, 4)) == 0 else feature(name, True)] = value
    return out


IDS = {n: feature(n, False) for n in NAMES}


def reference(pre, post, tol):
    same = lambda a, b: a.type == b.type and tol.terms_eq(a.term, b.term)  # noqa: E731
    both = set(pre) & set(post)
    changed = {f for f in both if not same(pre[f], post[f])}
    return changed, set(post) - set(pre), set(pre) - set(post), both - changed


@settings(max_examples=400, deadline=None)
@given(state(IDS), state(IDS), st.booleans(), st.sampled_from([Tolerance(), Tolerance(atol=0.6, rtol=0)]))
def test_effects_are_the_set_semantics(pre, post, same_order, tol):
    if same_order:  # the fast path's case: the post-state's ids in the pre-state's order
        post = {**{f: post[f] for f in pre if f in post}, **post}
    eff = effects(pre, post, tol)
    assert (eff.changed, eff.appeared, eff.disappeared, eff.unchanged) == reference(pre, post, tol)
