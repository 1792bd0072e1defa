"""Lifted feature ids: an occurrence's object parameters name its features (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids).

In the paper's robot, ``grab(ball)`` makes ``obj_pos(ball)`` vanish and
``grab(cup)`` makes ``obj_pos(cup)`` vanish.  Feature by feature, neither
vanishes in every ``grab``, so refinement loses both; what the action means
is that *the position of the object grabbed* vanishes.  Lifting says so by
renaming, occurrence by occurrence, every feature whose key is made of the
action's object parameters: in ``grab(ball)``, ``obj_pos(ball)`` is
``obj_pos(param(1))``, and so it is in ``grab(cup)`` for ``obj_pos(cup)``.
Every later step (effects, transitions, hypotheses, refinement, conditions,
preserves, adds and deletes) works on the renamed ids unchanged.

The rule, for an occurrence with parameters ``a_1 .. a_k``:

* a *keyed* feature id ``name(k_1, .., k_n)`` or ``name(k_1, .., k_n)/J`` is
  *liftable* when every key component ``k_m`` is an atom equal to some
  atom-valued parameter;
* its lifted ids replace each ``k_m`` by ``param(I)``, ``I`` a position whose
  parameter is ``k_m``; every choice of positions gives one lifted id, so
  ``move(a, a)`` lifts ``at(a)`` to ``at(param(1))`` and ``at(param(2))``,
  each with ``at(a)``'s value;
* a liftable feature's plain id is *not* in the lifted map; every other
  feature keeps its plain id and value.

Two distinct plain ids never lift to the same id (a lifted id spells out
which parameter stands where, and so which plain id it came from).  The map
keeps the input's order, each liftable feature replaced in place by its
lifted ids in the order of their positions.

This is the only place that knows the rule: the fold
(:func:`~evolt_cli.pipeline.fold.fold_occurrence`) applies :func:`lift` to
the pre- and post-state of every occurrence it learns from, and ``evolt
test`` to every occurrence it checks.  Background knowledge still reads the
plain maps: ``pre/2`` and ``post/2`` see features by their real ids.
"""

from __future__ import annotations

import functools
import itertools
from typing import Callable, Mapping, Sequence, TypeVar

from ..sld.constants import Constants, is_binding
from ..sld.termops import param_index
from ..knowledge.types import Value
from ..syntax.terms import Atom, Num, Struct, Term

V = TypeVar("V")

_Positions = tuple[tuple[str, tuple[int, ...]], ...]  # atom name -> parameter positions holding it


def param_term(index: int) -> Struct:
    """``param(I)``: the key component that stands for the ``I``-th parameter.

    >>> from evolt_cli.syntax.printer import term_to_text
    >>> term_to_text(param_term(2))
    'param(2)'
    """
    return Struct("param", (Num(index),))


def atom_positions(params: Sequence[Value]) -> _Positions:
    """Which parameter positions (from 1) hold each atom-valued parameter.

    >>> atom_positions([Value(Atom("a"), "obj"), Value(Num(3), "num"), Value(Atom("a"), "obj")])
    (('a', (1, 3)),)
    """
    found: dict[str, list[int]] = {}
    for i, p in enumerate(params, start=1):
        if isinstance(p.term, Atom):
            found.setdefault(p.term.name, []).append(i)
    return tuple(sorted((name, tuple(at)) for name, at in found.items()))


def _split(feature: Term) -> tuple[Term, Term | None]:
    """``(base, J)`` of ``base/J``, else ``(feature, None)``."""
    if isinstance(feature, Struct) and feature.name == "/" and len(feature.args) == 2:
        first, second = feature.args
        if isinstance(second, Num) and isinstance(first, (Atom, Struct)):
            return first, second
    return feature, None


def is_param(term: Term) -> bool:
    """Is ``term`` a ``param(I)`` key component (``I`` an integer from 1: :func:`~evolt_cli.sld.termops.param_index`)?

    >>> is_param(param_term(1)), is_param(Struct("param", (Num(1.0),))), is_param(Struct("param", (Atom("a"),)))
    (True, False, False)
    """
    return param_index(term) is not None


def is_lifted(feature: Term) -> bool:
    """Is ``feature`` a lifted id, every key component a ``param(I)``?

    >>> is_lifted(Struct("obj_pos", (param_term(1),))), is_lifted(Struct("obj_pos", (Atom("ball"),)))
    (True, False)
    """
    base, _ = _split(feature)
    return isinstance(base, Struct) and bool(base.args) and all(is_param(k) for k in base.args)


def shape(feature: Term) -> tuple[str, int, Term | None] | None:
    """A keyed id's name, number of key components and ``/J`` part (``None``: not keyed).

    A lifted id and the plain ids it can stand for have the same shape.

    >>> plain = Struct("/", (Struct("at", (Atom("a"), Atom("b"))), Num(2)))
    >>> lifted = Struct("/", (Struct("at", (param_term(1), param_term(2))), Num(2)))
    >>> shape(plain) == shape(lifted) == ("at", 2, Num(2))
    True
    """
    base, part = _split(feature)
    if not isinstance(base, Struct) or not base.args:
        return None
    return base.name, len(base.args), part


@functools.lru_cache(maxsize=1 << 16)
def lifted_ids(feature: Term, positions: _Positions) -> tuple[Term, ...] | None:
    """The lifted ids of one feature id, or ``None`` when it is not liftable.

    >>> from evolt_cli.syntax.printer import term_to_text
    >>> at = (("a", (1, 2)), ("b", (3,)))
    >>> [term_to_text(t) for t in lifted_ids(Struct("at", (Atom("a"), Atom("b"))), at)]
    ['at(param(1), param(3))', 'at(param(2), param(3))']
    >>> lifted_ids(Struct("at", (Atom("a"), Atom("c"))), at) is None   # c is no parameter
    True
    >>> lifted_ids(Atom("r_pos"), at) is None                           # not keyed
    True
    """
    base, part = _split(feature)  # name(k_1, ..)/J: lift the base, keep J
    if not isinstance(base, Struct) or not base.args:
        return None
    where = dict(positions)
    choices = []
    for key in base.args:
        if not isinstance(key, Atom) or key.name not in where:
            return None
        choices.append(where[key.name])
    out = []
    for chosen in itertools.product(*choices):
        lifted: Term = Struct(base.name, tuple(param_term(i) for i in chosen))
        if part is not None:
            lifted = Struct("/", (lifted, part))
        out.append(lifted)
    return tuple(out)


def lift(features: Mapping[Term, V], params: Sequence[Value]) -> Mapping[Term, V]:
    """An occurrence's feature map with its liftable features lifted (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids).

    Pure: the input is not changed; when no parameter is an atom, nothing is
    liftable and the input map itself is returned.

    >>> from evolt_cli.syntax.printer import term_to_text
    >>> ball, cup = Atom("ball"), Atom("cup")
    >>> state = {Struct("obj_pos", (ball,)): 1, Struct("obj_pos", (cup,)): 2, Atom("r_pos"): 3}
    >>> {term_to_text(f): v for f, v in lift(state, [Value(ball, "obj")]).items()}
    {'obj_pos(param(1))': 1, 'obj_pos(cup)': 2, 'r_pos': 3}
    >>> lift(state, [Value(Num(3), "dist")]) is state
    True

    Every position that holds the value gives a lifted id; an id made of
    parameters and other objects is not liftable; ``/J`` ids keep their part:

    >>> a, b = Atom("a"), Atom("b")
    >>> state = {Struct("at", (a,)): 1, Struct("road", (a, b)): 0, Struct("/", (Struct("g", (a,)), Num(2))): 5}
    >>> {term_to_text(f): v for f, v in lift(state, [Value(a, "obj"), Value(a, "obj")]).items()}
    {'at(param(1))': 1, 'at(param(2))': 1, 'road(a, b)': 0, 'g(param(1))/2': 5, 'g(param(2))/2': 5}
    """
    return lift_at(features, atom_positions(params))


def lift_at(
    features: Mapping[Term, V], positions: _Positions, ids_of: Callable[[Term], tuple[Term, ...] | None] | None = None
) -> Mapping[Term, V]:
    """:func:`lift` given the parameters' :func:`atom_positions` (the input map itself when there are none).

    ``ids_of(feature)`` is :func:`lifted_ids` at these positions, or a memo of it
    (:class:`~evolt_cli.pipeline.memo.Verdicts`: then every map lifted at the same
    positions shares its lifted ids, objects and all).
    """
    if not positions:
        return features
    out: dict[Term, V] = {}
    lifted_here: set[Term] = set()
    for feature, value in features.items():
        ids = lifted_ids(feature, positions) if ids_of is None else ids_of(feature)
        if ids is None:
            if feature not in lifted_here:  # a plain id spelled like a lifted one loses to it
                out[feature] = value
            continue
        for lifted in ids:
            out[lifted] = value
            lifted_here.add(lifted)
    return out


def lifted_maps(
    plain_pre: Mapping[Term, V], plain_post: Mapping[Term, V], params: Sequence[Value], on: bool, lift_map=lift
) -> tuple[Mapping[Term, V], Mapping[Term, V], Mapping[Term, V], Mapping[Term, V]]:
    """``(pre, post, plain pre, plain post)`` of an occurrence: lifted when ``on`` (``--lift``), and the plain maps.

    The steps work on the lifted maps; the engine's context keeps the plain
    ones, so background knowledge reads features by their real ids.
    ``lift_map`` is :func:`lift` or a memo of it.
    """
    if not on:
        return plain_pre, plain_post, plain_pre, plain_post
    return lift_map(plain_pre, params), lift_map(plain_post, params), plain_pre, plain_post


def lifted_bindings(constants: Constants, params: Sequence[Value]) -> tuple[Constants, ...]:
    """Every lifted form of a solution's bindings (docs/background-knowledge.md#bindings-which-feature-a-relation-read), by the rule of :func:`lifted_ids`.

    A binding to a liftable feature id is lifted, one form per choice of
    positions; any other binding, and every number, stays as it is.

    >>> from evolt_cli.syntax.printer import term_to_text
    >>> params = [Value(Atom("t1"), "obj"), Value(Atom("c1"), "obj")]
    >>> found = (("C", 2), ("F", Struct("weight", (Atom("c1"),))))
    >>> [[(n, term_to_text(v) if is_binding(v) else v) for n, v in c] for c in lifted_bindings(found, params)]
    [[('C', 2), ('F', 'weight(param(2))')]]
    >>> lifted_bindings((("F", Atom("fuel_cost")),), params)
    ((('F', Atom(name='fuel_cost')),),)
    """
    positions = atom_positions(params)
    if not positions or not any(is_binding(v) for _, v in constants):
        return (constants,)
    choices = []
    for name, value in constants:
        ids = lifted_ids(value, positions) if is_binding(value) else None
        choices.append([(name, value)] if ids is None else [(name, i) for i in ids])
    return tuple(tuple(c) for c in itertools.product(*choices))
